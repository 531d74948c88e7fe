"""An optimiser of the controller gains in a cheap model, and its check in the ground truth:
does the optimum found there hold in sub-uM (docs/design-study.md)?"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.analysis.stats import mann_whitney
from flockpipe.design import intervals
from flockpipe.design.study import run_setting, with_change
from flockpipe.io import register_schema
from flockpipe.scenario import Scenario

EVALUATION_COLUMNS = {
    "evaluation": pa.int32(),
    "mc": pa.float64(),
    "md": pa.float64(),
    "one_group_fraction": pa.float64(),
    "centroid_error": pa.float64(),
    "feasible": pa.bool_(),
    "chosen": pa.bool_(),
    "default": pa.bool_(),
}
"""One row per candidate the optimiser ran (in order, the config's setting first), with one
more float64 column per gain searched, named as its config key (``controller.k_u``)."""
register_schema("design_optimiser", EVALUATION_COLUMNS)


Evaluate = Callable[[dict[str, float]], dict[str, float]]


def evaluator(
    model: str, scenario: Scenario, n_robots: int, runs: int, seed: int, **options: Any
) -> Evaluate:
    """The function the optimiser calls: {gain: value} -> the means over ``runs`` runs of
    ``model`` at that setting of M_c, M_d, the fraction of runs one group at the last step and
    the centroid error."""

    def evaluate(gains: dict[str, float]) -> dict[str, float]:
        table, _ = run_setting(model, with_change(scenario, gains), n_robots, runs, seed, **options)
        return {
            "mc": float(table["mc"].mean()),
            "md": float(table["md"].mean()),
            "one_group_fraction": float((table["groups"] == 1).mean()),
            "centroid_error": float(table["centroid_error"].mean()),
        }

    return evaluate


def search(
    evaluate: Evaluate,
    bounds: Sequence[Mapping[str, Any]],
    default: Mapping[str, float],
    min_one_group: float,
    popsize: int,
    maxiter: int,
    seed: int,
) -> pd.DataFrame:
    """Maximise M_d over the gains of ``bounds`` (``[{name, low, high}]``) subject to the
    cohesion constraint (one-group fraction >= ``min_one_group``), by SciPy's differential
    evolution from ``seed``: :data:`EVALUATION_COLUMNS` with one column per gain.

    The config's setting (``default``, {name: value}) is the first candidate (``x0``), so the
    chosen setting is never worse in the optimised model than the config's when that is
    feasible. Each distinct candidate is simulated once (the objective and the constraint share
    it). ``chosen`` marks the feasible candidate of largest M_d (the first of equals); when none
    is feasible, the one closest to feasibility (largest one-group fraction, then M_d). No
    polishing step: the objective, a mean over runs from common start poses, is piecewise
    constant in the cohesion count and has no useful gradient.
    """
    from scipy.optimize import NonlinearConstraint, differential_evolution

    names = [b["name"] for b in bounds]
    limits = [(float(b["low"]), float(b["high"])) for b in bounds]
    seen: dict[tuple[float, ...], dict[str, float]] = {}

    def point(x: Sequence[float]) -> dict[str, float]:
        key = tuple(float(v) for v in x)
        if key not in seen:
            seen[key] = evaluate(dict(zip(names, key, strict=True)))
        return seen[key]

    x0 = [float(default[name]) for name in names]
    point(x0)
    differential_evolution(
        lambda x: -point(x)["md"],
        limits,
        constraints=NonlinearConstraint(lambda x: point(x)["one_group_fraction"], min_one_group, 1),
        x0=x0,
        popsize=popsize,
        maxiter=maxiter,
        polish=False,
        seed=seed,
    )
    table = pd.DataFrame(
        [{**dict(zip(names, key, strict=True)), **value} for key, value in seen.items()]
    )
    table.insert(0, "evaluation", np.arange(len(table), dtype=np.int32))
    table["feasible"] = table["one_group_fraction"] >= min_one_group - 1e-12
    table["default"] = table["evaluation"] == 0
    if table["feasible"].any():
        chosen = table.loc[table["feasible"], "md"].idxmax()
    else:
        chosen = table.sort_values(["one_group_fraction", "md"], ascending=False).index[0]
    table["chosen"] = table.index == chosen
    return table[[*EVALUATION_COLUMNS, *names]]


def chosen_gains(evaluations: pd.DataFrame, which: str) -> dict[str, float]:
    """{gain: value} of the optimiser's ``"optimum"`` (its chosen candidate) or ``"default"``
    (the config's setting) from :func:`search`'s table."""
    column = {"optimum": "chosen", "default": "default"}[which]
    row = evaluations[evaluations[column]].iloc[0]
    gains = [c for c in evaluations.columns if c.startswith("controller.")]
    return {g: float(row[g]) for g in gains}


CHECK_COLUMNS = (
    "metric", "runs", "default_mean", "default_std", "optimum_mean", "optimum_std",
    "difference", "predicted_difference", "u", "p", "optimum_low", "optimum_high",
)  # fmt: skip
"""Columns of :func:`check`'s table (results/design/check.csv)."""
CHECK_METRICS = ("mc", "md", "centroid_error", "one_group")
"""The rows of :func:`check`'s table: M_c [m], M_d, the centroid's mean distance to p_ref [m]
(the tracking the optimiser does not score) and the one-group indicator."""


def check(
    default: pd.DataFrame,
    optimum: pd.DataFrame,
    predicted: Mapping[str, float],
    confidence: float = 0.95,
) -> pd.DataFrame:
    """The optimiser's setting against the config's in the ground truth: per metric of
    :data:`CHECK_METRICS` (``one_group`` is 1 for a run that is one group at the last step),
    the means and standard deviations over runs, ``difference`` (optimum - default), the
    optimised model's ``predicted_difference``, and the two-sided Mann-Whitney U test of the
    two sets of runs (:func:`flockpipe.analysis.stats.mann_whitney`); on the ``one_group`` row,
    ``optimum_low`` and ``optimum_high``, the Wilson interval at ``confidence`` of the optimum's
    one-group fraction (:func:`flockpipe.design.intervals.cohesion_interval`). ``default`` and
    ``optimum``: run tables (:data:`RUN_COLUMNS`)."""
    rows = []
    for metric in CHECK_METRICS:
        if metric == "one_group":
            a = (default["groups"] == 1).astype(float).to_numpy()
            b = (optimum["groups"] == 1).astype(float).to_numpy()
            low, high = intervals.cohesion_interval(int(b.sum()), b.size, confidence)
        else:
            a, b = default[metric].to_numpy(float), optimum[metric].to_numpy(float)
            low = high = float("nan")
        u, p = mann_whitney(b, a)
        rows.append(
            {
                "metric": metric,
                "runs": min(a.size, b.size),
                "default_mean": float(a.mean()),
                "default_std": float(a.std(ddof=1)) if a.size > 1 else float("nan"),
                "optimum_mean": float(b.mean()),
                "optimum_std": float(b.std(ddof=1)) if b.size > 1 else float("nan"),
                "difference": float(b.mean() - a.mean()),
                "predicted_difference": float(predicted.get(metric, float("nan"))),
                "u": u,
                "p": p,
                "optimum_low": low,
                "optimum_high": high,
            }
        )
    return pd.DataFrame(rows, columns=list(CHECK_COLUMNS))


def predicted_differences(evaluations: pd.DataFrame) -> dict[str, float]:
    """Optimum - default of M_c, M_d, the centroid error and the one-group fraction in the
    optimised model."""
    best = evaluations[evaluations["chosen"]].iloc[0]
    base = evaluations[evaluations["default"]].iloc[0]
    return {
        "mc": float(best["mc"] - base["mc"]),
        "md": float(best["md"] - base["md"]),
        "centroid_error": float(best["centroid_error"] - base["centroid_error"]),
        "one_group": float(best["one_group_fraction"] - base["one_group_fraction"]),
    }


HOLDS, DOES_NOT_HOLD = "holds", "does not hold"
"""Verdicts of :func:`holds` besides :data:`flockpipe.design.intervals.UNDECIDED`."""


def holds(check_table: pd.DataFrame, alpha: float, min_one_group: float) -> tuple[str, str]:
    """Does the design found in the cheap model hold in the ground truth? (verdict, the reason
    in words, the tracking cost included).

    :data:`HOLDS` when, in sub-uM, the optimum's M_d is larger than the default's with p <
    ``alpha`` and the optimum is cohesive: the Wilson interval of its one-group fraction
    (``optimum_low``, ``optimum_high`` of :func:`check`) lies at or above ``min_one_group``.
    :data:`DOES_NOT_HOLD` when M_d is not larger at p < alpha, or the interval lies below
    ``min_one_group``; :data:`~flockpipe.design.intervals.UNDECIDED` when M_d is larger but
    the interval straddles ``min_one_group`` (too few runs to tell whether the flock holds
    together often enough)."""
    rows = check_table.set_index("metric")
    md, cohesion = rows.loc["md"], rows.loc["one_group"]
    better = md["difference"] > 0 and md["p"] < alpha
    together = intervals.interval_verdict(
        cohesion["optimum_low"], cohesion["optimum_high"], min_one_group,
        intervals.COHESIVE, intervals.NOT_COHESIVE,
    )  # fmt: skip
    one_group = round(cohesion["optimum_mean"] * cohesion["runs"])
    groups = (
        f"one group in {one_group:.0f} of {cohesion['runs']:.0f} runs (Wilson interval "
        f"{cohesion['optimum_low']:.2f} to {cohesion['optimum_high']:.2f}, threshold "
        f"{min_one_group:g}: {together})"
    )
    gain = f"M_d {md['difference']:+.3g} over the default (p = {md['p']:.3g}, alpha = {alpha:g})"
    costs = [
        f"{name} {rows.loc[metric, 'default_mean']:.3g} -> {rows.loc[metric, 'optimum_mean']:.3g}"
        f" ({rows.loc[metric, 'difference']:+.3g}{unit}, p = {rows.loc[metric, 'p']:.2g})"
        for metric, name, unit in (("centroid_error", "centroid error", " m"), ("mc", "M_c", " m"))
        if metric in rows.index and np.isfinite(rows.loc[metric, "default_mean"])
    ]
    why = f"{gain}; {groups}" + (f"; tracking: {', '.join(costs)}" if costs else "")
    if not better or together == intervals.NOT_COHESIVE:
        return DOES_NOT_HOLD, why
    if together == intervals.UNDECIDED:
        return intervals.UNDECIDED, why
    return HOLDS, why
