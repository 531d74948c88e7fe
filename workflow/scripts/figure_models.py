"""Figures 4, 14, 15: models side by side on one metric versus N (k = 3) or versus k (one N)."""

import pandas as pd

from flockpipe.analysis.figures import common
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    per_run = pd.concat([read_table(f, "summary") for f in sm.input], ignore_index=True)
    if p.x == "k":
        data = common.select_runs(per_run, p.traj, k=None, n=p.n)
        title = f"N = {p.n}, figure eight"
    else:
        data = common.select_runs(per_run, p.traj, k=p.k)
        title = f"k = {p.k}, figure eight"
    fig = common.figure_models(data, p.metric, p.models, title=f"Figure {p.number}: {title}", x=p.x)
    common.save(fig, sm.output.png[: -len(".png")])
