"""Is each flock one flock? The cohesion table (stats.cohesion_table) of the spatial models'
per-run summaries, and its figure."""

import pandas as pd

from flockpipe.analysis.figures import common, flock
from flockpipe.analysis.stats import cohesion_table
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    runs = pd.concat([read_table(f, "summary") for f in sm.input.runs], ignore_index=True)
    table = cohesion_table(runs)
    write_table(table, sm.output.table, "cohesion", link_m=sm.params.link)
    common.save(flock.figure_cohesion(table), sm.output.png[: -len(".png")])
