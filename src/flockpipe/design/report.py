"""The design study's section of results/design/summary.md: what was studied, the agreement
table, the optimiser's result and its check in sub-uM."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from flockpipe.analysis.markdown import markdown_table
from flockpipe.design import intervals
from flockpipe.design.optimise import holds
from flockpipe.registry import label


def _describe(tag: str) -> str:
    """A best-setting tag as printed: the empty tag (no cohesive setting) in words."""
    return tag or "none cohesive"


def summary_section(
    agreement_table: pd.DataFrame,
    check_table: pd.DataFrame,
    evaluations: pd.DataFrame,
    context: Mapping[str, Any],
) -> str:
    """The Markdown section "Design with the models" (results/design/summary.md): what was
    studied, the agreement table, the optimiser's result and its check in sub-uM.

    ``context``: n_robots, trajectory, k, alpha, min_one_group, optimiser_model, check_model,
    runs (a text: the runs of each model), resamples (of the bootstrap intervals)."""
    c = context
    out = ["## Design with the models (target `design`, not part of `all`)\n"]
    out.append(
        f"Each parameter varied alone at N = {c['n_robots']} on the {c['trajectory']} "
        f"trajectory ({c['runs']}); design score: M_d (k = {c['k']}, eq. 5 mean over runs); a "
        f"setting is cohesive when at least {c['min_one_group']:.0%} of its runs are one group "
        "at the last step. Spearman: rank correlation of a model's mean score per setting with "
        "sub-uM's; best: the cohesive setting of largest M_d; range_se, ref_range_se: the "
        "spread of the model's and of sub-uM's scores in units of their standard error. "
        f"Intervals: percentile bootstrap over runs ({c['resamples']} resamples, each model's "
        f"runs drawn with replacement, the same draw at all its settings), at "
        f"{1 - c['alpha']:.0%}; ranking: rho's interval against rho_critical, the smallest rho "
        f"a one-sided rank test at {c['alpha']:g} accepts for that many settings; "
        "same_best_fraction: the resamples in which both choose the same setting "
        f"(same at {1 - c['alpha']:.0%} or more, different at {c['alpha']:.0%} or less); "
        f'"{intervals.UNDECIDED}" where the interval straddles the threshold '
        "(docs/design-study.md).\n"
    )
    view = agreement_table.assign(
        model=agreement_table["model"].map(label),
        best=agreement_table["best"].map(_describe),
        best_ref=agreement_table["best_ref"].map(_describe),
    )
    out.append(markdown_table(view))
    gains = [col for col in evaluations.columns if col.startswith("controller.")]
    best = evaluations[evaluations["chosen"]].iloc[0]
    base = evaluations[evaluations["default"]].iloc[0]
    feasible = int(evaluations["feasible"].sum())
    setting = ", ".join(f"{g} = {best[g]:.4g}" for g in gains)
    default = ", ".join(f"{g} = {base[g]:.4g}" for g in gains)
    out.append(f"### Optimiser ({label(c['optimiser_model'])}, differential evolution)\n")
    out.append(
        f"{len(evaluations)} candidates, {feasible} cohesive. Chosen: {setting} (M_d "
        f"{best['md']:.3f}, one group in {best['one_group_fraction']:.0%} of the runs, centroid "
        f"{best['centroid_error']:.2f} m from p_ref) against the config's {default} (M_d "
        f"{base['md']:.3f}, {base['one_group_fraction']:.0%}, {base['centroid_error']:.2f} m).\n"
    )
    verdict, why = holds(check_table, c["alpha"], c["min_one_group"])
    out.append(f"### The optimum in {label(c['check_model'])} (Mann-Whitney U, two-sided)\n")
    out.append(
        "optimum_low, optimum_high: the Wilson interval, at "
        f"{1 - c['alpha']:.0%}, of the optimum's fraction of runs one group at the last step.\n"
    )
    out.append(markdown_table(check_table))
    cheap, truth = label(c["optimiser_model"]), label(c["check_model"])
    if verdict == intervals.UNDECIDED:
        headline = f"Whether the design found in {cheap} holds in {truth} is {verdict}"
    else:
        headline = f"The design found in {cheap} {verdict} in {truth}"
    out.append(f"**{headline}**: {why}.\n")
    return "\n".join(out)


def runs_text(runs: Mapping[str, int]) -> str:
    """'sub-uM 20 runs, uM-A 20 runs, ...' of {model: runs}."""
    return ", ".join(f"{label(m)} {r} runs" for m, r in runs.items())
