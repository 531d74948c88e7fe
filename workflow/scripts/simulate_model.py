"""Run one model for one (N, trajectory) and write metrics (and trajectories) as Parquet."""

from flockpipe.calibration.inputs import model_inputs
from flockpipe.io import read_checked, write_table
from flockpipe.jobs import job
from flockpipe.models.loader import model_function
from flockpipe.registry import SPATIAL
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    model = sm.wildcards.model
    n = int(sm.wildcards.n)
    scen = Scenario.from_config(sm.params.scenario, traj=sm.wildcards.traj, ks=tuple(sm.params.ks))
    own = scen.flat_params()
    calibration_inputs = dict(sm.params.get("calibration_inputs", {}) or {})
    tables = {  # each read once, refused if made with other parameters
        name: read_checked(path, name, own, sm.output.metrics)[0]
        for name, path in calibration_inputs.items()
    }
    meta = {}
    if sm.input.get("calibration"):
        from flockpipe.calibration.motor import calibrated_scenario

        scen = calibrated_scenario(scen, sm.input.calibration, sm.output.metrics)
        meta["motor_calibration"] = str(sm.input.calibration)
    options = dict(sm.params.get("options", {}) or {})
    numbers = model_inputs(scen, n, **tables)  # the model reads no file
    sim = model_function(model)
    record = "traj" in sm.output.keys() and model in SPATIAL
    log.info("simulate %s N=%d traj=%s runs=%d", model, n, sm.wildcards.traj, sm.params.runs)
    kwargs = {"record_traj": record} if model in SPATIAL else {}
    res = sim(scen, n, sm.params.runs, sm.params.seed, **options, **numbers, **kwargs)
    meta = {**res.metadata, **meta, "k_start": scen.k_start}
    meta["options"] = {**options, **calibration_inputs}
    write_table(res.metrics, sm.output.metrics, "metrics", **meta)
    if record:
        write_table(res.traj, sm.output.traj, "traj", **meta)
    log.info("done")
