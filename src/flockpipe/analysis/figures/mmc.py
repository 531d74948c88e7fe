"""The figures of µM-C and the mean field: the zones and transition zones (Figure 6), µM-C with
recorded (Figure 7) and with geometric probabilities (Figure 8), and the mean field beside the
stochastic µM-C."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.patches import Circle, Wedge

from flockpipe import registry
from flockpipe.analysis.figures.common import ZONE_COLOURS, metric_vs_n


def _annulus(ax: plt.Axes, r0: float, r1: float, **style) -> None:
    """The ring r0 <= z < r1 around the robot at the origin, drawn with ``style``."""
    ax.add_patch(Wedge((0, 0), r1, 0, 360, width=r1 - r0, **style))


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
        _annulus(
            ax,
            r0,
            r1,
            color=ZONE_COLOURS[name],
            alpha=0.3,
            label=f"zone {name}: {r0:.2f}-{r1:.2f} m",
        )
    transitions = (
        ("R-F", R_R - w, R_R),
        ("F-R", R_R, R_R + w),
        ("F-A", R_A - w, R_A),
        ("A-F", R_A, R_A + w),
    )
    for name, r0, r1 in transitions:
        label = "transition zones (width 2VT)" if name == "R-F" else None
        _annulus(ax, r0, r1, facecolor="k", alpha=0.6, lw=0.0, label=label)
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


def _md_beside_mma(per_run: pd.DataFrame, model: str, title: str) -> plt.Figure:
    """One panel: ``model`` beside uM-A on M_d over N, mean +- std over runs."""
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    metric_vs_n(ax, per_run, "md", ["mma", model])
    ax.set_title(title)
    fig.tight_layout()
    return fig


def figure_mmc_recorded(per_run: pd.DataFrame) -> plt.Figure:
    """Figure 7: uM-C with recorded transition probabilities (Table 1) vs uM-A, M_d over N."""
    return _md_beside_mma(per_run, "mmc-recorded", "µM-C, recorded probabilities")


def figure_mmc_geometric(per_run: pd.DataFrame) -> plt.Figure:
    """Figure 8: uM-C with geometric probabilities and fitted Gamma (Table 2) vs uM-A on M_d."""
    return _md_beside_mma(
        per_run, "mmc-geometric", "µM-C, geometric probabilities + system identification"
    )


def figure_meanfield(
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
