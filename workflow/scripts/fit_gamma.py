"""Table 2: Gamma of uM-C geometric by Nelder-Mead on the perturbation experiments (eq. 13)."""

import numpy as np

from flockpipe.calibration.sysid import (
    GAMMA_NAMES,
    evaluate_gamma,
    fit_gamma,
    read_perturbations,
    response_from_metrics,
)
from flockpipe.io import read_checked, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821


def responses(paths, k, own):
    """Eq. 13's measured responses of the perturbation runs in ``paths`` (their metadata is
    checked against ``own``), for the evaluation at the unseen N."""
    out = []
    for path in paths:
        metrics, meta = read_checked(path, "metrics", own, sm.output.gamma)
        out.append(response_from_metrics(metrics, int(meta["n"]), k))
    return out


with job(sm.log[0], sm.threads) as log:
    p = sm.params
    scen = Scenario.from_config(sm.params.scenario, traj=p.traj)
    own = scen.flat_params()
    fit, speeds, metas = read_perturbations(
        sm.input.metrics, sm.input.speed, p.k, own, sm.output.gamma
    )
    speed = float(np.concatenate(speeds).mean())
    gamma = fit_gamma(fit, speed, scen, p.k, p.gamma0, p.max_calls, p.tolerance, p.init, R_p=p.R_p)
    log.info("Gamma %s", gamma.to_dict("records"))
    write_table(
        gamma,
        sm.output.gamma,
        "gamma",
        k=p.k,
        fit_n=[r.n_robots for r in fit],
        fit={"gamma0": list(p.gamma0), "max_calls": p.max_calls, "tolerance": p.tolerance},
        init=p.init,
        R_p=p.R_p,
        params=shared_params(metas),
    )
    gamma[[*GAMMA_NAMES, "speed", "loss", "calls", "converged", "init"]].to_csv(
        sm.output.csv, index=False
    )
    evaluation = evaluate_gamma(
        gamma, {"fit": fit, "eval": responses(sm.input.eval, p.k, own)}, scen, p.k, R_p=p.R_p
    )
    evaluation.to_csv(sm.output.eval, index=False)
