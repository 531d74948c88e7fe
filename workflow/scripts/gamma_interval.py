"""Table 2's interval: Gamma refitted (eq. 13) on perturbation runs resampled within each N."""

import numpy as np

from flockpipe.calibration.sysid import GAMMA_NAMES, read_perturbations
from flockpipe.calibration.sysid_bootstrap import gamma_bootstrap
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    scen = Scenario.from_config(p.scenario, traj=p.traj)
    fit, speeds, metas = read_perturbations(
        sm.input.metrics, sm.input.speed, p.k, scen.flat_params(), sm.output[0]
    )
    interval = gamma_bootstrap(
        fit,
        speeds,
        scen,
        p.k,
        p.gamma0,
        n_resamples=p.n_resamples,
        seed=p.seed,
        max_calls=p.max_calls,
        tolerance=p.tolerance,
        init=p.init,
        R_p=p.R_p,
    )
    # the estimate on every run is rule fit_gamma's fit: the same function on the same runs
    table2 = read_table(sm.input.gamma, "gamma")[list(GAMMA_NAMES)].to_numpy()[0]
    if not np.array_equal(interval["estimate"].to_numpy(), table2):
        raise RuntimeError(
            f"the refit on every run gives {interval['estimate'].tolist()}, Table 2 "
            f"{table2.tolist()}: the interval would not be Table 2's"
        )
    for row in interval.itertuples():
        log.info("%s %.4g [%.4g, %.4g]", row.gamma, row.estimate, row.low, row.high)
    write_table(
        interval,
        sm.output[0],
        "gamma_interval",
        k=p.k,
        fit_n=[r.n_robots for r in fit],
        n_resamples=p.n_resamples,
        seed=p.seed,
        params=shared_params(metas),
    )
