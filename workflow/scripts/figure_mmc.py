"""Figures 7 and 8 (uM-C recorded / geometric vs uM-A on M_d over N), the mean-field comparison,
and the table of uM-C's differences to uM-A."""

from pathlib import Path

import pandas as pd

from flockpipe.analysis.figures.common import save
from flockpipe.analysis.figures.mmc import (
    figure_meanfield,
    figure_mmc_geometric,
    figure_mmc_recorded,
)
from flockpipe.io import read_metadata, read_table
from flockpipe.jobs import job
from flockpipe.metrics import time_mean

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    frames, curves = [], []
    for path in sm.input:
        meta = read_metadata(path)
        metrics = read_table(path, "metrics")
        metrics = metrics[metrics["k"] == p.k]
        per_run = time_mean(metrics, p.k_start)
        per_run.insert(0, "model", meta["model"])
        per_run.insert(1, "n", int(meta["n"]))
        frames.append(per_run)
        if int(meta["n"]) == p.curve_n:
            curve = metrics.groupby("step", as_index=False)["md"].mean()
            curve.insert(0, "model", meta["model"])
            curves.append(curve)
    per_run = pd.concat(frames, ignore_index=True)
    save(figure_mmc_recorded(per_run), Path(sm.output.fig07).with_suffix(""))
    save(figure_mmc_geometric(per_run), Path(sm.output.fig08).with_suffix(""))
    save(
        figure_meanfield(per_run, pd.concat(curves), p.curve_n, p.k_start),
        Path(sm.output.meanfield).with_suffix(""),
    )
    means = per_run.groupby(["model", "n"])["md"].mean().unstack("model")
    for model in ("mmc-recorded", "mmc-geometric", "meanfield"):
        means[f"{model} - mma"] = means[model] - means["mma"]
    means.to_csv(sm.output.csv)
