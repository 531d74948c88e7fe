"""Table 3: time one run of every model at every N on one thread (JIT excluded) and write it."""

import pandas as pd

from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.registry import model_function
from flockpipe.scenario import Scenario
from flockpipe.speedups import SPEEDUP_COLUMNS, paper_speedup, speedup, speedup_table, time_one_run
from flockpipe.summary import table3_markdown

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    scen = Scenario.from_config(sm.config, traj="eight")
    scen = scen.with_(n_steps=min(scen.n_steps, sm.params.max_steps))
    rows = []
    for key, call in sm.params.calls.items():
        model, n = key.rsplit("/", 1)
        n = int(n)
        sim = model_function(model)
        warm, wall = time_one_run(
            sim,
            scen,
            n,
            sm.config["seed"],
            repeat=sm.params.repeat,
            min_time=sm.params.min_time,
            record_traj=False,
            **call["options"],
            **call["inputs"],
        )
        rows.append(
            {
                "model": model,
                "n": n,
                "steps": scen.n_steps,
                "warmup_s": warm,
                "wall_s": wall,
                "speedup": speedup(wall, scen.n_steps, scen.dt),
                "paper_speedup": paper_speedup(model, n),
            }
        )
        log.info("%s N=%d: %.4f s per run, speed-up %.3g", model, n, wall, rows[-1]["speedup"])
    table = pd.DataFrame(rows, columns=list(SPEEDUP_COLUMNS))
    write_table(table, sm.output.speedups, "speedups", threads=1, jit="excluded (warm-up run)")
    speedup_table(table).to_csv(sm.output.csv, index=False)
    with open(sm.output.md, "w") as fh:
        fh.write(
            "Table 3: speed-ups (simulated 120 s / wall-clock s of one run, one thread, JIT "
            "excluded); the paper's values in parentheses.\n\n" + table3_markdown(table)
        )
