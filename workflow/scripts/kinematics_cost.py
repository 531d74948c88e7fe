"""Section 3.2: uM-A with and without kinematics timed in alternating batches in one job, at
every N, on one thread (JIT excluded, CPU seconds per run of every batch)."""

import pandas as pd

from flockpipe.analysis.speedups import kinematics_saving_interleaved, time_interleaved
from flockpipe.calibration.inputs import model_inputs
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.models.loader import model_stages
from flockpipe.scenario import MAIN_CASE, Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    p = sm.params
    scen = Scenario.from_config(p.scenario, traj=MAIN_CASE.traj)
    scen = scen.with_(n_steps=min(scen.n_steps, p.max_steps))
    tables = []
    for n in sorted({int(n) for calls in p.calls.values() for n in calls}):
        calls = {
            model: (
                model_stages(model),
                {
                    "record_traj": False,
                    **by_n[n]["options"],
                    **model_inputs(scen, n, **by_n[n]["inputs"]),  # read before the timing
                },
            )
            for model, by_n in p.calls.items()
        }
        tables.append(time_interleaved(calls, scen, n, p.seed, p.repeats, p.batch_s))
        t = tables[-1]
        log.info(
            "N=%d: %d batches of %d runs per model; median CPU s per run %s",
            n,
            p.repeats,
            int(t["runs"].iloc[0]),
            t.groupby("model")["cpu_s"].median().round(5).to_dict(),
        )
    table = pd.concat(tables, ignore_index=True)
    per_n, mean = kinematics_saving_interleaved(table, *p.calls, seed=p.seed)
    log.info("saving per N %s; mean %.4f [%.4f, %.4f]", per_n.to_dict("records"), *mean)
    write_table(
        table,
        sm.output[0],
        "kinematics_timing",
        models=list(p.calls),
        steps=scen.n_steps,
        threads=1,
        repeats=p.repeats,
        batch_s=p.batch_s,
        jit="excluded (warm-up run)",
    )
