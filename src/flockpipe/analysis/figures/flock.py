"""The figures of sub-µM and µM-A, the flock itself: the controller's potential (Figure 1),
snapshots of a run to scale (Figures 2 and 3) and its GIF, µM-A with and without kinematics
(Figure 5), and whether each flock stays one flock."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import EllipseCollection, LineCollection

from flockpipe import registry
from flockpipe.analysis.figures.common import ZONE_COLOURS, figure_models


def figure_potential(D: float, eps: float, z_min: float, z_max: float = 2.0) -> plt.Figure:
    """Figure 1: potential psi(z) (eq. 1) and action function u(z) (eq. 2) with the ideal range."""
    from flockpipe.control import action_np, potential

    z = np.linspace(z_min, z_max, 600)
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2))
    curves = (
        (potential.py_func(z, D), r"potential $\psi(z)$ [m]", (0.0, 3.0)),
        (action_np(z, D, z_min), r"action $u(z)$ [-]", (-3.0, 1.2)),
    )
    for ax, (y, label, ylim), tag in zip(axes, curves, "AB", strict=True):
        ax.axvspan(
            D - eps,
            D + eps,
            color=ZONE_COLOURS["F"],
            alpha=0.2,
            label=r"ideal range $[\mathcal{D}-\epsilon, \mathcal{D}+\epsilon]$",
        )
        ax.axvline(D, color="k", lw=0.8, ls="--", label=rf"$\mathcal{{D}}$ = {D} m")
        ax.plot(z, y, color="k")
        ax.set_ylim(*ylim)
        ax.set_xlim(0.0, z_max)
        ax.set_xlabel("inter-robot distance z [m]")
        ax.set_ylabel(label)
        ax.set_title(f"({tag})", loc="left")
    axes[1].axhline(0.0, color="grey", lw=0.6)
    axes[0].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def _robot_artists(
    ax: plt.Axes,
    poses: np.ndarray,
    body_radius: float,
    colour: str = "tab:red",
    markers: bool = True,
):
    """Robot outlines to scale (circles of the body radius) and heading segments, for one step."""
    d = 2.0 * body_radius
    bodies = EllipseCollection(
        np.full(len(poses), d),
        np.full(len(poses), d),
        np.zeros(len(poses)),
        units="xy",
        offsets=poses[:, :2],
        offset_transform=ax.transData,
        facecolors="none",
        edgecolors=colour,
        linewidths=1.0,
    )
    ax.add_collection(bodies)
    heads = LineCollection(_heading_segments(poses, body_radius), colors=colour, linewidths=1.0)
    ax.add_collection(heads)
    if markers:
        ax.plot(poses[:, 0], poses[:, 1], "kx", ms=3)
    return bodies, heads


def _heading_segments(poses: np.ndarray, body_radius: float) -> np.ndarray:
    tip = poses[:, :2] + body_radius * np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], axis=1)
    return np.stack([poses[:, :2], tip], axis=1)


def _arena(ax: plt.Axes, reference: np.ndarray, extent: np.ndarray, margin: float = 0.5) -> None:
    ax.plot(
        reference[:, 0],
        reference[:, 1],
        color="grey",
        lw=1.0,
        ls="--",
        label="reference trajectory",
    )
    lo = np.minimum(extent.min(axis=0), reference.min(axis=0)) - margin
    hi = np.maximum(extent.max(axis=0), reference.max(axis=0)) + margin
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def figure_snapshot(
    traj: np.ndarray,
    reference: np.ndarray,
    body_radius: float,
    step: int,
    title: str | None = None,
    trail_steps: int = 100,
) -> plt.Figure:
    """Figures 2 and 3: top-down view of one run's flock at ``step``, robots to scale.

    ``traj`` is one run, shape (steps + 1, N, 3); ``reference`` the reference trajectory (M, 2).
    The last ``trail_steps`` positions of each robot are drawn as thin trails.
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    start = max(0, step - trail_steps)
    trails = np.transpose(traj[start : step + 1, :, :2], (1, 0, 2))
    ax.add_collection(LineCollection(trails, colors="tab:blue", linewidths=0.5, alpha=0.5))
    centroid = traj[: step + 1, :, :2].mean(axis=1)
    ax.plot(centroid[:, 0], centroid[:, 1], color="tab:orange", lw=1.0, label="flock centroid")
    _robot_artists(ax, traj[step], body_radius)
    _arena(ax, reference, traj[:, :, :2].reshape(-1, 2))
    ax.legend(loc="upper right", fontsize=8)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def save_animation(
    traj: np.ndarray,
    reference: np.ndarray,
    body_radius: float,
    path: str | Path,
    dt: float,
    frames: int = 60,
    fps: int = 10,
    dpi: int = 60,
) -> Path:
    """Animated GIF of one run (steps + 1, N, 3): ``frames`` evenly spaced steps, to scale."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    steps = np.unique(np.linspace(0, traj.shape[0] - 1, frames).astype(int))
    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    bodies, heads = _robot_artists(ax, traj[0], body_radius, markers=False)
    _arena(ax, reference, traj[:, :, :2].reshape(-1, 2))
    label = ax.set_title("")

    def update(step):
        bodies.set_offsets(traj[step, :, :2])
        heads.set_segments(_heading_segments(traj[step], body_radius))
        label.set_text(f"t = {step * dt:5.1f} s")
        return bodies, heads, label

    anim = FuncAnimation(fig, update, frames=steps, blit=False)
    tmp = path.with_name(f".{path.name}.tmp.gif")
    anim.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi)
    tmp.replace(path)
    plt.close(fig)
    return path


def figure_kinematics(per_run: pd.DataFrame, tests: pd.DataFrame, metric: str = "mc") -> plt.Figure:
    """Figure 5: uM-A with vs without kinematics on one metric, Mann-Whitney p above each N."""
    fig = figure_models(
        per_run, metric, ["mma", "mma-nokin"], title="µM-A with vs without kinematics"
    )
    ax = fig.axes[0]
    rows = tests[tests["metric"] == metric]
    for r in rows.itertuples():
        ax.annotate(
            f"p={r.p:.2g}",
            (r.n, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0, -10),
            textcoords="offset points",
            ha="center",
            fontsize=7,
        )
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.12 * (hi - lo))
    return fig


def figure_cohesion(cohesion: pd.DataFrame) -> plt.Figure:
    """Is each flock one flock? Per trajectory (one panel each), the fraction of runs that are one
    connected group at the last step versus N, one line per model
    (:func:`flockpipe.analysis.stats.cohesion_table`); dashed: the same at the first step (the
    placement)."""
    trajs = sorted(cohesion["traj"].unique())
    fig, axes = plt.subplots(1, len(trajs), figsize=(4.2 * len(trajs), 3.4), squeeze=False)
    for ax, traj in zip(axes[0], trajs, strict=True):
        for model, rows in cohesion[cohesion["traj"] == traj].groupby("model"):
            rows = rows.sort_values("n")
            label = registry.label(model)
            line = ax.plot(rows["n"], rows["one_group"] / rows["runs"], "o-", label=label)[0]
            ax.plot(rows["n"], rows["one_group_start"] / rows["runs"], ":", color=line.get_color())
        ax.set_xscale("log")
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("N")
        ax.set_title(traj)
    axes[0, 0].set_ylabel("runs one group at the last step")
    axes[0, -1].legend(fontsize=8)
    fig.tight_layout()
    return fig
