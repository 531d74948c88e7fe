"""Perturbation experiments of the system identification (Section 4.2.2): uM-A, random start."""

from flockpipe.calibration.sysid import PERTURBATION_MODEL, perturbation_experiments
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.params.scenario, traj=sm.params.traj, ks=tuple(sm.params.ks))
    if sm.input.get("calibration"):
        from flockpipe.calibration.motor import calibrated_scenario

        scen = calibrated_scenario(scen, sm.input.calibration, sm.output.metrics)
    metrics, speed = perturbation_experiments(scen, n, sm.params.runs, sm.params.seed)
    meta = {
        "model": PERTURBATION_MODEL,
        "n": n,
        "traj": sm.params.traj,
        "runs": sm.params.runs,
        "seed": sm.params.seed,
        "k_start": scen.k_start,
        "param_hash": scen.param_hash(),
        "params": scen.flat_params(),
    }
    write_table(metrics, sm.output.metrics, "metrics", **meta)
    write_table(speed, sm.output.speed, "speed", **meta)
    log.info("perturbation runs N=%d: mean speed %.4f m/s", n, speed["speed"].mean())
