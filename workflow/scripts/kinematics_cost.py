"""Section 3.2: uM-A with and without kinematics timed in alternating batches in one job, at
every N, on one thread (JIT excluded, CPU seconds per run of every batch). Each model is called
as its simulation jobs call it (its calibration tables and, where it takes it, the motor table),
as Table 3 times it."""

import pandas as pd

from flockpipe.analysis.speedups import kinematics_saving_interleaved, time_interleaved
from flockpipe.calibration.inputs import job_tables, model_call
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.registry import model
from flockpipe.scenario import MAIN_CASE, Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    p = sm.params
    scen = Scenario.from_config(p.scenario, traj=MAIN_CASE.traj)
    scen = scen.with_(n_steps=min(scen.n_steps, p.max_steps))
    tables, motor = job_tables(sm.input), sm.input.get("calibration") or None
    options = {m: {int(n): o for n, o in by_n.items()} for m, by_n in p.calls.items()}
    pair, meta, per_n = list(options), {}, []
    for n in sorted({n for by_n in options.values() for n in by_n}):
        calls = {}
        for name in pair:
            record = model(name)
            call = model_call(  # the tables are read here, before the timing
                name,
                scen,
                n,
                options=options[name][n],
                tables={t: v for t, v in tables.items() if t in record.tables},
                motor=motor if record.motor else None,
                consumer=sm.output[0],
            )
            calls[name] = (call.stages, call.scenario, {"record_traj": False, **call.kwargs})
            meta |= call.metadata
        per_n.append(time_interleaved(calls, n, p.seed, p.repeats, p.batch_s))
        t = per_n[-1]
        log.info(
            "N=%d: %d batches of %d runs per model; median CPU s per run %s",
            n,
            p.repeats,
            int(t["runs"].iloc[0]),
            t.groupby("model")["cpu_s"].median().round(5).to_dict(),
        )
    table = pd.concat(per_n, ignore_index=True)
    saving, mean = kinematics_saving_interleaved(table, *pair, seed=p.seed)
    log.info("saving per N %s; mean %.4f [%.4f, %.4f]", saving.to_dict("records"), *mean)
    write_table(
        table,
        sm.output[0],
        "kinematics_timing",
        models=pair,
        steps=scen.n_steps,
        threads=1,
        repeats=p.repeats,
        batch_s=p.batch_s,
        jit="excluded (warm-up run)",
        **meta,
    )
