"""The figures of every level at once: the cost-accuracy map (Section 6) and, beyond the paper,
the design study's responses."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import pandas as pd

from flockpipe import registry
from flockpipe.analysis.figures.common import model_style
from flockpipe.analysis.metric_names import METRICS, axis_label


def figure_cost_accuracy(points: pd.DataFrame) -> plt.Figure:
    """The cost-accuracy map (Section 6): each model's speed-up (log x) against its error.

    ``points`` is the table of :func:`flockpipe.analysis.costmap.cost_accuracy_points` (model, n,
    metric, reference, speedup, error, on_front). One row of panels per metric and reference (errors
    against sub-µM, then against µM-A), one column per N; the y axis is shared along a row. Points
    on the Pareto front are ringed in black and joined by a dashed line, from the slowest to the
    fastest. Points without a measured speed-up are left out."""
    points = points.dropna(subset=["speedup", "error"])
    refs = list(dict.fromkeys(points["reference"]))
    panels = [
        (metric, ref)
        for metric in METRICS
        for ref in refs
        if ((points["metric"] == metric) & (points["reference"] == ref)).any()
    ]
    ns = sorted(points["n"].unique())
    fig, axes = plt.subplots(
        max(1, len(panels)),
        max(1, len(ns)),
        figsize=(2.9 * max(1, len(ns)) + 0.4, 2.5 * max(1, len(panels)) + 0.9),
        sharex=True,
        sharey="row",
        squeeze=False,
    )
    seen: dict[str, plt.Artist] = {}
    for row, (metric, ref) in enumerate(panels):
        for col, n in enumerate(ns):
            ax = axes[row, col]
            sub = points[(points["metric"] == metric) & (points["reference"] == ref)]
            sub = sub[sub["n"] == n]
            front = sub[sub["on_front"]].sort_values("speedup")
            ax.plot(front["speedup"], front["error"], "--", color="0.35", lw=1, zorder=1)
            for r in sub.itertuples():
                style = model_style(r.model)
                art = ax.scatter(r.speedup, r.error, s=36, zorder=3, **style)
                seen.setdefault(r.model, art)
            ax.scatter(
                front["speedup"], front["error"], s=110, facecolors="none", edgecolors="k",
                linewidths=1.0, zorder=2,
            )  # fmt: skip
            ax.set_xscale("log")
            if row == 0:
                ax.set_title(f"N = {n}")
            if row == len(panels) - 1:
                ax.set_xlabel("speed-up (Table 3)")
            if col == 0:
                name, unit = METRICS[metric].symbol, METRICS[metric].unit
                unit = "" if unit == "-" else f" [{unit}]"
                ax.set_ylabel(f"|error| of {name}{unit}\nagainst {registry.label(ref)}")
        top = points.loc[(points["metric"] == metric) & (points["reference"] == ref), "error"].max()
        top = top if top > 0 else 1.0
        axes[row, 0].set_ylim(-0.04 * top, 1.08 * top)  # the row shares it; anchors at 0 show
    by_level = sorted(registry.MODELS.values(), key=lambda m: m.level)
    handles = [seen[m.name] for m in by_level if m.name in seen]
    labels = [m.label for m in by_level if m.name in seen]
    ring = plt.Line2D([], [], ls="--", color="0.35", marker="o", mfc="none", mec="k", ms=9)
    fig.legend(
        [*handles, ring], [*labels, "Pareto front"], loc="lower center",
        ncol=min(len(labels) + 1, 5), fontsize=8, frameon=False,
    )  # fmt: skip
    fig.tight_layout(rect=(0, 0.6 / fig.get_figheight(), 1, 1))
    return fig


def figure_design_response(
    response: pd.DataFrame,
    models: Sequence[str],
    config_values: dict[str, float],
    min_one_group: float,
) -> plt.Figure:
    """The design study (:func:`flockpipe.design.study.response`): one row of panels per parameter,
    M_c [m], M_d [-] and the fraction of runs that are one group at the last step against the
    parameter's value, one line per model: the mean over runs with a band of +- one standard
    deviation over runs. A model without cohesion (uM-R, one robot among a drawn neighbourhood)
    has no cohesion line, and its spread, that of one robot's metric, is drawn as dashed edges
    that the axes may clip: the y-range covers every mean and the bands of the flock models, so
    that uM-R's wide spread (about 0.4 on M_d) does not flatten the others. Dotted: the config's
    value; dashed grey: the cohesion constraint ``min_one_group``."""
    params = list(dict.fromkeys(response["parameter"]))
    palette = plt.get_cmap("tab10").colors
    fig, axes = plt.subplots(
        len(params), 3, figsize=(11.0, 3.0 * len(params)), squeeze=False, sharex="row"
    )
    for row, param in zip(axes, params, strict=True):
        rows = response[response["parameter"] == param]
        spans: dict[str, list[float]] = {"mc": [], "md": []}
        for model in models:
            sub = rows[rows["model"] == model].sort_values("value")
            if sub.empty:
                continue
            colour = palette[registry.MODELS[model].colour] if model in registry.MODELS else "k"
            flock = sub["one_group_fraction"].notna().any()
            x = sub["value"].to_numpy(float)
            for ax, metric in zip(row[:2], METRICS, strict=True):
                mean = sub[f"{metric}_mean"].to_numpy(float)
                spread = sub[f"{metric}_std"].fillna(0.0).to_numpy(float)
                name = registry.label(model) + ("" if flock else " (dashed: +-1 std)")
                ax.plot(x, mean, "o-", color=colour, label=name, ms=3)
                if flock:
                    ax.fill_between(x, mean - spread, mean + spread, color=colour, alpha=0.15, lw=0)
                    spans[metric] += [*(mean - spread), *(mean + spread)]
                else:
                    ax.plot(x, mean - spread, "--", x, mean + spread, "--", color=colour, lw=0.8)
                    spans[metric] += list(mean)
            if flock:
                row[2].plot(x, sub["one_group_fraction"], "o-", color=colour, ms=3)
        for ax, metric in zip(row[:2], METRICS, strict=True):
            if spans[metric]:
                lo, hi = min(spans[metric]), max(spans[metric])
                pad = 0.08 * (hi - lo) if hi > lo else 0.01
                ax.set_ylim(lo - pad, hi + pad)
        for ax, ylabel in zip(
            row, [*map(axis_label, METRICS), "runs one group (last step)"],
            strict=True,
        ):  # fmt: skip
            if param in config_values:
                ax.axvline(config_values[param], color="grey", ls=":", lw=1)
            ax.set_xlabel(param)
            ax.set_ylabel(ylabel)
        row[2].axhline(min_one_group, color="grey", ls="--", lw=1)
        row[2].set_ylim(-0.05, 1.05)
    axes[0, 1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
