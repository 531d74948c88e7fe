"""flockpipe.analysis.uncertainty: every interval on samples built to sit clearly on either side of
its threshold and on one that straddles it, the three-way decision each allows, and the combination
of several decisions ("for most N") with undecided ones among them."""

import warnings

import numpy as np
import pytest
from scipy.stats import spearmanr
from summary_inputs import spaced

from flockpipe.analysis import uncertainty as unc
from flockpipe.analysis.uncertainty import Interval

RESAMPLES = 300
NAN = float("nan")


# --- Interval --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "lo, hi, above_0, below_0",
    [
        (0.5, 1.0, True, False),  # wholly above
        (-1.0, -0.5, False, True),  # wholly below
        (-0.5, 0.5, None, None),  # straddles
        (-1.0, 0.0, False, None),  # touching from below: not above, not wholly below
        (0.0, 1.0, None, False),  # touching from above: not wholly above, not below
        (NAN, NAN, None, None),  # no interval decides nothing
        (0.5, NAN, None, None),
    ],
)
def test_above_and_below(lo, hi, above_0, below_0):
    iv = Interval(0.0, lo, hi)
    assert iv.above(0.0) is above_0
    assert iv.below(0.0) is below_0


@pytest.mark.parametrize(
    "lo, hi, inside",
    [
        (0.1, 0.15, True),
        (0.0, 0.2, True),  # the bounds of the band are in it
        (0.25, 0.3, False),
        (-0.5, -0.1, False),
        (0.15, 0.25, None),  # straddles the upper bound
        (-0.1, 0.1, None),  # straddles the lower bound
        (-0.1, 0.3, None),  # covers the band
        (NAN, NAN, None),
    ],
)
def test_within(lo, hi, inside):
    assert Interval(0.1, lo, hi).within(0.0, 0.2) is inside


def test_map_and_text():
    """A monotone function maps every bound; missing bounds print as dashes."""
    iv = Interval(0.0, -1.0, 1.0).map(np.exp)
    assert (iv.point, iv.lo, iv.hi) == (1.0, float(np.exp(-1.0)), float(np.exp(1.0)))
    assert str(iv) == "1 [0.368, 2.72]"
    assert str(Interval(0.25, NAN, NAN)) == "0.25 [–, –]"


# --- intervals over runs ---------------------------------------------------------------------


def test_mean_difference_on_either_side_and_straddling():
    a = spaced(1.0, 0.01)
    clear = unc.mean_difference(a, spaced(0.9, 0.01), seed=1, resamples=RESAMPLES)
    assert clear.point == pytest.approx(0.1)
    assert clear.lo <= clear.point <= clear.hi
    assert clear.above(0.0) is True and clear.below(0.0) is False
    other_way = unc.mean_difference(spaced(0.9, 0.01), a, seed=1, resamples=RESAMPLES)
    assert other_way.above(0.0) is False and other_way.below(0.0) is True
    wide = unc.mean_difference(a, spaced(0.9, 1.0), seed=1, resamples=RESAMPLES)
    assert wide.point == pytest.approx(0.1)
    assert wide.above(0.0) is None


def test_relative_difference_at_15_percent():
    """15 % off the reference: inside a 20 % and a 40 % band, outside a 10 % one, and a wide
    spread over runs straddles the 20 % band; the reference's sign does not matter."""
    ref = spaced(2.0, 0.02)
    tight = unc.relative_difference(spaced(2.3, 0.02), ref, seed=3, resamples=RESAMPLES)
    assert tight.point == pytest.approx(0.15)
    assert [tight.within(-t, t) for t in (0.2, 0.4, 0.1)] == [True, True, False]
    wide = unc.relative_difference(spaced(2.3, 0.8), ref, seed=3, resamples=RESAMPLES)
    assert wide.lo < 0.2 < wide.hi and wide.within(-0.2, 0.2) is None
    negative = unc.relative_difference(spaced(-2.3, 0.02), -ref, seed=3, resamples=RESAMPLES)
    assert negative.point == pytest.approx(-0.15)
    assert negative.within(-0.2, 0.2) is True and negative.within(-0.1, 0.1) is False


def test_abs_gap_difference_compares_the_sizes_of_two_gaps():
    """|large gap| - |small gap|, whatever the sign of each gap."""
    kin = (spaced(1.02, 0.005), spaced(1.0, 0.005))  # a gap of 0.02
    miss = (spaced(1.0, 0.005), spaced(1.5, 0.005))  # a gap of -0.5
    wider = unc.abs_gap_difference(kin, miss, seed=4, resamples=RESAMPLES)
    assert wider.point == pytest.approx(0.48)
    assert wider.above(0.0) is True
    narrower = unc.abs_gap_difference(miss, kin, seed=4, resamples=RESAMPLES)
    assert narrower.point == pytest.approx(-0.48)
    assert narrower.above(0.0) is False
    noisy = (spaced(1.0, 0.3), spaced(1.02, 0.3))  # a gap of 0.02 too, spread wide
    assert unc.abs_gap_difference(kin, noisy, seed=4, resamples=RESAMPLES).above(0.0) is None


def test_rank_correlation_of_means_over_n():
    """A model whose means rise with the reference's has rho = 1 and decides "follows"; one
    falling, rho = -1; one nearly flat with wide spreads over runs is undecided."""
    ref = [spaced(m, 0.01) for m in (1.0, 1.5, 2.0, 2.5)]
    rising = [spaced(m, 0.01) for m in (0.8, 1.0, 1.4, 1.5)]
    follows = unc.rank_correlation_of_means(rising, ref, seed=5, resamples=RESAMPLES)
    assert (follows.point, follows.lo, follows.hi) == (1.0, 1.0, 1.0)
    assert follows.above(0.0) is True
    falling = unc.rank_correlation_of_means(rising[::-1], ref, seed=5, resamples=RESAMPLES)
    assert falling.point == -1.0 and falling.above(0.0) is False
    flat = [spaced(m, 0.5) for m in (1.0, 1.01, 0.99, 1.02)]
    undecided = unc.rank_correlation_of_means(flat, ref, seed=5, resamples=RESAMPLES)
    assert undecided.lo < 0.0 < undecided.hi and undecided.above(0.0) is None


def test_rank_correlation_needs_the_same_two_n_at_least():
    one = [spaced(1.0, 0.1)]
    with pytest.raises(ValueError, match="two N at least"):
        unc.rank_correlation_of_means(one, one, seed=0, resamples=RESAMPLES)
    with pytest.raises(ValueError):
        unc.rank_correlation_of_means(one * 3, one * 2, seed=0, resamples=RESAMPLES)


def test_spearman_rows_is_scipys_spearmanr_row_by_row():
    """On random rows (ties among them), vectorised over two leading axes, as scipy gives it;
    0 for a constant row (scipy: NaN), which has no order to share."""
    rng = np.random.default_rng(7)
    x = rng.integers(0, 4, size=(3, 5, 6)).astype(float)
    y = rng.normal(size=(3, 5, 6))
    x[0, 0] = 2.0  # a constant row
    got = unc.spearman_rows(x, y)
    assert got.shape == (3, 5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns of the constant row
        want = [[spearmanr(x[i, j], y[i, j]).statistic for j in range(5)] for i in range(3)]
    assert np.isnan(want[0][0]) and got[0, 0] == 0.0
    want[0][0] = 0.0
    np.testing.assert_allclose(got, want)


def test_a_resample_tying_every_mean_keeps_the_interval():
    """Few discrete runs, where one resample can tie the model's means over every N: the
    interval stays defined (that resample counts as rho = 0) instead of turning NaN."""
    model = [np.array([1.0, 1.0, 2.0]), np.array([1.0, 2.0, 2.0]), np.array([2.0, 2.0, 2.0])]
    reference = [np.array([0.1, 0.1]), np.array([0.2, 0.2]), np.array([0.3, 0.3])]
    rho = unc.rank_correlation_of_means(model, reference, seed=0, resamples=RESAMPLES)
    assert rho.point == pytest.approx(1.0)
    assert np.isfinite(rho.lo) and np.isfinite(rho.hi) and rho.lo <= 0.0 < rho.hi


# --- the spread of repeated timings ----------------------------------------------------------


def test_ratio_of_spreads_takes_the_extremes():
    """(median, lo, hi) over (median, lo, hi): the ratio of the medians within [lo / hi,
    hi / lo]; narrow spreads decide "faster", wide ones straddle 1, a missing spread decides
    nothing."""
    narrow = unc.ratio_of_spreads((10.0, 9.0, 11.0), (2.0, 1.9, 2.1))
    assert (narrow.point, narrow.lo, narrow.hi) == (5.0, 9.0 / 2.1, 11.0 / 1.9)
    assert narrow.above(1.0) is True
    assert unc.ratio_of_spreads((2.0, 1.9, 2.1), (10.0, 9.0, 11.0)).above(1.0) is False
    wide = unc.ratio_of_spreads((1.2, 0.8, 1.6), (1.0, 0.9, 1.1))
    assert wide.point == pytest.approx(1.2) and wide.above(1.0) is None
    missing = unc.ratio_of_spreads((1.2, NAN, NAN), (1.0, 0.9, 1.1))
    assert missing.point == pytest.approx(1.2) and missing.above(1.0) is None


# --- too few values, reproducibility ---------------------------------------------------------


def test_a_sample_of_one_value_has_no_interval():
    """One run gives a point but NaN bounds: no decision, whatever side the point is on; a
    sample of no values (NaN dropped) gives no point either."""
    one = unc.mean_difference(np.array([5.0]), spaced(0.0, 0.01), seed=0, resamples=RESAMPLES)
    assert one.point == pytest.approx(5.0)
    assert np.isnan(one.lo) and np.isnan(one.hi)
    assert one.above(0.0) is None and one.below(0.0) is None and one.within(4, 6) is None
    none = unc.mean_difference(np.array([NAN]), spaced(0.0, 0.01), seed=0, resamples=RESAMPLES)
    assert np.isnan(none.point) and none.above(0.0) is None


def test_nan_runs_are_dropped():
    a = np.append(spaced(1.0, 0.01), NAN)
    got = unc.mean_difference(a, spaced(0.0, 0.01), seed=0, resamples=RESAMPLES)
    assert got == unc.mean_difference(
        spaced(1.0, 0.01), spaced(0.0, 0.01), seed=0, resamples=RESAMPLES
    )


def test_seeded_intervals_are_reproducible():
    """The same seed gives the same interval; another seed another one (same point)."""
    rng = np.random.default_rng(11)
    a, b = rng.normal(1.0, 0.3, 12), rng.normal(1.0, 0.3, 12)
    first = unc.relative_difference(a, b, seed=2023, resamples=RESAMPLES)
    assert unc.relative_difference(a, b, seed=2023, resamples=RESAMPLES) == first
    other = unc.relative_difference(a, b, seed=2024, resamples=RESAMPLES)
    assert other.point == first.point and (other.lo, other.hi) != (first.lo, first.hi)


# --- several decisions as one ----------------------------------------------------------------


@pytest.mark.parametrize(
    "decisions, every, one, most",
    [
        ([True, True, True], True, True, True),
        ([False, False, False], False, False, False),
        ([True, True, False], False, True, True),
        ([True, False, False], False, True, False),
        ([True, True, None], None, True, True),  # 2 of 3 hold whatever the undecided one is
        ([True, None, False], False, True, None),  # 1 or 2 of 3: undecided
        ([True, None, None, False], False, True, None),
        ([True, False, None, False], False, True, False),  # 2 of 4 at most: not more than half
        ([None, None], None, None, None),
        ([None, False], False, None, False),  # 1 of 2 at most: not more than half
        ([], True, False, False),
    ],
)
def test_all_of_any_of_most(decisions, every, one, most):
    assert unc.all_of(decisions) is every
    assert unc.any_of(iter(decisions)) is one
    assert unc.most(decisions) is most
