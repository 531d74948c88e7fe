"""Table 3: time one run of one model at every N on one thread (JIT excluded, CPU seconds)."""

import pandas as pd

from flockpipe.calibration.inputs import model_inputs
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.models.loader import model_stages
from flockpipe.scenario import Scenario
from flockpipe.speedups import SPEEDUP_COLUMNS, paper_speedup, speedup, time_one_run

sm = snakemake  # noqa: F821
with job(sm.log[0], threads=1) as log:
    model = sm.wildcards.model
    scen = Scenario.from_config(sm.params.scenario, traj="eight")
    scen = scen.with_(n_steps=min(scen.n_steps, sm.params.max_steps))
    stages = model_stages(model)
    rows = []
    for n, call in sm.params.calls.items():
        warm, wall, cpu = time_one_run(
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
        rows.append(
            {
                "model": model,
                "n": int(n),
                "steps": scen.n_steps,
                "warmup_s": warm,
                "wall_s": wall,
                "cpu_s": cpu,
                "speedup": speedup(cpu, scen.n_steps, scen.dt),
                "paper_speedup": paper_speedup(model, int(n)),
            }
        )
        log.info(
            "%s N=%s: %.4f s wall, %.4f s CPU per run, speed-up %.3g (CPU)",
            model,
            n,
            wall,
            cpu,
            rows[-1]["speedup"],
        )
    table = pd.DataFrame(rows, columns=list(SPEEDUP_COLUMNS))
    write_table(
        table, sm.output[0], "speedups", model=model, threads=1, jit="excluded (warm-up run)"
    )
