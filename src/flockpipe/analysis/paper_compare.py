"""Our numbers beside the paper's (:mod:`flockpipe.paper_numbers`), with intervals.

Two implementations of one study are compared where they can be: the ratio ours / paper's of
each number, and the shape over N of Table 1 (which way each step goes, where a row peaks, the
rank correlation of ours with the paper's), not absolute equality (our ground truth is MuJoCo,
the paper's Webots).

Intervals are percentile bootstraps over runs (:func:`bootstrap_runs`: ``scipy.stats.bootstrap``,
``method="percentile"``, a stated ``n_resamples``, ``rng=np.random.default_rng(seed)``): the runs
of each N are resampled independently, and Table 1's p of a resample are its pooled counts over
its pooled exposures (the ``transition_runs`` table, per run), as Table 1 itself is.

Every function returns a DataFrame (:mod:`flockpipe.analysis.paper_markdown` renders them). A
claims-ready result is (point, lo, hi, threshold) per row: :func:`interval_side` says whether the
interval lies above the threshold, below it or straddles it (undecided at these runs).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.stats import bootstrap, pearsonr, rankdata

from flockpipe.calibration.sysid import GAMMA_NAMES
from flockpipe.calibration.transitions import TRANSITIONS
from flockpipe.io import register_schema
from flockpipe.paper_numbers import KINEMATICS_P, TABLE1, TABLE2, TABLE3, TABLE3_APPROXIMATE
from flockpipe.registry import MODELS, label
from flockpipe.scenario import MAIN_CASE

CONFIDENCE = 0.95
"""Level of every percentile interval."""

SLOPE_FACTOR = 2.0
"""A row of Table 1 changes non-linearly with N when its slope over the larger half of N
differs from that over the smaller half by more than this factor (or changes sign); see
:func:`curvature`."""

Statistic = Callable[[Sequence[np.ndarray]], np.ndarray]

_F, _S, _I = pa.float64(), pa.string(), pa.int32()
SCHEMAS: dict[str, dict[str, pa.DataType]] = {
    "paper_table1": {
        "transition": _S,
        "n": _I,
        "runs": _I,
        **dict.fromkeys(("ours", "paper", "ratio", "ratio_lo", "ratio_hi"), _F),
    },
    "paper_trends": {
        "transition": _S,
        "ns": _S,
        "steps_ours": _S,
        "steps_paper": _S,
        **dict.fromkeys(("steps_agree", "steps", "peak_ours", "peak_paper"), _I),
        **dict.fromkeys(("rho", "rho_lo", "rho_hi", "rho_threshold"), _F),
        **dict.fromkeys(("curvature", "curvature_lo", "curvature_hi"), _F),
        **dict.fromkeys(("curvature_threshold", "curvature_paper"), _F),
    },
    "paper_claims": {
        **dict.fromkeys(("claim", "section", "transition", "statistic"), _S),
        **dict.fromkeys(("point", "lo", "hi", "threshold"), _F),
        "side": _S,
    },
    "paper_table2": {
        "gamma": _S,
        "transition": _S,
        **dict.fromkeys(("ours", "paper", "ratio", "ratio_lo", "ratio_hi"), _F),
    },
    "paper_pvalues": {
        "n": _I,
        "runs_ours": _I,
        "p_ours": _F,
        "p_paper": _S,
        "p_paper_value": _F,
        "p_paper_upper_bound": pa.bool_(),
        **dict.fromkeys(("significant_ours", "significant_paper", "agree"), pa.bool_()),
    },
    "paper_table3": {
        **dict.fromkeys(("model", "label", "table3"), _S),
        "n": _I,
        **dict.fromkeys(("ours", "paper", "ratio"), _F),
        "approximate": pa.bool_(),
    },
}
"""The columns of each comparison table (the ``paper_*`` artifacts of rule compare_paper)."""
for _kind, _columns in SCHEMAS.items():
    register_schema(_kind, _columns)


def _typed(rows: list[dict] | pd.DataFrame, kind: str) -> pd.DataFrame:
    """``rows`` as a DataFrame with the columns of ``kind`` in order; integer columns nullable
    (pandas Int32) and boolean ones nullable (pandas boolean), so that a missing value stays
    missing."""
    df = pd.DataFrame(rows, columns=list(SCHEMAS[kind]))
    for col, typ in SCHEMAS[kind].items():
        if typ == _I:
            df[col] = df[col].astype("Int32")
        elif typ == pa.bool_():
            df[col] = df[col].astype("boolean")
    return df


# --- the bootstrap over runs -------------------------------------------------------------------


def bootstrap_runs(
    n_runs: Sequence[int],
    statistic: Statistic,
    n_resamples: int,
    seed: int,
    confidence: float = CONFIDENCE,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point, lo, hi) of ``statistic`` with a percentile bootstrap over runs.

    ``n_runs[g]`` is the number of runs of group g (one N); each group's runs are resampled
    with replacement, independently of the others (``scipy.stats.bootstrap``, unpaired samples
    of run indices). ``statistic(idx)`` takes one index array per group, each (B, R_g), and
    returns (B, K) values; the point is its value on every run once (B = 1), lo and hi (K,) the
    percentile interval of ``n_resamples`` resamples, seeded by ``seed``. NaN intervals where a
    group has fewer than two runs.
    """
    full = [np.arange(r)[None, :] for r in n_runs]
    point = np.asarray(statistic(full), dtype=float)[0]
    if min(n_runs, default=0) < 2:
        nan = np.full_like(point, np.nan)
        return point, nan, nan.copy()

    def stat(*idx, axis=-1):
        return np.moveaxis(np.asarray(statistic(idx), dtype=float), 0, -1)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate resamples (every value equal) are fine
        res = bootstrap(
            tuple(np.arange(r) for r in n_runs),
            stat,
            n_resamples=n_resamples,
            vectorized=True,
            paired=False,
            confidence_level=confidence,
            method="percentile",
            rng=np.random.default_rng(seed),
        )
    lo = np.asarray(res.confidence_interval.low, dtype=float).reshape(point.shape)
    hi = np.asarray(res.confidence_interval.high, dtype=float).reshape(point.shape)
    return point, lo, hi


def interval_side(lo: float, hi: float, threshold: float) -> str:
    """Where the interval [lo, hi] lies against ``threshold``: "above" (lo > threshold),
    "below" (hi < threshold), "straddles" (neither: undecided at these runs), "n/a" where one of
    them is NaN."""
    if not np.all(np.isfinite([lo, hi, threshold])):
        return "n/a"
    if lo > threshold:
        return "above"
    if hi < threshold:
        return "below"
    return "straddles"


# --- Table 1 (Section 4.2) ---------------------------------------------------------------------


class RunCounts:
    """Table 1's counts per run of one trajectory: for each N, ``count[N]`` and ``total[N]``,
    (R, 4) neighbour-steps of run r from X to Y and starting in X, for the transitions X-Y of
    :data:`TRANSITIONS` (from a ``transition_runs`` table)."""

    def __init__(self, runs: pd.DataFrame, traj: str = MAIN_CASE.traj):
        sub = runs[runs["traj"] == traj]
        if sub.empty:
            raise ValueError(f"no transition counts per run on trajectory {traj!r}")
        self.ns = sorted(int(n) for n in sub["n"].unique())
        self.count: dict[int, np.ndarray] = {}
        self.total: dict[int, np.ndarray] = {}
        pairs = [tuple(t.split("-")) for t in TRANSITIONS]
        for n, by_n in sub.groupby("n"):
            by_n = by_n.set_index(["source", "target", "run"]).sort_index()
            run_ids = sorted(by_n.index.get_level_values("run").unique())
            self.count[int(n)] = np.stack(
                [by_n.loc[pair, "count"].reindex(run_ids).to_numpy() for pair in pairs], axis=1
            ).astype(float)
            self.total[int(n)] = np.stack(
                [by_n.loc[pair, "total"].reindex(run_ids).to_numpy() for pair in pairs], axis=1
            ).astype(float)

    def runs(self, ns: Sequence[int]) -> list[int]:
        return [self.count[n].shape[0] for n in ns]

    def p(self, ns: Sequence[int], idx: Sequence[np.ndarray]) -> np.ndarray:
        """Pooled p (B, len(ns), 4) of the runs ``idx[g]`` (B, R) of each N ``ns[g]``: the sum
        of their counts over the sum of their totals (NaN for a zone never visited)."""
        cols = []
        for n, i in zip(ns, idx, strict=True):
            with np.errstate(invalid="ignore", divide="ignore"):
                cols.append(self.count[n][i].sum(axis=-2) / self.total[n][i].sum(axis=-2))
        return np.stack(cols, axis=-2)


def _paper_table1(paper: Mapping[str, Mapping[int, float]]) -> np.ndarray:
    """(N, 4) paper values for every N of the paper's Table 1, in TRANSITIONS order."""
    ns = sorted(next(iter(paper.values())))
    return ns, np.array([[paper[t][n] for t in TRANSITIONS] for n in ns], dtype=float)


def _common_ns(counts: RunCounts, paper) -> tuple[list[int], np.ndarray]:
    paper_ns, values = _paper_table1(paper)
    ns = [n for n in counts.ns if n in paper_ns]
    return ns, values[[paper_ns.index(n) for n in ns]]


def table1_comparison(
    runs: pd.DataFrame,
    n_resamples: int,
    seed: int,
    traj: str = MAIN_CASE.traj,
    paper: Mapping[str, Mapping[int, float]] = TABLE1.values,
) -> pd.DataFrame:
    """Table 1 cell by cell: our p_X-Y at each N the paper has, the paper's, and ours / paper's
    with its percentile interval over runs.

    ``runs`` is a ``transition_runs`` table. Columns: transition, n, runs, ours, paper, ratio,
    ratio_lo, ratio_hi; one row per transition of :data:`TRANSITIONS` and N.
    """
    counts = RunCounts(runs, traj)
    ns, paper_values = _common_ns(counts, paper)
    if not ns:
        return _typed([], "paper_table1")

    def ratio(idx):
        p = counts.p(ns, idx)
        return (p / paper_values).reshape(p.shape[0], -1)

    point, lo, hi = bootstrap_runs(counts.runs(ns), ratio, n_resamples, seed)
    ours = counts.p(ns, [np.arange(r)[None, :] for r in counts.runs(ns)])[0]
    shape = paper_values.shape
    rows = [
        {
            "transition": t,
            "n": n,
            "runs": counts.runs([n])[0],
            "ours": ours[g, j],
            "paper": paper_values[g, j],
            "ratio": point.reshape(shape)[g, j],
            "ratio_lo": lo.reshape(shape)[g, j],
            "ratio_hi": hi.reshape(shape)[g, j],
        }
        for j, t in enumerate(TRANSITIONS)
        for g, n in enumerate(ns)
    ]
    return _typed(rows, "paper_table1")


def directions(values: Sequence[float]) -> list[int | None]:
    """Sign of each step of a row over increasing N: +1 up, -1 down, 0 equal, None where a
    value is NaN (a zone never visited at that N)."""
    steps = np.sign(np.diff(np.asarray(values, dtype=float)))
    return [int(s) if np.isfinite(s) else None for s in steps]


def _peak(ns: Sequence[int], values: np.ndarray):
    """The N of the largest value of a row (NaN values ignored); None where all are NaN."""
    finite = np.isfinite(values)
    return ns[int(np.argmax(np.where(finite, values, -np.inf)))] if finite.any() else None


def spearman(ours: np.ndarray, paper: np.ndarray) -> np.ndarray:
    """Spearman's rank correlation over N (last axis) of ``ours`` (..., n) with ``paper``
    (broadcast to it): Pearson's correlation of the ranks, ties given their mean rank (as
    ``scipy.stats.spearmanr``); NaN where a row is constant."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a constant row has no correlation
        ranks = rankdata(ours, axis=-1)
        target = np.broadcast_to(rankdata(paper, axis=-1), ranks.shape)
        return np.asarray(pearsonr(ranks, target, axis=-1).statistic, dtype=float)


def spearman_threshold(n: int, alpha: float) -> float:
    """The rank correlation that unrelated orders of n values reach with probability at most
    ``alpha``: the smallest r with P(rho >= r) <= alpha over the n! equally likely orders
    (the exact one-sided critical value of Spearman's rho, no ties). NaN where even rho = 1 is
    more likely than alpha (n! < 1 / alpha) or n > 9 (too many orders to list)."""
    if n < 2 or n > 9:
        return float("nan")
    ranks = np.arange(n)
    d2 = np.array([np.sum((ranks - np.array(p)) ** 2) for p in itertools.permutations(ranks)])
    rhos = 1 - 6 * d2 / (n * (n * n - 1))
    values = np.unique(rhos)
    tail = np.array([(rhos >= v - 1e-12).mean() for v in values])  # P(rho >= v)
    reached = values[tail <= alpha]
    return float(reached.min()) if reached.size else float("nan")


def curvature(ns: Sequence[int], values: np.ndarray) -> np.ndarray:
    """How far a row departs from a line in N: |s_lo - s_hi| / (|s_lo| + |s_hi|), in [0, 1].

    ``values`` (..., n) over increasing ``ns``; s_lo and s_hi are the least-squares slopes over
    the smaller and the larger half of the N (those at or below, and at or above, the median
    N). A line has 0; slopes of one sign that differ by a factor f give (f - 1) / (f + 1); a
    slope that changes sign (a peak) or vanishes on one half gives 1. NaN with fewer than three
    N or no slope on either half.
    """
    x = np.asarray(ns, dtype=float)
    y = np.asarray(values, dtype=float)
    if x.size < 3:
        return np.full(y.shape[:-1], np.nan)
    median = np.median(x)
    slopes = []
    for half in (x <= median, x >= median):
        xh = x[half] - x[half].mean()
        yh = y[..., half]
        slopes.append((yh * xh).sum(axis=-1) / (xh * xh).sum())
    s_lo, s_hi = slopes
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.abs(s_lo - s_hi) / (np.abs(s_lo) + np.abs(s_hi))


def curvature_threshold(factor: float = SLOPE_FACTOR) -> float:
    """:func:`curvature` of slopes that differ by ``factor``: (factor - 1) / (factor + 1)."""
    return (factor - 1) / (factor + 1)


def table1_trends(
    runs: pd.DataFrame,
    n_resamples: int,
    seed: int,
    alpha: float,
    traj: str = MAIN_CASE.traj,
    paper: Mapping[str, Mapping[int, float]] = TABLE1.values,
    factor: float = SLOPE_FACTOR,
) -> pd.DataFrame:
    """Table 1 row by row: the shape over N of ours beside the paper's, at the N both have.

    Per transition: ``steps_ours`` and ``steps_paper`` (the sign of each step over increasing
    N, "+", "-", "0", or "?" next to a NaN p), ``steps_agree`` of ``steps`` compared (a step
    the paper prints as equal, or next to our NaN, has no direction and is not compared),
    ``peak_ours`` and ``peak_paper`` (the N of the largest p), ``rho`` (Spearman's rank
    correlation over N of ours with the paper's) with ``rho_lo``, ``rho_hi`` and
    ``rho_threshold`` (:func:`spearman_threshold`), and ``curvature`` (:func:`curvature` of our
    row) with ``curvature_lo``, ``curvature_hi``, ``curvature_threshold`` and
    ``curvature_paper`` (the paper's row's). A last row, ``all``, has the median over the four
    transitions of rho and of the curvature, with their intervals (the median of each
    resample). One bootstrap over runs gives every interval.
    """
    counts = RunCounts(runs, traj)
    ns, paper_values = _common_ns(counts, paper)

    def stat(idx):
        p = np.swapaxes(counts.p(ns, idx), -1, -2)  # (B, 4, n)
        rho = spearman(p, paper_values.T[None]) if len(ns) >= 2 else np.full(p.shape[:2], np.nan)
        curv = curvature(ns, p)
        return np.concatenate(
            [rho, np.median(rho, axis=-1, keepdims=True), curv, np.median(curv, -1, keepdims=True)],
            axis=-1,
        )

    point, lo, hi = bootstrap_runs(counts.runs(ns), stat, n_resamples, seed)
    k = len(TRANSITIONS) + 1
    ours = counts.p(ns, [np.arange(r)[None, :] for r in counts.runs(ns)])[0]
    rho_threshold = spearman_threshold(len(ns), alpha)
    curv_threshold = curvature_threshold(factor)
    paper_curv = curvature(ns, paper_values.T)
    rows = []
    for j, t in enumerate(TRANSITIONS):
        d_ours, d_paper = directions(ours[:, j]), directions(paper_values[:, j])
        compared = [(a, b) for a, b in zip(d_ours, d_paper, strict=True) if a is not None and b]
        rows.append(
            {
                "transition": t,
                "ns": ", ".join(str(n) for n in ns),
                "steps_ours": _signs(d_ours),
                "steps_paper": _signs(d_paper),
                "steps_agree": sum(a == b for a, b in compared),
                "steps": len(compared),
                "peak_ours": _peak(ns, ours[:, j]),
                "peak_paper": _peak(ns, paper_values[:, j]),
            }
        )
    rows.append({"transition": "all", "ns": ", ".join(str(n) for n in ns)})
    table = pd.DataFrame(rows)
    table["rho"], table["rho_lo"], table["rho_hi"] = point[:k], lo[:k], hi[:k]
    table["rho_threshold"] = rho_threshold
    table["curvature"], table["curvature_lo"] = point[k:], lo[k:]
    table["curvature_hi"] = hi[k:]
    table["curvature_threshold"] = curv_threshold
    table["curvature_paper"] = [*paper_curv, np.median(paper_curv)] if ns else np.nan
    return _typed(table, "paper_trends")


def _signs(steps: Sequence[int | None]) -> str:
    return " ".join({1: "+", -1: "-", 0: "0", None: "?"}[s] for s in steps)


def table1_claims(trends: pd.DataFrame) -> pd.DataFrame:
    """The two claims of Table 1 as (point, lo, hi, threshold) per transition and ``all``.

    - ``nonlinear-in-n`` (Section 4.2.1: "the transition probabilities change non-linearly
      with the number of robots N, as illustrated by Table 1"): the :func:`curvature` of our
      row against the threshold of slopes that differ by :data:`SLOPE_FACTOR`. A line has 0,
      so the criterion fails for a row that is a line in N within its interval; every row of
      the paper's own Table 1 passes it (``curvature_paper``).
    - ``table1-trends`` (Table 1's rows over N): Spearman's rho of our row with the paper's
      against the rank correlation unrelated orders reach with probability alpha.

    ``side`` is :func:`interval_side`: "above" reproduced, "below" not reproduced, "straddles"
    undecided at these runs.
    """
    rows = []
    for claim, col, section in (
        ("nonlinear-in-n", "curvature", "4.2.1"),
        ("table1-trends", "rho", "4.2"),
    ):
        for r in trends.itertuples():
            point, lo, hi = getattr(r, col), getattr(r, f"{col}_lo"), getattr(r, f"{col}_hi")
            threshold = getattr(r, f"{col}_threshold")
            rows.append(
                {
                    "claim": claim,
                    "section": section,
                    "transition": r.transition,
                    "statistic": col,
                    "point": point,
                    "lo": lo,
                    "hi": hi,
                    "threshold": threshold,
                    "side": interval_side(lo, hi, threshold),
                }
            )
    return _typed(rows, "paper_claims")


# --- Table 2 (Section 4.2.2) -------------------------------------------------------------------


def table2_comparison(
    gamma: pd.DataFrame,
    interval: pd.DataFrame | None = None,
    paper: Mapping[str, float] = TABLE2.values,
) -> pd.DataFrame:
    """Table 2: our Gamma_X-Y (the first row of a ``gamma`` table), the paper's, ours / paper's.

    ``interval`` is the ``gamma_interval`` table of the same fit (columns gamma, low, high: the
    percentile interval of refits on resampled perturbation runs,
    :func:`flockpipe.calibration.sysid_bootstrap.gamma_bootstrap`); the ratio's interval is
    (low, high) over the paper's value. Without it ``ratio_lo`` and ``ratio_hi`` are NaN.
    """
    row = gamma.iloc[0]
    bounds = (
        interval.set_index("gamma")[["low", "high"]]
        if interval is not None
        else pd.DataFrame(np.nan, index=list(GAMMA_NAMES), columns=["low", "high"])
    )
    missing = set(GAMMA_NAMES) - set(bounds.index)
    if missing:
        raise ValueError(f"the Gamma interval table lacks {sorted(missing)}")
    rows = []
    for name, t in zip(GAMMA_NAMES, TRANSITIONS, strict=True):
        theirs = float(paper[name])
        rows.append(
            {
                "gamma": name,
                "transition": t,
                "ours": float(row[name]),
                "paper": theirs,
                "ratio": float(row[name]) / theirs,
                "ratio_lo": float(bounds.loc[name, "low"]) / theirs,
                "ratio_hi": float(bounds.loc[name, "high"]) / theirs,
            }
        )
    return _typed(rows, "paper_table2")


# --- the p-values of Section 3.2 ---------------------------------------------------------------


def pvalue_comparison(
    kinematics: pd.DataFrame,
    alpha: float,
    metric: str = "mc",
    paper: Mapping[int, object] = KINEMATICS_P.values,
) -> pd.DataFrame:
    """Section 3.2 per N: our Mann-Whitney p of uM-A with against without kinematics on
    ``metric`` (a ``kinematics_test`` table) beside the paper's, each significant at ``alpha``
    or not, and whether they agree.

    A paper value printed "< 0.001" is an upper bound: significant where the bound is at most
    alpha. ``paper_significant`` and ``agree`` are None where a bound cannot tell. Rows: every
    N of ours or the paper's (NaN where one has none).
    """
    ours = kinematics[kinematics["metric"] == metric].set_index("n")
    rows = []
    for n in sorted({int(n) for n in ours.index} | set(paper)):
        p_ours = float(ours.loc[n, "p"]) if n in ours.index else np.nan
        printed = paper.get(n)
        sig_ours = bool(p_ours < alpha) if np.isfinite(p_ours) else None
        sig_paper = printed.significant(alpha) if printed is not None else None
        rows.append(
            {
                "n": n,
                "runs_ours": int(ours.loc[n, "n_model"]) if n in ours.index else np.nan,
                "p_ours": p_ours,
                "p_paper": str(printed) if printed is not None else "",
                "p_paper_value": printed.value if printed is not None else np.nan,
                "p_paper_upper_bound": printed.upper_bound if printed is not None else None,
                "significant_ours": sig_ours,
                "significant_paper": sig_paper,
                "agree": None if None in (sig_ours, sig_paper) else sig_ours == sig_paper,
            }
        )
    return _typed(rows, "paper_pvalues")


# --- Table 3 (Section 6) -----------------------------------------------------------------------


def table3_comparison(speedups: pd.DataFrame) -> pd.DataFrame:
    """Table 3 as ratios: per model with a Table 3 column and N (in the paper's column order),
    our speed-up, the paper's and ours / paper's (a ``speedups`` table has both).
    ``approximate``: the paper prints "~"."""
    rows = []
    order = {column: i for i, column in enumerate(TABLE3.values)}
    for r in speedups.itertuples():
        column = MODELS[r.model].table3 if r.model in MODELS else None
        if column is None or not np.isfinite(r.paper_speedup):
            continue
        rows.append(
            {
                "model": r.model,
                "label": label(r.model),
                "table3": column,
                "n": int(r.n),
                "ours": float(r.speedup),
                "paper": float(r.paper_speedup),
                "ratio": float(r.speedup) / float(r.paper_speedup),
                "approximate": (column, int(r.n)) in TABLE3_APPROXIMATE,
            }
        )
    rows.sort(key=lambda row: (order[row["table3"]], row["n"]))  # the paper's column order
    return _typed(rows, "paper_table3")
