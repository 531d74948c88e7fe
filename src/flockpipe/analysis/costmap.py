"""The cost-accuracy map (Section 6): every model at its speed-up (Table 3) against its error.

Section 6 of the paper weighs the models in words: µM-C is the fastest, µM-A the most accurate,
µM-R the least precise, and the speed-up grows by orders of magnitude from sub-µM to µM-C. This
module puts numbers on that trade-off. Each point is one model at one N and one metric:

- **speed-up**: the pipeline's measured Table 3 value (``speedups.parquet``, column
  ``speedup`` = simulated 120 s / CPU seconds of one run on one thread, JIT excluded);
- **error**: ``abs_error`` of :func:`flockpipe.analysis.stats.compare`, the same function that
  writes ``stats/model_errors.parquet``: the absolute difference between the model's and the
  reference's means over runs of the per-run eq. 5 time means (steps k >= k_start), at one
  trajectory and one metric k. In metres for M_c, a fraction for M_d.

Every model is placed against the ground truth (sub-µM). The models calibrated against µM-A
(µM-C, the mean field, µM-R) are placed a second time against µM-A, their reference in the
paper's hierarchy (:func:`flockpipe.registry.references`); those rows are the
``model_errors`` rows of the same trajectory and k. Each reference itself is a point at error 0
(by definition), so the front of a panel starts at the model it is measured against.

The Pareto front is taken per N, metric and reference: a point is on it when no other point of
that group is at least as fast and at least as accurate, and strictly better in one of the two.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.analysis.markdown import markdown_table, span
from flockpipe.analysis.metric_names import METRICS
from flockpipe.analysis.stats import compare
from flockpipe.io import register_schema
from flockpipe.registry import GROUND_TRUTH, MODELS, label, main_models

COST_ACCURACY_COLUMNS: dict[str, pa.DataType] = {
    "model": pa.string(),
    "n": pa.int32(),
    "metric": pa.string(),
    "reference": pa.string(),
    "speedup": pa.float64(),
    "error": pa.float64(),
    "on_front": pa.bool_(),
}
register_schema("cost_accuracy", COST_ACCURACY_COLUMNS)


def reference_pairs() -> list[tuple[str, str]]:
    """(model, reference) of every point of the map, in registry order: each model against the
    ground truth, each model whose registry reference is another model also against that one,
    and each reference against itself (its anchor at error 0)."""
    pairs = [(m, GROUND_TRUTH) for m in MODELS]
    for m in MODELS.values():
        ref = m.reference
        if ref is not None and ref != GROUND_TRUTH:
            if (ref, ref) not in pairs:
                pairs.append((ref, ref))
            pairs.append((m.name, ref))
    return pairs


def pareto_front(speedup: Iterable[float], error: Iterable[float]) -> np.ndarray:
    """Which points are on the Pareto front of higher speed-up and lower error.

    ``speedup`` and ``error`` have one value per point (shape (P,)). Point i is on the front when
    both its values are finite and no other finite point j has speedup_j >= speedup_i and
    error_j <= error_i with one of the two strict. Equal points are both on it (neither
    dominates the other). Returns a bool array of shape (P,).
    """
    s = np.asarray(list(speedup), dtype=float)
    e = np.asarray(list(error), dtype=float)
    if s.shape != e.shape:
        raise ValueError(f"speedup {s.shape} and error {e.shape} differ in shape")
    # [i, j]: j dominates i (a comparison with NaN is False, so a NaN point dominates nothing)
    at_least = (s[None, :] >= s[:, None]) & (e[None, :] <= e[:, None])
    strictly = (s[None, :] > s[:, None]) | (e[None, :] < e[:, None])
    dominated = (at_least & strictly).any(axis=1)
    return np.isfinite(s) & np.isfinite(e) & ~dominated


def cost_accuracy_points(
    per_run: pd.DataFrame, speedups: pd.DataFrame, traj: str, k: int
) -> pd.DataFrame:
    """The points of the map, one row per model, N, metric and reference.

    ``per_run``: per-run eq. 5 means (the ``summary`` artifacts: model, traj, n, run, k, mc,
    md); ``speedups``: Table 3 (model, n, speedup). The errors are taken at trajectory ``traj``
    and metric k ``k``. A model without the metric (M_c of µM-C) has no row for it; a model
    without a measured speed-up has speedup NaN and is never on the front. Columns
    :data:`COST_ACCURACY_COLUMNS`.
    """
    runs = per_run[(per_run["traj"] == traj) & (per_run["k"] == k)]
    present = set(runs["model"])
    frames = [compare(runs, m, r) for m, r in reference_pairs() if m in present and r in present]
    frames = [f for f in frames if not f.empty]
    if not frames:
        return pd.DataFrame(columns=list(COST_ACCURACY_COLUMNS)).astype(
            {"n": "int32", "speedup": float, "error": float, "on_front": bool}
        )
    errors = pd.concat(frames, ignore_index=True)
    points = errors[["model", "n", "metric", "reference", "abs_error"]].rename(
        columns={"abs_error": "error"}
    )
    speed = speedups[["model", "n", "speedup"]].astype({"n": "int64"})
    points = points.astype({"n": "int64"}).merge(speed, on=["model", "n"], how="left")
    points["on_front"] = False
    for _, group in points.groupby(["n", "metric", "reference"]):
        points.loc[group.index, "on_front"] = pareto_front(group["speedup"], group["error"])
    rank = {name: (m.level, i) for i, (name, m) in enumerate(MODELS.items())}
    points = points.sort_values(
        ["metric", "reference", "n", "model"],
        key=lambda c: c.map(rank) if c.name in ("model", "reference") else c,
    )
    points = points.astype({"n": "int32", "on_front": bool}).reset_index(drop=True)
    return points[list(COST_ACCURACY_COLUMNS)]


def _speed(v: float) -> str:
    """A speed-up to 3 significant digits, thousands separated: 'x38,300', 'x8.57'."""
    return f"x{float(f'{v:.3g}'):,.0f}" if v >= 100 else f"x{v:.3g}"


def _tally(counts: pd.Series, n_total: int) -> str:
    return ", ".join(f"{label(m)} at {c} of {n_total} N" for m, c in counts.items())


def trade_off(points: pd.DataFrame) -> list[str]:
    """The paper's Section 6 trade-off in our numbers, one sentence each, against the ground
    truth: µM-A's speed-up over sub-µM and its error, and per metric which of the three main
    cheaper models (:func:`flockpipe.registry.main_models` of levels 1-3: µM-A, µM-R (GMM),
    µM-C (recorded)) is the fastest and which the most accurate, at how many N."""
    gt = points[points["reference"] == GROUND_TRUTH]
    three = [m for m in main_models() if 1 <= MODELS[m].level <= 3]
    out = []
    speed = gt.drop_duplicates(["model", "n"]).pivot(index="n", columns="model", values="speedup")
    spatial = next((m for m in three if MODELS[m].level == 1), None)
    if spatial in speed and GROUND_TRUTH in speed:
        ratio = (speed[spatial] / speed[GROUND_TRUTH]).dropna()
        errs = ", ".join(
            f"{span(gt[(gt['model'] == spatial) & (gt['metric'] == m)]['error'], _err)} "
            f"on {METRICS[m].name}"
            for m in METRICS
            if ((gt["model"] == spatial) & (gt["metric"] == m)).any()
        )
        if not ratio.empty:
            out.append(
                f"{label(spatial)} runs {span(ratio, _ratio_text)} faster than "
                f"{label(GROUND_TRUTH)} over N = {', '.join(map(str, ratio.index))}, at an "
                f"error of {errs}."
            )
    for metric, rows in gt[gt["model"].isin(three)].groupby("metric", sort=True):
        ns = rows["n"].nunique()
        best = rows.loc[rows.groupby("n")["error"].idxmin(), "model"].value_counts()
        timed = rows.dropna(subset=["speedup"])
        fast = timed.loc[timed.groupby("n")["speedup"].idxmax(), "model"].value_counts()
        models = ", ".join(label(m) for m in three if m in set(rows["model"]))
        out.append(
            f"On {METRICS[metric].name}, of {models}: the fastest is {_tally(fast, ns)}; "
            f"the most accurate against {label(GROUND_TRUTH)} is {_tally(best, ns)}."
        )
    out.extend(_cancelling(points))
    return out


def _cancelling(points: pd.DataFrame) -> list[str]:
    """How often a model placed against two references is closer to the ground truth than to
    its own reference. error_gt = error_ref + (reference - ground truth) in signed terms, so
    |error_gt| < |error_ref| only where the model's difference from its reference has the
    opposite sign to the reference's own difference from the ground truth."""
    keys = ["model", "n", "metric"]
    gt = points[points["reference"] == GROUND_TRUTH].set_index(keys)["error"]
    out = []
    for ref, rows in points[points["reference"] != GROUND_TRUTH].groupby("reference"):
        rows = rows[rows["model"] != ref].set_index(keys)["error"]
        both = pd.concat({"ref": rows, "gt": gt}, axis=1, join="inner").dropna()
        if both.empty:
            continue
        closer = int((both["gt"] < both["ref"]).sum())
        out.append(
            f"The models calibrated on {label(ref)} are closer to {label(GROUND_TRUTH)} than to "
            f"{label(ref)} in {closer} of {len(both)} cases (model, N, metric): there their "
            f"difference from {label(ref)} and {label(ref)}'s own from {label(GROUND_TRUTH)} "
            "have opposite signs and partly cancel."
        )
    return out


def _err(v: float) -> str:
    return f"{v:.2g}"


def _ratio_text(v: float) -> str:
    """A ratio to 3 significant digits: '8.57x'."""
    return f"{v:.3g}x"


def front_table(points: pd.DataFrame) -> pd.DataFrame:
    """One row per metric, reference and N: the models on the front from the slowest to the
    fastest, each as 'label (speed-up, error)'."""
    rows = []
    front = points[points["on_front"]]
    for (metric, ref, n), group in front.groupby(["metric", "reference", "n"], sort=False):
        cells = [
            f"{label(r.model)} ({_speed(r.speedup)}, {_err(r.error)})"
            for r in group.sort_values("speedup").itertuples()
        ]
        rows.append((METRICS[metric].name, label(ref), n, ", ".join(cells)))
    return pd.DataFrame(rows, columns=["metric", "against", "N", "front: model (speed-up, error)"])


def summary_section(points: pd.DataFrame, traj: str, k: int) -> str:
    """The Markdown section of results/summary.md that captions the map: the paper's Section 6
    trade-off in words, our numbers on it (:func:`trade_off`) and the front of every panel."""
    out = ["## Cost-accuracy map (Section 6)\n"]
    out.append(
        "Figure `figures/cost_accuracy.png`. The paper's Section 6 calls the choice between "
        "µM-A, µM-R and µM-C a trade-off: µM-C is the fastest, µM-A the most accurate and µM-R "
        "the least precise; µM-A gains about an order of magnitude of speed-up over sub-µM, "
        "µM-R more, most at large N, and µM-C up to four orders. The map puts each model at its "
        "measured Table 3 speed-up (log scale) against its error, |mean over runs of its eq. 5 "
        f"means - the reference's| (trajectory {traj}, k = {k}), per N and metric: against "
        "sub-µM, and for the models calibrated on µM-A also against µM-A. A point is on the "
        "Pareto front when no other point of its panel is at least as fast and at least as "
        "accurate, and better in one.\n"
    )
    if points.empty:
        out.append("_not available_\n")
        return "\n".join(out)
    out.append("Our numbers: " + " ".join(trade_off(points)) + "\n")
    out.append("The front of each panel (every point: `tables/cost_accuracy.csv`):\n")
    out.append(markdown_table(front_table(points)))
    return "\n".join(out)
