"""Table 3: every model's speed-ups as one table, in CSV and Markdown beside the paper's."""

import pandas as pd

from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.speedups import SPEEDUP_COLUMNS, speedup_table
from flockpipe.summary import table3_markdown

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    frames = [read_table(p, "speedups") for p in sm.input]
    table = (
        pd.concat(frames, ignore_index=True)
        if frames
        else pd.DataFrame(columns=list(SPEEDUP_COLUMNS))
    )
    write_table(table, sm.output.speedups, "speedups", threads=1, jit="excluded (warm-up run)")
    speedup_table(table).to_csv(sm.output.csv, index=False)
    with open(sm.output.md, "w") as fh:
        fh.write(
            "Table 3: speed-ups (simulated 120 s / CPU s of one run, one thread, JIT "
            "excluded); the paper's values in parentheses.\n\n" + table3_markdown(table)
        )
