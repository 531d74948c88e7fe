"""Run one model for one (N, trajectory) and write metrics (and trajectories) as Parquet."""

from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.registry import SPATIAL, model_function
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    model = sm.wildcards.model
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.config, traj=sm.wildcards.traj, ks=tuple(sm.params.ks))
    if sm.input.get("calibration"):
        from flockpipe.calibration.motor import apply_motor_calibration

        scen = apply_motor_calibration(scen, read_table(sm.input.calibration, "motor"))
    options = dict(sm.params.get("options", {}) or {})
    for name, path in (sm.params.get("calibration_inputs", {}) or {}).items():
        options[name] = path
    sim = model_function(model)
    record = "traj" in sm.output.keys() and model in SPATIAL
    log.info("simulate %s N=%d traj=%s runs=%d", model, n, sm.wildcards.traj, sm.params.runs)
    kwargs = {"record_traj": record} if model in SPATIAL else {}
    res = sim(scen, n, sm.params.runs, sm.config["seed"], **options, **kwargs)
    meta = {**res.metadata, "k_start": scen.k_start}
    write_table(res.metrics, sm.output.metrics, "metrics", **meta)
    if record:
        write_table(res.traj, sm.output.traj, "traj", **meta)
    log.info("done")
