"""Run one model at one setting of the design study (or of the optimiser's check): per run,
eq. 5 means and cohesion, and the CPU seconds of the simulation in the metadata."""

from flockpipe.calibration.inputs import simulate_kwargs
from flockpipe.design import optimise, study
from flockpipe.io import read_checked, read_table, write_table
from flockpipe.jobs import job
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    model = sm.wildcards.model
    out = sm.output[0]
    base = Scenario.from_config(p.scenario, traj=p.traj, ks=(p.k,))
    own = base.flat_params()  # calibrations are made at the config's setting, not the study's
    if sm.input.get("calibration"):
        from flockpipe.calibration.motor import calibrated_scenario

        base = calibrated_scenario(base, sm.input.calibration, out)
    tables = {
        name: read_checked(path, name, own, out)[0]
        for name, path in dict(p.get("calibration_inputs", {}) or {}).items()
    }
    change = dict(p.change)
    if sm.input.get("optimiser"):
        change = optimise.chosen_gains(
            read_table(sm.input.optimiser, "design_optimiser"), "optimum"
        )
    options = dict(p.options)
    physics = options.pop("physics", {})
    kwargs = {**simulate_kwargs(model, base, p.n, options, tables), **physics}
    scen = study.with_change(base, change)
    log.info("design %s N=%d %s runs=%d change=%s", model, p.n, p.traj, p.runs, change)
    table, cpu_s = study.run_setting(model, scen, p.n, p.runs, p.seed, **kwargs)
    table.insert(0, "setting", p.setting)
    table.insert(0, "model", model)
    meta = {"model": model, "n": p.n, "traj": p.traj, "seed": p.seed, "runs": p.runs}
    meta.update(params=scen.flat_params(), change=change, cpu_s=cpu_s, k_start=scen.k_start)
    write_table(table, out, "design_runs", **meta)
    log.info("done in %.2f CPU s", cpu_s)
