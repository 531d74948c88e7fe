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

from flockpipe import registry  # noqa: E402

METRIC_LABELS = {
    "mc": r"$\overline{\mathcal{M}}_c$ [m]",
    "md": r"$\overline{\mathcal{M}}_d$ [-]",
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
    ax.set_ylabel(METRIC_LABELS.get(metric, metric))
    ax.legend()


def comparison_figure(
    per_run: pd.DataFrame,
    metric: str,
    models: Sequence[str],
    title: str | None = None,
    x: str = "n",
) -> plt.Figure:
    """One panel of models side by side on one metric (Figures 4, 5, 7, 8, 11, 13, 14, 15)."""
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    metric_vs_n(ax, per_run, metric, models, x=x)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


# ---- figures 1, 2, 3 (+ GIF), 4, 5, 6, 14, 15 ---------------------------------------------------
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402
from matplotlib.patches import Circle, Wedge  # noqa: E402

ZONE_COLOURS = {"R": "#d62728", "F": "#2ca02c", "A": "#1f77b4"}


def select_runs(
    per_run: pd.DataFrame, traj: str = "eight", k: int | None = 3, n: int | None = None
) -> pd.DataFrame:
    """Rows of a per-run table (eq. 5 means) for one trajectory, and optionally one k and one N."""
    keep = per_run["traj"] == traj
    if k is not None:
        keep &= per_run["k"] == k
    if n is not None:
        keep &= per_run["n"] == n
    return per_run[keep]


def models_figure(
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


def snapshot_figure(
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
    fig = models_figure(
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
    """Is each flock one flock? Per trajectory (one panel each), the fraction of runs that are
    one connected group at the last step versus N, one line per model (:func:`flockpipe.stats.
    cohesion_table`); dashed: the same at the first step (the placement)."""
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


def figure_zones(D: float, eps: float, R_S: float, R_p: float, V: float, T: float) -> plt.Figure:
    """Figure 6: the uM-C zones R, F, A around a robot and the transition zones of eq. 8, to scale.

    R: R_p <= z < D - eps, F: up to D + eps, A: up to R_S; each transition zone T_X-Y is an annulus
    of width 2 V T on the side of the boundary it crosses from. (A) the sensing disc, (B) radii.
    """
    from flockpipe.geometry import zone_radii

    R_R, R_A, R_S = zone_radii(D, eps, R_S)
    w = 2.0 * V * T
    fig, (ax, axr) = plt.subplots(
        1, 2, figsize=(9.0, 4.2), gridspec_kw={"width_ratios": [1.0, 1.3]}
    )
    zones = (("R", R_p, R_R), ("F", R_R, R_A), ("A", R_A, R_S))
    for name, r0, r1 in zones:
        ax.add_patch(
            Wedge(
                (0, 0),
                r1,
                0,
                360,
                width=r1 - r0,
                color=ZONE_COLOURS[name],
                alpha=0.3,
                label=f"zone {name}: {r0:.2f}-{r1:.2f} m",
            )
        )
    transitions = (
        ("R-F", R_R - w, R_R),
        ("F-R", R_R, R_R + w),
        ("F-A", R_A - w, R_A),
        ("A-F", R_A, R_A + w),
    )
    for name, r0, r1 in transitions:
        ax.add_patch(
            Wedge(
                (0, 0),
                r1,
                0,
                360,
                width=r1 - r0,
                facecolor="k",
                alpha=0.6,
                lw=0.0,
                label="transition zones (width 2VT)" if name == "R-F" else None,
            )
        )
    ax.add_patch(Circle((0, 0), R_p / 2, color="k", label=f"robot (diameter {R_p} m)"))
    ax.set_xlim(-R_S * 1.05, R_S * 1.05)
    ax.set_ylim(-R_S * 1.05, R_S * 1.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("(A)", loc="left")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    for name, r0, r1 in zones:
        axr.axvspan(r0, r1, color=ZONE_COLOURS[name], alpha=0.3)
        axr.text((r0 + r1) / 2, 0.9, name, ha="center", fontsize=10)
    for i, (name, r0, r1) in enumerate(transitions):
        y = 0.15 + 0.15 * i
        axr.broken_barh([(r0, r1 - r0)], (y, 0.1), facecolors="k")
        axr.text(r1 + 0.02, y + 0.05, f"$T_{{{name}}}$", va="center", fontsize=8)
    axr.set_xlim(0.0, R_S)
    axr.set_ylim(0.0, 1.0)
    axr.set_yticks([])
    axr.set_xlabel("distance z from the robot [m]")
    axr.set_title(
        f"(B) radii; transition width 2VT = {w * 100:.1f} cm (V = {V:.2f} m/s)",
        loc="left",
        fontsize=9,
    )
    fig.tight_layout()
    return fig


def fig07_mmc_recorded(per_run: pd.DataFrame) -> plt.Figure:
    """Figure 7: uM-C with recorded transition probabilities (Table 1) vs uM-A, M_d over N."""
    return comparison_figure(per_run, "md", ["mma", "mmc-recorded"], "µM-C, recorded probabilities")


def fig08_mmc_geometric(per_run: pd.DataFrame) -> plt.Figure:
    """Figure 8: uM-C with geometric probabilities and fitted Gamma (Table 2) vs uM-A on M_d."""
    return comparison_figure(
        per_run,
        "md",
        ["mma", "mmc-geometric"],
        "µM-C, geometric probabilities + system identification",
    )


def meanfield_figure(
    per_run: pd.DataFrame, curves: pd.DataFrame, n_robots: int, k_start: int
) -> plt.Figure:
    """Mean-field uM-C vs the stochastic uM-C (and uM-A): M_d over N (A), M_d[k] at one N (B).

    ``curves`` has columns model, step, md (mean over runs per step) for N = ``n_robots``.
    """
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10.0, 3.6))
    metric_vs_n(ax_a, per_run, "md", ["mma", "mmc-recorded", "meanfield"])
    ax_a.set_title("(A) eq. 5 means over N")
    for model, sub in curves.groupby("model"):
        ax_b.plot(sub["step"], sub["md"], lw=1.0, label=registry.label(model))
    ax_b.axvline(k_start, color="0.5", ls=":", lw=1.0)
    ax_b.set_xlabel("time step k")
    ax_b.set_ylabel(r"$\mathcal{M}_d[k]$ [-]")
    ax_b.set_title(f"(B) N = {n_robots}, mean over runs")
    ax_b.legend()
    fig.tight_layout()
    return fig


# ---- figures 9A/B, 10 (uM-R neighbourhood; 11A/B and 13 use models_figure) --------------------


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


def figure_cost_accuracy(points: pd.DataFrame) -> plt.Figure:
    """The cost-accuracy map (Section 6): each model's speed-up (log x) against its error.

    ``points`` is the table of :func:`flockpipe.costmap.cost_accuracy_points` (model, n, metric,
    reference, speedup, error, on_front). One row of panels per metric and reference (errors
    against sub-µM, then against µM-A), one column per N; the y axis is shared along a row.
    Points on the Pareto front are ringed in black and joined by a dashed line, from the slowest
    to the fastest. Points without a measured speed-up are left out.
    """
    points = points.dropna(subset=["speedup", "error"])
    refs = list(dict.fromkeys(points["reference"]))
    panels = [
        (metric, ref)
        for metric in ("mc", "md")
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
                name = METRIC_LABELS[metric].split(" [")[0]
                unit = " [m]" if metric == "mc" else ""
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


# ---- beyond the paper: the design study ---------------------------------------------------------


def figure_design_response(
    response: pd.DataFrame,
    models: Sequence[str],
    config_values: dict[str, float],
    min_one_group: float,
) -> plt.Figure:
    """The design study (:func:`flockpipe.design.response`): one row of panels per parameter,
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
            for ax, metric in zip(row[:2], ("mc", "md"), strict=True):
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
        for ax, metric in zip(row[:2], ("mc", "md"), strict=True):
            if spans[metric]:
                lo, hi = min(spans[metric]), max(spans[metric])
                pad = 0.08 * (hi - lo) if hi > lo else 0.01
                ax.set_ylim(lo - pad, hi + pad)
        for ax, ylabel in zip(
            row, [METRIC_LABELS["mc"], METRIC_LABELS["md"], "runs one group (last step)"],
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
