"""Run one model at one setting of the design study (or of the optimiser's check): per run,
eq. 5 means and cohesion, and the CPU seconds of the simulation in the metadata."""

from flockpipe.calibration.inputs import job_tables, model_call
from flockpipe.design import optimise, study
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    model = sm.wildcards.model
    out = sm.output[0]
    base = Scenario.from_config(p.scenario, traj=p.traj, ks=(p.k,))
    change = dict(p.change)
    if sm.input.get("optimiser"):
        change = optimise.chosen_gains(
            read_table(sm.input.optimiser, "design_optimiser"), "optimum"
        )
    options = dict(p.options)
    options.update(options.pop("physics", {}))  # sub-uM's physics settings, one by one
    call = model_call(  # calibrations are made at the config's setting, not the study's
        model,
        base,
        p.n,
        options=options,
        tables=job_tables(sm.input),
        motor=sm.input.get("calibration") or None,
        consumer=out,
    )
    scen = study.with_change(call.scenario, change)
    log.info("design %s N=%d %s runs=%d change=%s", model, p.n, p.traj, p.runs, change)
    table, cpu_s = study.run_setting(model, scen, p.n, p.runs, p.seed, **call.kwargs)
    table.insert(0, "setting", p.setting)
    table.insert(0, "model", model)
    meta = {"model": model, "n": p.n, "traj": p.traj, "seed": p.seed, "runs": p.runs}
    meta.update(params=scen.flat_params(), change=change, cpu_s=cpu_s, k_start=scen.k_start)
    write_table(table, out, "design_runs", **meta)
    log.info("done in %.2f CPU s", cpu_s)
