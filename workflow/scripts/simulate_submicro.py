"""Run sub-uM (full or kin) for one N and trajectory: metrics, trajectories and calibration log."""

from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.models.submicro import LOG_KIND, MODES, simulate
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], 1) as log:
    mode = {model: m for m, model in MODES.items()}[sm.wildcards.model]
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.params.scenario, traj=sm.wildcards.traj, ks=tuple(sm.params.ks))
    log.info(
        "sub-uM %s N=%d traj=%s runs=%d processes=%d",
        mode,
        n,
        sm.wildcards.traj,
        sm.params.runs,
        sm.threads,
    )
    res = simulate(
        scen,
        n,
        sm.params.runs,
        sm.params.seed,
        mode=mode,
        processes=sm.threads,
        **sm.params.physics,
    )
    meta = {**res.metadata, "k_start": scen.k_start}
    write_table(res.metrics, sm.output.metrics, "metrics", **meta)
    write_table(res.traj, sm.output.traj, "traj", **meta)
    write_table(res.log, sm.output.log, LOG_KIND, **meta)
    log.info("done")
