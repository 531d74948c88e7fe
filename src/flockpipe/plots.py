"""Every figure of the paper, one function each, numbered as in the paper.

Shared conventions: mean and standard deviation over runs versus N, models side by side with a
slight horizontal offset (as in the paper), labelled axes with units, PNG and SVG via :func:`save`.
Figure functions take tables (DataFrames) and return a matplotlib Figure; they never read files.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

METRIC_LABELS = {
    "mc": r"$\overline{\mathcal{M}}_c$ [m]",
    "md": r"$\overline{\mathcal{M}}_d$ [-]",
}
MODEL_LABELS = {
    "submicro": "sub-µM",
    "submicro-kin": "sub-µM (kin)",
    "mma": "µM-A",
    "mma-nokin": "µM-A (no kin)",
    "mma-uncal": "µM-A (uncalibrated)",
    "mmr-gmm": "µM-R (GMM)",
    "mmr-lattice": "µM-R (lattice)",
    "mmc-recorded": "µM-C (recorded)",
    "mmc-geometric": "µM-C (geometric)",
    "meanfield": "mean field",
}
plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": 150})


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
        ax.errorbar(xv, agg["mean"], yerr=agg["std"].fillna(0.0), fmt="o", capsize=3,
                    label=MODEL_LABELS.get(model, model))
    if log_x:
        ax.set_xscale("log")
        ax.set_xticks(xs_all)
        ax.set_xticklabels([str(v) for v in xs_all])
        ax.minorticks_off()
    ax.set_xlabel("number of robots N" if x == "n" else "neighbours k in the metric")
    ax.set_ylabel(METRIC_LABELS.get(metric, metric))
    ax.legend()


def comparison_figure(per_run: pd.DataFrame, metric: str, models: Sequence[str],
                      title: str | None = None, x: str = "n") -> plt.Figure:
    """One panel of models side by side on one metric (Figures 4, 5, 7, 8, 11, 13, 14, 15)."""
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    metric_vs_n(ax, per_run, metric, models, x=x)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig
