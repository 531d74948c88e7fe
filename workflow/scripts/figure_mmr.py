"""Figures 11A/B and 13: uM-R against uM-A on one metric versus N."""

import pandas as pd

from flockpipe.analysis.figures import common
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    per_run = pd.concat([read_table(f, "summary") for f in sm.input], ignore_index=True)
    data = common.select_runs(per_run, p.traj, k=p.k)
    fig = common.figure_models(
        data, p.metric, p.models, title=f"{p.title}: k = {p.k}, figure eight"
    )
    common.save(fig, sm.output.png[: -len(".png")])
