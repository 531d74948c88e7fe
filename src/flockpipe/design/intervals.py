"""How sure the design study's verdicts are at the runs it made (docs/design-study.md): seeded
bootstrap intervals of each cheaper model's agreement with the ground truth, and an interval on
the fraction of runs that stay one group.

Every verdict here has three outcomes. A score whose interval lies wholly on one side of the
criterion's threshold decides it; one whose interval straddles the threshold is
:data:`UNDECIDED`: more runs would be needed to tell.

- :func:`bootstrap_agreement` resamples the runs of a model and of sub-uM (percentile bootstrap,
  ``scipy.stats.bootstrap``) and recomputes, in each resample, the mean M_d per setting, which
  settings are cohesive, Spearman's rho of the two models' means and whether the two would
  choose the same setting: an interval of rho, judged against the smallest rho a one-sided rank
  test at ``alpha`` accepts for that many settings (:func:`critical_rho`), and the fraction of
  resamples that choose alike.
- :func:`cohesion_interval` and :func:`cohesion_verdict` judge "at least ``min_one_group`` of
  the runs are one group" by the Wilson interval of the binomial fraction.
"""

from __future__ import annotations

import functools
import itertools
import math
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from flockpipe.analysis.uncertainty import percentile_bootstrap
from flockpipe.rng import seed_sequence

UNDECIDED = "undecided at these runs"
"""The verdict of a criterion whose interval straddles its threshold."""
RANKS_ALIKE, RANKS_UNLIKE, TOO_FEW = "ranks alike", "does not rank alike", "too few settings"
"""Verdicts of the ranking (Spearman's rho against :func:`critical_rho`)."""
SAME, DIFFERENT = "same", "different"
"""Verdicts of the best setting (the fraction of resamples that choose alike)."""
COHESIVE, NOT_COHESIVE = "cohesive", "not cohesive"
"""Verdicts of the cohesion criterion (the Wilson interval of the one-group fraction)."""

INTERVAL_COLUMNS = (
    "model", "scope", "resamples", "spearman_md_low", "spearman_md_high", "rho_critical",
    "ranking", "same_best_fraction", "same_best_verdict",
)  # fmt: skip
"""Columns of :func:`bootstrap_agreement`'s table, joined to the agreement table on model and
scope."""

EXACT_RHO_MAX_SETTINGS = 9
"""Up to this many settings :func:`critical_rho` enumerates every ordering (9! = 362,880)."""


@functools.cache
def critical_rho(settings: int, alpha: float) -> float:
    """The smallest Spearman rho that a one-sided test of "no relation" rejects at ``alpha``
    for ``settings`` pairs: the least r with P(rho >= r) <= alpha when one ranking is a random
    ordering of the other; ``inf`` when even rho = 1 is not that rare (3 settings or fewer at
    alpha = 0.05).

    Exact up to :data:`EXACT_RHO_MAX_SETTINGS` settings (every ordering enumerated, rho from
    sum d^2); above, from Student's t with settings - 2 degrees of freedom,
    r = t / sqrt(settings - 2 + t^2).
    """
    if settings < 2:
        return math.inf
    if settings > EXACT_RHO_MAX_SETTINGS:
        from scipy.stats import t

        q = float(t.ppf(1 - alpha, settings - 2))
        return q / math.sqrt(settings - 2 + q * q)
    base = np.arange(settings)
    perms = np.fromiter(
        itertools.chain.from_iterable(itertools.permutations(range(settings))),
        dtype=np.int8,
        count=math.factorial(settings) * settings,
    ).reshape(-1, settings)
    d2 = ((perms - base) ** 2).sum(axis=1)
    rho = 1 - 6 * d2 / (settings * (settings**2 - 1))
    values, counts = np.unique(np.round(rho, 12), return_counts=True)
    tail = np.cumsum(counts[::-1])[::-1] / rho.size  # P(rho >= value)
    ok = values[tail <= alpha + 1e-12]
    return float(ok.min()) if ok.size else math.inf


def interval_verdict(low: float, high: float, threshold: float, above: str, below: str) -> str:
    """``above`` when the interval [low, high] lies at or above ``threshold``, ``below`` when it
    lies below it, else :data:`UNDECIDED`; NaN bounds decide nothing."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return UNDECIDED
    if low >= threshold - 1e-12:
        return above
    if high < threshold - 1e-12:
        return below
    return UNDECIDED


def choice_verdict(fraction: float, alpha: float) -> str:
    """The verdict on "same best" from the fraction of resamples that choose alike:
    :data:`SAME` at 1 - ``alpha`` or more, :data:`DIFFERENT` at ``alpha`` or less, else
    :data:`UNDECIDED`."""
    if fraction >= 1 - alpha - 1e-12:
        return SAME
    if fraction <= alpha + 1e-12:
        return DIFFERENT
    return UNDECIDED


def cohesion_interval(one_group: int, runs: int, confidence: float) -> tuple[float, float]:
    """The Wilson interval, at ``confidence``, of the fraction of runs that are one group at the
    last step, ``one_group`` of ``runs`` (``scipy.stats.binomtest(...).proportion_ci``)."""
    from scipy.stats import binomtest

    ci = binomtest(int(one_group), int(runs)).proportion_ci(confidence, method="wilson")
    return float(ci.low), float(ci.high)


def cohesion_verdict(one_group: int, runs: int, min_one_group: float, confidence: float) -> str:
    """:data:`COHESIVE` when the Wilson interval of the one-group fraction lies at or above
    ``min_one_group``, :data:`NOT_COHESIVE` when it lies below, else :data:`UNDECIDED`. With 20
    runs even 20 of 20 leaves the interval's lower end at 0.84, below 0.95: such a check can
    tell a flock that splits too often, never one that holds often enough."""
    low, high = cohesion_interval(one_group, runs, confidence)
    return interval_verdict(low, high, min_one_group, COHESIVE, NOT_COHESIVE)


def run_matrices(
    study: pd.DataFrame, model: str, settings: Sequence[str]
) -> tuple[np.ndarray, np.ndarray | None]:
    """A model's runs at ``settings`` of :func:`flockpipe.design.study.study_table`'s table: M_d
    (settings, runs) and whether each run is one group at the last step (settings, runs; None
    for a model without cohesion, uM-R). Run r is the same column at every setting: every
    setting starts run r from the same placement."""
    rows = study[(study["model"] == model) & study["setting"].isin(settings)]
    rows = rows.drop_duplicates(["setting", "run"])
    md = rows.pivot(index="setting", columns="run", values="md").loc[list(settings)]
    groups = rows.pivot(index="setting", columns="run", values="groups").loc[list(settings)]
    if md.isna().any().any():
        raise ValueError(f"{model}: not every setting has the same runs")
    one = None if groups.isna().all().all() else (groups.to_numpy() == 1)
    return md.to_numpy(float), one


def _choice(md: np.ndarray, one: np.ndarray | None, min_one_group: float) -> np.ndarray:
    """Per resample, the index of the cohesive setting of largest mean M_d (-1: none). ``md``
    (settings, resamples) means, ``one`` (settings, resamples) one-group fractions or None."""
    score = md if one is None else np.where(one >= min_one_group - 1e-12, md, -np.inf)
    best = np.argmax(score, axis=0)
    none = ~np.isfinite(np.take_along_axis(score, best[None], axis=0)[0])
    return np.where(none, -1, best)


def _rank_correlation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Spearman's rho over axis 0 of a, b (settings, resamples), per resample: Pearson's
    correlation of the ranks, ties averaged as ``scipy.stats.spearmanr`` does (NaN where either
    is constant)."""
    from scipy.stats import rankdata

    ra = rankdata(a, axis=0) - (a.shape[0] + 1) / 2
    rb = rankdata(b, axis=0) - (b.shape[0] + 1) / 2
    den = np.sqrt((ra * ra).sum(axis=0) * (rb * rb).sum(axis=0))
    rho = (ra * rb).sum(axis=0) / np.where(den > 0, den, 1)
    # rho is a ratio of small integers: rounded, rho = 1 is 1, not 1 - 1e-16
    return np.where(den > 0, np.round(rho, 12), np.nan)


def resampled_agreement(
    own: tuple[np.ndarray, np.ndarray | None],
    ref: tuple[np.ndarray, np.ndarray | None],
    min_one_group: float,
    resamples: int,
    confidence: float,
    seed: int | np.random.SeedSequence,
) -> tuple[float, float, float]:
    """(low, high) of the percentile bootstrap interval at ``confidence`` of Spearman's rho of
    the model's mean M_d per setting with the reference's, and the fraction of ``resamples``
    in which both choose the same cohesive setting of largest mean M_d.

    ``own``, ``ref``: :func:`run_matrices` of the model and the reference. Each resample draws
    a model's runs with replacement, the same draw at each of its settings (run r starts from
    one placement at every setting, so its settings stay paired), the model's and the
    reference's independently (``scipy.stats.bootstrap``, unpaired samples of run indices). A
    resample in which either model's means are all equal has no rho (a model with few runs of
    discrete scores, uM-R at test size): the interval is then the percentiles of the others."""
    from scipy.stats import DegenerateDataWarning

    (md_a, one_a), (md_b, one_b) = own, ref

    def statistic(i, j, axis=-1):
        i, j = np.atleast_2d(i), np.atleast_2d(j)  # (resamples, runs) of run indices
        mean_a, mean_b = md_a[:, i].mean(axis=-1), md_b[:, j].mean(axis=-1)
        frac_a = None if one_a is None else one_a[:, i].mean(axis=-1)
        frac_b = None if one_b is None else one_b[:, j].mean(axis=-1)
        best_a = _choice(mean_a, frac_a, min_one_group)
        best_b = _choice(mean_b, frac_b, min_one_group)
        same = (best_a == best_b) & (best_a >= 0)
        return np.stack([_rank_correlation(mean_a, mean_b), same.astype(float)])

    with warnings.catch_warnings():  # resamples without a rho are handled below
        warnings.simplefilter("ignore", DegenerateDataWarning)
        result = percentile_bootstrap(
            (np.arange(md_a.shape[1]), np.arange(md_b.shape[1])),
            statistic,
            seed=seed,
            resamples=resamples,
            confidence=confidence,
        )
    rho = result.bootstrap_distribution[0]
    finite = rho[np.isfinite(rho)]
    if finite.size == rho.size:
        low, high = result.confidence_interval.low[0], result.confidence_interval.high[0]
    elif finite.size:  # resamples whose means are all equal rank nothing: left out
        tail = 50 * (1 - confidence)
        low, high = np.percentile(finite, [tail, 100 - tail])
    else:
        low = high = np.nan
    return float(low), float(high), float(result.bootstrap_distribution[1].mean())


def bootstrap_agreement(
    study: pd.DataFrame,
    scopes: Sequence[tuple[str, str, Sequence[str]]],
    min_one_group: float,
    resamples: int,
    alpha: float,
    seed: int,
    reference: str,
) -> pd.DataFrame:
    """:data:`INTERVAL_COLUMNS` for each (model, scope, settings) of ``scopes`` (the rows of
    the agreement table, :func:`flockpipe.design.study.agreement_scopes`), from ``study``'s runs:

    - ``spearman_md_low``, ``spearman_md_high``: the percentile interval, at 1 - ``alpha``, of
      Spearman's rho over ``resamples`` resamples (:func:`resampled_agreement`);
    - ``rho_critical``: :func:`critical_rho` for that many settings; ``ranking``: "ranks alike"
      when the interval lies at or above it, "does not rank alike" below, else "undecided at
      these runs" ("too few settings" when no rho is rare enough);
    - ``same_best_fraction``: the fraction of resamples in which the model and the reference
      choose the same setting; ``same_best_verdict``: "same" at 1 - alpha or more, "different"
      at alpha or less, else "undecided at these runs".

    Each (model, scope) draws from its own stream, ``SeedSequence(seed, spawn_key=("design-
    bootstrap", model, scope))``.
    """
    rows = []
    for model, scope, settings in scopes:
        settings = list(settings)
        own = run_matrices(study, model, settings)
        ref = run_matrices(study, reference, settings)
        stream = seed_sequence(seed, "design-bootstrap", model, scope)
        low, high, same = resampled_agreement(own, ref, min_one_group, resamples, 1 - alpha, stream)
        critical = critical_rho(len(settings), alpha)
        if math.isinf(critical):
            ranking = TOO_FEW
        else:
            ranking = interval_verdict(low, high, critical, RANKS_ALIKE, RANKS_UNLIKE)
        verdict = choice_verdict(same, alpha)
        rows.append(
            {
                "model": model,
                "scope": scope,
                "resamples": int(resamples),
                "spearman_md_low": low,
                "spearman_md_high": high,
                "rho_critical": critical,
                "ranking": ranking,
                "same_best_fraction": same,
                "same_best_verdict": verdict,
            }
        )
    return pd.DataFrame(rows, columns=list(INTERVAL_COLUMNS))
