"""Is each flock one flock? The cohesion table (stats.cohesion_table) of the spatial models'
per-run summaries, and its figure."""

import pandas as pd

from flockpipe import plots
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job
from flockpipe.stats import cohesion_table

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    runs = pd.concat([read_table(f, "summary") for f in sm.input.runs], ignore_index=True)
    table = cohesion_table(runs)
    write_table(table, sm.output.table, "cohesion", link_m=sm.params.link)
    plots.save(plots.figure_cohesion(table), sm.output.png[: -len(".png")])
