"""Intervals behind every verdict, and the three-way decision they allow.

Every number a verdict of ``results/summary.md`` rests on (a difference of means, a relative
error, a rank correlation over N, a ratio of speed-ups) carries an interval:

- over runs: a seeded percentile bootstrap (:func:`scipy.stats.bootstrap`, ``method="percentile"``,
  each sample resampled on its own, ``resamples`` stated with the result);
- over timings: the spread of repeated timings, carried through a ratio by its extremes
  (:func:`ratio_of_spreads`).

A test then *holds* when the whole interval lies on its side of the threshold, *fails* when the
whole interval lies on the other side, and is *undecided* (``None``) when the interval straddles
the threshold: such a verdict is "undecided at these runs", never rounded to a side
(SCENARIO "Judging the paper's conclusions").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import bootstrap, rankdata

CONFIDENCE = 0.95
"""Two-sided coverage of every interval."""

Decision = bool | None
"""True (holds), False (fails) or None (undecided: the interval straddles the threshold)."""


@dataclass(frozen=True)
class Interval:
    """A point estimate and its interval [lo, hi]; NaN bounds when no interval could be made
    (fewer than two values in a sample), which decides nothing."""

    point: float
    lo: float
    hi: float

    def __str__(self) -> str:
        return f"{_num(self.point)} [{_num(self.lo)}, {_num(self.hi)}]"

    def above(self, threshold: float) -> Decision:
        """Is the quantity above ``threshold``? True when lo > threshold, False when
        hi <= threshold, None when the interval straddles it (or is missing)."""
        if not (np.isfinite(self.lo) and np.isfinite(self.hi)):
            return None
        if self.lo > threshold:
            return True
        if self.hi <= threshold:
            return False
        return None

    def below(self, threshold: float) -> Decision:
        """Is the quantity below ``threshold``? (True when hi < threshold.)"""
        if not (np.isfinite(self.lo) and np.isfinite(self.hi)):
            return None
        if self.hi < threshold:
            return True
        if self.lo >= threshold:
            return False
        return None

    def within(self, low: float, high: float) -> Decision:
        """Is the quantity in [low, high]? True when the whole interval is, False when none of
        it is, None when it straddles a bound."""
        if not (np.isfinite(self.lo) and np.isfinite(self.hi)):
            return None
        if low <= self.lo and self.hi <= high:
            return True
        if self.hi < low or self.lo > high:
            return False
        return None

    def map(self, fn: Callable[[float], float]) -> Interval:
        """The interval of a monotone increasing function of the quantity."""
        return Interval(fn(self.point), fn(self.lo), fn(self.hi))


def _num(v: float) -> str:
    return "–" if not np.isfinite(v) else f"{v:.3g}"


def percentile_bootstrap(
    samples: Sequence[np.ndarray],
    statistic: Callable,
    *,
    seed: int,
    resamples: int,
    confidence: float = CONFIDENCE,
):
    """SciPy's percentile bootstrap of a vectorised ``statistic(*samples, axis)``, each sample
    resampled alone, from the generator of ``seed``: its ``BootstrapResult`` (the interval and
    the bootstrap distribution)."""
    return bootstrap(
        samples,
        statistic,
        n_resamples=resamples,
        vectorized=True,
        method="percentile",
        confidence_level=confidence,
        rng=np.random.default_rng(seed),
    )


def bootstrap_interval(
    samples: Sequence[np.ndarray],
    statistic: Callable[..., np.ndarray],
    *,
    seed: int,
    resamples: int,
    confidence: float = CONFIDENCE,
) -> Interval:
    """``statistic(*samples)`` and its percentile bootstrap interval, each sample resampled with
    replacement on its own (independent runs of different models or N).

    ``statistic(*arrays, axis=-1)`` must be vectorised over leading axes (as
    :func:`scipy.stats.bootstrap` calls it with ``vectorized=True``). Samples are 1-d arrays of
    per-run values (NaN dropped); a sample with fewer than two values gives NaN bounds, and so
    does a statistic that is constant over every resample but for NaN.
    """
    clean = [np.asarray(s, dtype=float) for s in samples]
    clean = [s[np.isfinite(s)] for s in clean]
    if any(s.size == 0 for s in clean):
        return Interval(float("nan"), float("nan"), float("nan"))
    point = float(statistic(*clean, axis=-1))
    if any(s.size < 2 for s in clean):
        return Interval(point, float("nan"), float("nan"))
    res = percentile_bootstrap(
        clean, statistic, seed=seed, resamples=resamples, confidence=confidence
    )
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    return Interval(point, lo, hi)


def mean_difference(a: np.ndarray, b: np.ndarray, *, seed: int, resamples: int) -> Interval:
    """mean(a) - mean(b) over runs, with its bootstrap interval."""
    return bootstrap_interval(
        (a, b), lambda x, y, axis: x.mean(axis) - y.mean(axis), seed=seed, resamples=resamples
    )


def relative_difference(a: np.ndarray, b: np.ndarray, *, seed: int, resamples: int) -> Interval:
    """(mean(a) - mean(b)) / |mean(b)|: a model's error relative to its reference's mean."""

    def stat(x, y, axis):
        ref = y.mean(axis)
        with np.errstate(divide="ignore", invalid="ignore"):
            return (x.mean(axis) - ref) / np.abs(ref)

    return bootstrap_interval((a, b), stat, seed=seed, resamples=resamples)


def abs_gap_difference(
    small: tuple[np.ndarray, np.ndarray],
    large: tuple[np.ndarray, np.ndarray],
    *,
    seed: int,
    resamples: int,
) -> Interval:
    """|mean(large[0]) - mean(large[1])| - |mean(small[0]) - mean(small[1])|: how much wider the
    ``large`` gap is than the ``small`` one (> 0 when it is wider), four independent samples."""

    def stat(a, b, c, d, axis):
        return np.abs(c.mean(axis) - d.mean(axis)) - np.abs(a.mean(axis) - b.mean(axis))

    return bootstrap_interval((*small, *large), stat, seed=seed, resamples=resamples)


def rank_correlation_of_means(
    model: Sequence[np.ndarray],
    reference: Sequence[np.ndarray],
    *,
    seed: int,
    resamples: int,
) -> Interval:
    """Spearman's rank correlation, over the N (the i-th sample of each is one N), of the
    model's means with the reference's, runs resampled within each (model, N).

    With the means at few N, rho takes few values; its interval says how often resampled runs
    reorder them. Ties are ranked by their average rank; a series constant over N (a resample
    that ties every mean) has no order to share and counts as rho = 0.
    """
    k = len(model)
    if k != len(reference) or k < 2:
        raise ValueError("needs the model and the reference at the same two N at least")

    def stat(*samples, axis):
        means_m = np.stack([s.mean(axis) for s in samples[:k]], axis=-1)
        means_r = np.stack([s.mean(axis) for s in samples[k:]], axis=-1)
        return spearman_rows(means_m, means_r)

    return bootstrap_interval((*model, *reference), stat, seed=seed, resamples=resamples)


def spearman_rows(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Spearman's rho of x and y along the last axis (shape (..., K) each -> (...)); 0 where
    either is constant (no order). :func:`scipy.stats.spearmanr` on one pair, vectorised over
    resamples."""
    rx = rankdata(x, axis=-1)
    ry = rankdata(y, axis=-1)
    rx = rx - rx.mean(axis=-1, keepdims=True)
    ry = ry - ry.mean(axis=-1, keepdims=True)
    den = np.sqrt((rx**2).sum(-1) * (ry**2).sum(-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, (rx * ry).sum(-1) / den, 0.0)


def ratio_of_spreads(num: tuple[float, float, float], den: tuple[float, float, float]) -> Interval:
    """num / den for two positive quantities each given as (median, lo, hi) of repeated
    timings: the median ratio and its extreme range [lo_num / hi_den, hi_num / lo_den], an
    interval at least as wide as that of any pairing of the repeats."""
    (m1, lo1, hi1), (m2, lo2, hi2) = num, den
    with np.errstate(divide="ignore", invalid="ignore"):
        return Interval(m1 / m2, lo1 / hi2, hi1 / lo2)


def all_of(decisions: Iterable[Decision]) -> Decision:
    """Every test holds: False if one fails, else None if one is undecided, else True."""
    ds = list(decisions)
    if any(d is False for d in ds):
        return False
    if any(d is None for d in ds):
        return None
    return True


def any_of(decisions: Iterable[Decision]) -> Decision:
    """One test holds at least: True if one holds, else None if one is undecided, else False
    (the negation of :func:`all_of` of the negated decisions)."""
    none_holds = all_of(None if d is None else not d for d in decisions)
    return None if none_holds is None else not none_holds


def most(decisions: Iterable[Decision]) -> Decision:
    """More than half hold ("for most N"): True when the holding ones are more than half
    whatever the undecided ones turn out to be, False when they cannot be even if every
    undecided one held, None otherwise."""
    ds = list(decisions)
    held = sum(d is True for d in ds)
    open_ = sum(d is None for d in ds)
    if 2 * held > len(ds):
        return True
    if 2 * (held + open_) <= len(ds):
        return False
    return None
