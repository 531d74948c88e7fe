"""Table 2: Gamma of uM-C geometric by Nelder-Mead on the perturbation experiments (eq. 13)."""

import pandas as pd

from flockpipe.calibration.sysid import (
    GAMMA_NAMES,
    evaluate_gamma,
    fit_gamma,
    response_from_metrics,
)
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821


def responses(paths, k):
    return [
        response_from_metrics(read_table(p, "metrics"), int(read_metadata(p)["n"]), k)
        for p in paths
    ]


with job(sm.log[0], sm.threads) as log:
    p = sm.params
    scen = Scenario.from_config(sm.config, traj=p.traj)
    fit = responses(sm.input.metrics, p.k)
    speed = pd.concat([read_table(s, "speed") for s in sm.input.speed])["speed"].mean()
    gamma = fit_gamma(fit, speed, scen, p.k, p.gamma0, p.max_calls, p.tolerance, p.init, R_p=p.R_p)
    log.info("Gamma %s", gamma.to_dict("records"))
    write_table(gamma, sm.output.gamma, "gamma", k=p.k, fit_n=[r.n_robots for r in fit])
    gamma[[*GAMMA_NAMES, "speed", "loss", "calls", "converged", "init"]].to_csv(
        sm.output.csv, index=False
    )
    evaluation = evaluate_gamma(
        gamma, {"fit": fit, "eval": responses(sm.input.eval, p.k)}, scen, p.k, R_p=p.R_p
    )
    evaluation.to_csv(sm.output.eval, index=False)
