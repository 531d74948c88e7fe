"""The figures of µM-R's neighbourhood: the body-frame PDF of the neighbours' positions
(Figure 9A/B) and the selected GMM over it (Figure 10). µM-R against µM-A (Figures 11A/B and
13) is :func:`flockpipe.analysis.figures.common.figure_models`."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import EllipseCollection
from matplotlib.patches import Circle


def _pdf_panel(
    ax: plt.Axes, pdf: pd.DataFrame, traj: str, n: int, radius: float, cmap: str = "viridis"
) -> plt.cm.ScalarMappable:
    """Body-frame neighbour density of one N and trajectory, robot at the origin heading +x."""
    sub = pdf[(pdf["traj"] == traj) & (pdf["n"] == n)]
    if sub.empty:
        raise ValueError(f"no PDF for N = {n}, traj {traj!r}")
    xs = np.sort(sub["x"].unique())
    ys = np.sort(sub["y"].unique())
    grid = sub.pivot(index="y", columns="x", values="density").reindex(index=ys, columns=xs)
    half = 0.5 * (xs[1] - xs[0]) if xs.size > 1 else 0.5
    mesh = ax.imshow(
        grid.to_numpy(),
        origin="lower",
        cmap=cmap,
        aspect="equal",
        extent=(xs[0] - half, xs[-1] + half, ys[0] - half, ys[-1] + half),
    )
    ax.add_patch(Circle((0, 0), radius, fill=False, ls="--", lw=0.8, color="0.5"))
    ax.annotate(
        "",
        xy=(0.25, 0),
        xytext=(0, 0),
        arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5},
    )
    ax.plot(0, 0, "o", color="tab:red", ms=4)
    ax.set_xlim(-radius, radius)
    ax.set_ylim(-radius, radius)
    ax.set_xlabel("x, forward [m]")
    ax.set_ylabel("y, left [m]")
    ax.grid(False)
    return mesh


def figure_neighbour_pdf(
    pdf: pd.DataFrame, traj: str, n: int, radius: float, title: str | None = None
) -> plt.Figure:
    """Figure 9A/B: PDF of the neighbours' positions in the body frame (Section 5.2.1)."""
    fig, ax = plt.subplots(figsize=(4.6, 4.0))
    mesh = _pdf_panel(ax, pdf, traj, n, radius)
    fig.colorbar(mesh, ax=ax, label=r"density [1/m$^2$]")
    label = "static flock" if traj == "static" else "figure eight"
    ax.set_title(f"{title + ': ' if title else ''}N = {n}, {label}")
    fig.tight_layout()
    return fig


def figure_gmm(
    gmm: pd.DataFrame, pdf: pd.DataFrame, traj: str, n: int, radius: float, title: str = "Figure 10"
) -> plt.Figure:
    """Figure 10: the selected GMM's components (1 and 2 sigma ellipses, weights) over the PDF."""
    sel = gmm[(gmm["traj"] == traj) & (gmm["n"] == n) & gmm["selected"]]
    if sel.empty:
        raise ValueError(f"no selected GMM for N = {n}, traj {traj!r}")
    fig, ax = plt.subplots(figsize=(4.6, 4.0))
    _pdf_panel(ax, pdf, traj, n, radius, cmap="Greys")
    widths, heights, angles = [], [], []
    for row in sel.itertuples():
        vals, vecs = np.linalg.eigh(np.array([[row.cov_xx, row.cov_xy], [row.cov_xy, row.cov_yy]]))
        widths.append(2 * np.sqrt(vals[1]))
        heights.append(2 * np.sqrt(vals[0]))
        angles.append(np.degrees(np.arctan2(vecs[1, 1], vecs[0, 1])))
        ax.annotate(
            f"{row.weight:.2f}",
            (row.mean_x, row.mean_y),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=7,
            color="tab:blue",
        )
    offsets = sel[["mean_x", "mean_y"]].to_numpy()
    for scale, alpha in ((1.0, 0.9), (2.0, 0.5)):
        ax.add_collection(
            EllipseCollection(
                scale * np.array(widths),
                scale * np.array(heights),
                angles,
                units="xy",
                offsets=offsets,
                offset_transform=ax.transData,
                facecolors="none",
                edgecolors="tab:blue",
                alpha=alpha,
                linewidths=1.0,
            )
        )
    ax.plot(offsets[:, 0], offsets[:, 1], "x", color="tab:blue", ms=5)
    k = int(sel["n_components"].iloc[0])
    score = float(sel["silhouette"].iloc[0])
    label = "static flock" if traj == "static" else "figure eight"
    ax.set_title(f"{title}: N = {n}, {label}, K = {k} (silhouette {score:.2f})", fontsize=9)
    fig.tight_layout()
    return fig
