"""Markdown of the comparisons of :mod:`flockpipe.analysis.paper_compare`: each table under the
paper's table and section, and all of them as one page (results/tables/paper_comparison.md)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from flockpipe.analysis.markdown import markdown_table
from flockpipe.analysis.paper_compare import CONFIDENCE, SLOPE_FACTOR
from flockpipe.paper_numbers import KINEMATICS_P, TABLE1, TABLE2, TABLE3


def _interval(lo: float, hi: float) -> str:
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "–"
    return f"[{lo:.3g}, {hi:.3g}]"


def _intervals(table: pd.DataFrame, column: str) -> list[str]:
    """ "[lo, hi]" of ``column`` per row, from its ``_lo`` and ``_hi`` columns."""
    return [
        _interval(a, b) for a, b in zip(table[f"{column}_lo"], table[f"{column}_hi"], strict=True)
    ]


def table1_markdown(cells: pd.DataFrame) -> str:
    """Table 1 cell by cell: ours, the paper's, ratio and its interval."""
    out = cells[["transition", "n", "runs", "ours", "paper", "ratio"]].copy()
    out["ratio interval"] = _intervals(cells, "ratio")
    return markdown_table(out.rename(columns={"n": "N"}))


def trends_markdown(trends: pd.DataFrame) -> str:
    """Table 1's rows over N: steps, peaks, rank correlation and curvature with intervals."""
    out = pd.DataFrame(
        {
            "transition": trends["transition"],
            "steps ours": trends["steps_ours"].fillna("–"),
            "steps paper": trends["steps_paper"].fillna("–"),
            "steps agreeing": [
                "–" if pd.isna(a) else f"{int(a)} of {int(b)}"
                for a, b in zip(trends["steps_agree"], trends["steps"], strict=True)
            ],
            "peak ours": trends["peak_ours"].map(_count),
            "peak paper": trends["peak_paper"].map(_count),
            "Spearman rho": trends["rho"],
            "rho interval": _intervals(trends, "rho"),
            "rho threshold": trends["rho_threshold"],
            "curvature": trends["curvature"],
            "curvature interval": _intervals(trends, "curvature"),
            "curvature threshold": trends["curvature_threshold"],
            "paper's curvature": trends["curvature_paper"],
        }
    )
    return markdown_table(out)


def table2_markdown(table: pd.DataFrame) -> str:
    """Table 2: Gamma, ours beside the paper's, the ratio and its interval."""
    out = table[["gamma", "transition", "ours", "paper", "ratio"]].copy()
    out["ratio interval"] = _intervals(table, "ratio")
    return markdown_table(out)


def _yes_no(v) -> str:
    return "–" if pd.isna(v) else ("yes" if v else "no")


def _count(v) -> str:
    return "–" if pd.isna(v) else str(int(v))


def pvalues_markdown(table: pd.DataFrame) -> str:
    """Section 3.2: the p-value of each N, ours and the paper's, significant or not."""
    out = pd.DataFrame(
        {
            "N": table["n"],
            "runs (ours)": table["runs_ours"].map(_count),
            "p ours": table["p_ours"],
            "p paper": table["p_paper"].replace("", "–"),
            "significant ours": table["significant_ours"].map(_yes_no),
            "significant paper": table["significant_paper"].map(_yes_no),
            "agree": table["agree"].map(_yes_no),
        }
    )
    return markdown_table(out)


def table3_markdown(table: pd.DataFrame) -> str:
    """Table 3 as ratios ours / paper's, per model and N."""
    out = table[["label", "n", "ours", "paper", "ratio"]].copy()
    out["paper"] = [
        f"~{p:g}" if approx else p
        for p, approx in zip(table["paper"], table["approximate"], strict=True)
    ]
    return markdown_table(out.rename(columns={"label": "model", "n": "N"}))


def table2_note(table2: pd.DataFrame, resamples: int | None) -> str:
    """How Table 2's ratio interval was made, and which of the paper's values it holds."""
    if resamples is None or not np.isfinite(table2["ratio_lo"]).all():
        return "No interval: Table 2 was not refitted on resampled perturbation runs."
    rows = zip(table2["transition"], table2["ratio_lo"], table2["ratio_hi"], strict=True)
    inside = [f"Gamma_{t}" for t, lo, hi in rows if lo <= 1.0 <= hi]
    held = ", ".join(inside) if inside else "none"
    return (
        f"Ratio interval: {CONFIDENCE:.0%} percentile bootstrap of {resamples} refits of eq. 13, "
        "the perturbation runs of each fit N resampled with replacement and V of eq. 8 "
        "recomputed from them (`flockpipe.calibration.sysid_bootstrap.gamma_bootstrap`). "
        f"The paper's value (ratio 1) lies within it for: {held}."
    )


def comparison_markdown(
    table1: pd.DataFrame,
    trends: pd.DataFrame,
    table2: pd.DataFrame,
    pvalues: pd.DataFrame,
    table3: pd.DataFrame,
    alpha: float,
    n_resamples: int,
    seed: int,
    gamma_resamples: int | None = None,
) -> str:
    """The four comparisons side by side, each under the paper's table and section;
    ``gamma_resamples`` is the number of refits behind Table 2's interval (None: none)."""
    boot = (
        f"Intervals: {CONFIDENCE:.0%} percentile bootstrap over runs ({n_resamples} resamples, "
        f"seed {seed}), the runs of each N resampled independently."
    )
    parts = [
        "# The paper's numbers beside ours\n",
        f"{boot} A row's interval above its threshold reproduces the claim, below it does "
        "not, across it is undecided at these runs.\n",
        f"## {TABLE1.name} (Section {TABLE1.section}): recorded transition probabilities\n",
        table1_markdown(table1),
        f"\n### {TABLE1.name}'s rows over N (Sections 4.2, 4.2.1)\n",
        "Steps: the sign of each step over increasing N. Spearman rho: our row's rank "
        "correlation with the paper's over N; its threshold is the rank correlation unrelated "
        f"orders reach with probability alpha = {alpha:g}. Curvature: |s_lo - s_hi| / "
        "(|s_lo| + |s_hi|) of the slopes over the smaller and larger half of N (0 for a line); "
        f"the threshold is slopes differing by a factor {SLOPE_FACTOR:g}. 'all': the medians "
        "over the four transitions.\n",
        trends_markdown(trends),
        f"\n## {TABLE2.name} (Section {TABLE2.section}): Gamma\n",
        f"{table2_note(table2, gamma_resamples)}\n",
        table2_markdown(table2),
        f"\n## {KINEMATICS_P.name} (Section {KINEMATICS_P.section}): uM-A with vs without "
        "kinematics, M_c\n",
        f"Two-sided Mann-Whitney U test; significant at alpha = {alpha:g}. The paper's "
        '"< 0.001" is an upper bound.\n',
        pvalues_markdown(pvalues),
        f"\n## {TABLE3.name} (Section {TABLE3.section}): speed-ups, ours / paper's\n",
        table3_markdown(table3),
    ]
    return "\n".join(parts)
