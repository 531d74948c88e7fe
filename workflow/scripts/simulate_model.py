"""Run one model for one (N, trajectory) and write metrics (and trajectories) as Parquet."""

from flockpipe.calibration.inputs import job_tables, model_call
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.registry import SPATIAL
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    model = sm.wildcards.model
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.params.scenario, traj=sm.wildcards.traj, ks=tuple(sm.params.ks))
    tables = job_tables(sm.input)  # each read once, refused if made with other parameters
    options = dict(sm.params.get("options", {}) or {})
    motor = sm.input.get("calibration") or None
    call = model_call(
        model, scen, n, options=options, tables=tables, motor=motor, consumer=sm.output.metrics
    )
    record = "traj" in sm.output.keys() and model in SPATIAL
    log.info("simulate %s N=%d traj=%s runs=%d", model, n, sm.wildcards.traj, sm.params.runs)
    kwargs = {"record_traj": record} if model in SPATIAL else {}
    res = call.simulate(sm.params.runs, sm.params.seed, **kwargs)
    meta = {**res.metadata, **call.metadata, "k_start": call.scenario.k_start}
    meta["options"] = {**options, **tables}
    write_table(res.metrics, sm.output.metrics, "metrics", **meta)
    if record:
        write_table(res.traj, sm.output.traj, "traj", **meta)
    log.info("done")
