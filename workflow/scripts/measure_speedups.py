"""Table 3: time runs of one model at every N on one thread (JIT excluded, CPU seconds), every
repeat kept; the row reports the median speed-up and the range of the repeats."""

import pandas as pd

from flockpipe.analysis.speedups import SPEEDUP_COLUMNS, speedup_row, time_one_run
from flockpipe.calibration.inputs import model_inputs
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.models.loader import model_stages
from flockpipe.scenario import MAIN_CASE, Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    model = sm.wildcards.model
    scen = Scenario.from_config(sm.params.scenario, traj=MAIN_CASE.traj)
    scen = scen.with_(n_steps=min(scen.n_steps, sm.params.max_steps))
    stages = model_stages(model)
    rows = []
    for n, call in sm.params.calls.items():
        timing = time_one_run(
            stages,
            scen,
            int(n),
            sm.params.seed,
            repeat=sm.params.repeat,
            min_time=sm.params.min_time,
            record_traj=False,
            **call["options"],
            **model_inputs(scen, int(n), **call["inputs"]),  # read before the timing
        )
        rows.append(speedup_row(model, int(n), scen.n_steps, scen.dt, timing))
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
        table, sm.output[0], "speedups", model=model, threads=1, jit="excluded (warm-up run)"
    )
