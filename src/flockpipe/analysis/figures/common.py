"""The conventions every figure shares: mean and standard deviation over runs versus N (or k),
models side by side with a slight horizontal offset (as in the paper), labelled axes with
units, one colour and marker per registry model, PNG and SVG via :func:`save`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from flockpipe import registry
from flockpipe.analysis.metric_names import axis_label
from flockpipe.scenario import MAIN_CASE

ZONE_COLOURS = {"R": "#d62728", "F": "#2ca02c", "A": "#1f77b4"}
"""The colours of the uM-C zones R, F and A (Figures 1 and 6)."""


def save(fig: plt.Figure, stem: str | Path) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg``; returns the paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    for p in paths:
        fig.savefig(p, bbox_inches="tight")
    plt.close(fig)
    return paths


def metric_vs_n(
    ax: plt.Axes,
    per_run: pd.DataFrame,
    metric: str,
    models: Sequence[str],
    x: str = "n",
    offset: float = 0.03,
) -> None:
    """Mean +- std over runs of ``metric`` per ``x`` (N or k), one marker series per model.

    ``per_run`` has columns model, ``x`` and ``metric`` (one row per run, eq. 5 means). Models are
    offset horizontally by a fraction of the axis (log-spaced for N) so their bars do not overlap.
    """
    xs_all = np.sort(per_run[x].unique())
    log_x = x == "n" and xs_all.size > 1 and xs_all.max() / xs_all.min() > 5
    for i, model in enumerate(models):
        sub = per_run[per_run["model"] == model]
        if sub.empty:
            continue
        agg = sub.groupby(x)[metric].agg(["mean", "std"]).reset_index()
        shift = (i - (len(models) - 1) / 2) * offset
        xv = agg[x].to_numpy(dtype=float)
        xv = xv * np.exp(shift) if log_x else xv + shift * max(1.0, np.ptp(xs_all))
        ax.errorbar(
            xv,
            agg["mean"],
            yerr=agg["std"].fillna(0.0),
            fmt="o",
            capsize=3,
            label=registry.label(model),
        )
    if log_x:
        ax.set_xscale("log")
        ax.set_xticks(xs_all)
        ax.set_xticklabels([str(v) for v in xs_all])
        ax.minorticks_off()
    ax.set_xlabel("number of robots N" if x == "n" else "neighbours k in the metric")
    ax.set_ylabel(axis_label(metric))
    ax.legend()


def select_runs(
    per_run: pd.DataFrame,
    traj: str = MAIN_CASE.traj,
    k: int | None = MAIN_CASE.k,
    n: int | None = None,
) -> pd.DataFrame:
    """Rows of a per-run table (eq. 5 means) for one trajectory, and optionally one k and one N."""
    keep = per_run["traj"] == traj
    if k is not None:
        keep &= per_run["k"] == k
    if n is not None:
        keep &= per_run["n"] == n
    return per_run[keep]


def figure_models(
    per_run: pd.DataFrame,
    metric: str,
    models: Sequence[str],
    title: str | None = None,
    x: str = "n",
) -> plt.Figure:
    """Models side by side on one metric versus N or k (Figures 4, 14, 15).

    Models without values for the metric (M_c of uM-C) are left out; the horizontal offset of
    the models is scaled so that neighbouring x values never overlap.
    """
    present = [m for m in models if per_run.loc[per_run["model"] == m, metric].notna().any()]
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    xs = np.sort(per_run[x].unique()).astype(float)
    palette = plt.get_cmap("tab10").colors
    colours = {m.name: palette[m.colour] for m in registry.MODELS.values()}
    ax.set_prop_cycle(color=[colours.get(m, "k") for m in present])  # one colour per model
    offset = 0.03
    if x != "n" and xs.size > 1:
        offset = 0.6 * np.diff(xs).min() / (np.ptp(xs) * max(1, len(present) - 1))
    metric_vs_n(ax, per_run[per_run["model"].isin(present)], metric, present, x=x, offset=offset)
    ax.set_xticks(xs)
    ax.set_xticklabels([f"{v:g}" for v in xs])
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


# One marker per registry model (its colour is the registry's), for figures that show every model.
_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "h", "<", ">", "p")


def model_style(name: str) -> dict:
    """Colour (``tab10`` index of the registry record) and marker (by registry position) of
    model ``name``: one distinct pair per model."""
    names = list(registry.MODELS)
    palette = plt.get_cmap("tab10").colors
    return {
        "color": palette[registry.MODELS[name].colour],
        "marker": _MARKERS[names.index(name) % len(_MARKERS)],
    }
