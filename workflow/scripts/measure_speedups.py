"""Table 3: time runs of one model at every N on one thread (JIT excluded, CPU seconds), every
repeat kept; the row reports the median speed-up and the range of the repeats. The model is
called as its simulation jobs call it: its calibration tables and, where it takes it, the motor
table (docs/scenario.md, Speed-ups)."""

import pandas as pd

from flockpipe.analysis.speedups import SPEEDUP_COLUMNS, speedup_row, time_one_run
from flockpipe.calibration.inputs import job_tables, model_call
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.scenario import MAIN_CASE, Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    model = sm.wildcards.model
    scen = Scenario.from_config(sm.params.scenario, traj=MAIN_CASE.traj)
    scen = scen.with_(n_steps=min(scen.n_steps, sm.params.max_steps))
    tables, motor = job_tables(sm.input), sm.input.get("calibration") or None
    rows, meta = [], {}
    for n, options in sm.params.calls.items():
        call = model_call(  # the tables are read here, before the timing
            model, scen, int(n), options=options, tables=tables, motor=motor, consumer=sm.output[0]
        )
        timing = time_one_run(
            call.stages,
            call.scenario,
            int(n),
            sm.params.seed,
            repeat=sm.params.repeat,
            min_time=sm.params.min_time,
            record_traj=False,
            **call.kwargs,
        )
        rows.append(speedup_row(model, int(n), scen.n_steps, scen.dt, timing))
        meta = call.metadata
        r = rows[-1]
        log.info(
            "%s N=%s: %d runs, median %.4f s wall, %.4f s CPU per run, speed-up %.3g "
            "(CPU; repeats %.3g-%.3g)",
            model,
            n,
            r["repeats"],
            r["wall_s"],
            r["cpu_s"],
            r["speedup"],
            r["speedup_lo"],
            r["speedup_hi"],
        )
    table = pd.DataFrame(rows, columns=list(SPEEDUP_COLUMNS))
    write_table(
        table,
        sm.output[0],
        "speedups",
        model=model,
        threads=1,
        jit="excluded (warm-up run)",
        **meta,
    )
