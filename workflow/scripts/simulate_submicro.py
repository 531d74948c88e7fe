"""Run sub-uM (full or kin) for one N and trajectory: metrics, trajectories and calibration log."""

from flockpipe.calibration.inputs import model_call
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.models.submicro import LOG_KIND
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], 1) as log:
    model = sm.wildcards.model
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.params.scenario, traj=sm.wildcards.traj, ks=tuple(sm.params.ks))
    call = model_call(model, scen, n, options=sm.params.physics, consumer=sm.output.metrics)
    log.info(
        "sub-uM %s N=%d traj=%s runs=%d processes=%d",
        model,
        n,
        sm.wildcards.traj,
        sm.params.runs,
        sm.threads,
    )
    res = call.simulate(sm.params.runs, sm.params.seed, processes=sm.threads)
    meta = {**res.metadata, "k_start": scen.k_start}
    write_table(res.metrics, sm.output.metrics, "metrics", **meta)
    write_table(res.traj, sm.output.traj, "traj", **meta)
    write_table(res.log, sm.output.log, LOG_KIND, **meta)
    log.info("done")
