"""What the summary reads (:class:`Inputs`) and the per-run values of a model drawn from it.

A claim that cannot be judged raises :class:`Missing`, whose message says what it lacks; the
claims table then shows *not available* with that message.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from flockpipe.analysis.metric_names import METRICS
from flockpipe.registry import label
from flockpipe.scenario import MAIN_CASE


class Missing(Exception):
    """A claim cannot be judged: what it needs is absent (the message says what)."""


@dataclass(frozen=True)
class Inputs:
    """Everything the summary reads; absent parts are empty tables (their models did not run).

    ``runs`` holds the per-run eq. 5 means of every model (columns model, traj, n, run, k, mc,
    md: the ``summary`` artifacts): every interval over runs is a bootstrap of these.
    ``speedups`` holds Table 3 with the median speed-up of repeated timings and their spread
    (columns speedup, speedup_lo, speedup_hi; without the spread no interval, so a speed claim
    is undecided). ``tolerance`` is the relative error a match allows (|model - reference| /
    |reference|, every match claim alike); ``seed`` and ``resamples`` fix every bootstrap.
    """

    errors: pd.DataFrame
    kinematics: pd.DataFrame
    speedups: pd.DataFrame
    sensitivity: pd.DataFrame
    models: Sequence[str]
    runs: pd.DataFrame = field(default_factory=pd.DataFrame)
    alpha: float = 0.05
    tolerance: float = 0.2
    seed: int = 2023
    resamples: int = 2000
    traj: str = MAIN_CASE.traj
    k: int = MAIN_CASE.k
    extra_tables: Mapping[str, pd.DataFrame] | None = None
    cost_accuracy: str | None = None
    """The cost-accuracy map's section (Markdown, flockpipe.analysis.costmap.summary_section),
    printed after Table 3; None leaves it out."""
    paper_claims: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Table 1's two claims per transition as (point, lo, hi, threshold) (the ``paper_claims``
    artifact of rule compare_paper, flockpipe.analysis.paper_compare.table1_claims)."""
    sections: Mapping[str, str] | None = None
    """Further Markdown sections by title (the paper's numbers beside ours, split time),
    printed after the claims table and the results beyond the paper."""
    causes: Mapping[str, str] | None = None
    """Per claim name, the one-line conclusion of the ablation that explains its miss
    (docs/why-models-miss.md), quoted in the cause column."""
    kinematics_timing: pd.DataFrame = field(default_factory=pd.DataFrame)
    """uM-A with and without kinematics timed in alternating batches in one job (the
    ``kinematics_timing`` artifact of rule kinematics_cost); empty: the saving is judged from
    Table 3's separate timings."""
    versions: str | None = None
    """The Python and library versions the inputs were made with, one sentence
    (:func:`flockpipe.versions.versions_text`), printed under the title; None leaves it out."""

    def scaled(self, factor: float) -> Inputs:
        """The same inputs judged at ``factor`` times the tolerance."""
        return replace(self, tolerance=self.tolerance * factor)


def main_rows(inp: Inputs, table: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``table`` on the main trajectory at the main k."""
    return table[(table["traj"] == inp.traj) & (table["k"] == inp.k)]


def run_values(inp: Inputs, model: str, metric: str, k: int | None = None) -> dict[int, np.ndarray]:
    """Per N, the per-run eq. 5 means of ``model`` on ``metric`` (main trajectory, at ``k`` or
    the main k), NaN dropped; raises :class:`Missing` where the model has none."""
    r = inp.runs
    if r.empty or model not in set(r["model"]):
        raise Missing(f"no per-run {label(model)} results on {METRICS[metric].name}")
    rows = r[(r["model"] == model) & (r["traj"] == inp.traj) & (r["k"] == (k or inp.k))]
    out = {}
    for n, g in rows.groupby("n"):
        v = g[metric].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            out[int(n)] = v
    if not out:
        raise Missing(
            f"no per-run {label(model)} results on {METRICS[metric].name} "
            f"({inp.traj}, k = {k or inp.k})"
        )
    return dict(sorted(out.items()))


@dataclass(frozen=True)
class Pair:
    """``model`` and ``reference`` on ``metric`` at their common N: the means over runs (``a``,
    ``b``, Series indexed by N) and the per-run values behind them (``runs_a``, ``runs_b``)."""

    model: str
    reference: str
    metric: str
    a: pd.Series
    b: pd.Series
    runs_a: Mapping[int, np.ndarray]
    runs_b: Mapping[int, np.ndarray]


def pair_of(inp: Inputs, model: str, reference: str, metric: str, k: int | None = None) -> Pair:
    ra, rb = run_values(inp, model, metric, k), run_values(inp, reference, metric, k)
    common = sorted(set(ra) & set(rb))
    if not common:
        raise Missing(f"no N with both {label(model)} and {label(reference)}")
    ra = {n: ra[n] for n in common}
    rb = {n: rb[n] for n in common}

    def means(r):
        return pd.Series({n: float(v.mean()) for n, v in r.items()}, dtype=float)

    return Pair(model, reference, metric, means(ra), means(rb), ra, rb)


def every(get: Callable, items: Iterable) -> list:
    """``get`` of each item; where some are missing, one :class:`Missing` that names them all."""
    got, missing = [], []
    for item in items:
        try:
            got.append(get(item))
        except Missing as m:
            missing.append(str(m))
    if missing:
        raise Missing("; ".join(missing))
    return got


def two_n(values: pd.Series, what: str) -> tuple[int, int]:
    """The smallest and the largest N of ``values``: a trend over N needs two of them."""
    if len(values) < 2:
        raise Missing(f"needs {what} at two N at least")
    return int(values.index[0]), int(values.index[-1])
