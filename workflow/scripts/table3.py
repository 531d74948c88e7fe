"""Table 3: every model's speed-ups as one table, in CSV and Markdown beside the paper's, each
the median over repeated runs with the range of the repeats."""

import pandas as pd

from flockpipe.analysis.markdown import markdown_table
from flockpipe.analysis.speedups import SPEEDUP_COLUMNS, speedup_table, spread_cells
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.registry import label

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
    cells = spread_cells(table) if len(table) else pd.DataFrame()
    with open(sm.output.md, "w") as fh:
        fh.write(
            "Table 3: speed-ups (simulated 120 s / CPU s of one run, one thread, JIT "
            "excluded): the median over the timed runs, the least and the largest in "
            "parentheses with their count, and the paper's value.\n\n"
            + markdown_table(cells.rename(columns=lambda c: c if c == "N" else label(c)))
        )
