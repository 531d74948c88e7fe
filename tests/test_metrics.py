"""M_c,k and M_d,k (eqs. 3, 4, 14) and their time means (eq. 5)."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flockpipe.metrics import (
    central_metrics,
    check_ks,
    metrics_of_positions,
    summary_over_runs,
    time_mean,
)

D, EPS = 0.6, 0.15


def hexagon(spacing: float) -> np.ndarray:
    """A robot and its six lattice neighbours: every robot has >= 3 neighbours at `spacing`."""
    ang = np.arange(6) * np.pi / 3
    ring = spacing * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return np.vstack([[0.0, 0.0], ring])


def test_perfect_lattice_md_is_one_mc_is_zero():
    mc, md = metrics_of_positions(hexagon(D), [3], D, EPS)
    assert md[0] == pytest.approx(1.0)
    assert mc[0] == pytest.approx(0.0, abs=1e-12)


def test_hand_computed_line():
    # three robots on a line at 0, 0.6, 1.5: nearest-2 distances per robot
    xy = np.array([[0.0, 0.0], [0.6, 0.0], [1.5, 0.0]])
    mc, md = metrics_of_positions(xy, [1, 2], D, EPS)
    # k=1: nearest 0.6, 0.6, 0.9 -> mc = mean(0, 0, 0.3) = 0.1; md = mean(1, 1, 0) = 2/3
    assert mc[0] == pytest.approx(0.1) and md[0] == pytest.approx(2 / 3)
    # k=2: robot0 (0.6,1.5) robot1 (0.6,0.9) robot2 (0.9,1.5)
    assert mc[1] == pytest.approx(np.mean([1.05, 0.75, 1.2]) - D)
    assert md[1] == pytest.approx(np.mean([0.5, 0.5, 0.0]))


@settings(max_examples=30, deadline=None)
@given(st.integers(5, 30), st.integers(0, 10_000))
def test_metrics_invariant_to_robot_order(n, seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-2, 2, size=(n, 2))
    perm = rng.permutation(n)
    a = metrics_of_positions(xy, [1, 3], D, EPS)
    b = metrics_of_positions(xy[perm], [1, 3], D, EPS)
    assert np.allclose(a[0], b[0]) and np.allclose(a[1], b[1])


@settings(max_examples=30, deadline=None)
@given(st.integers(5, 30), st.integers(0, 10_000))
def test_metrics_match_brute_force(n, seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-2, 2, size=(n, 2))
    d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    near = np.sort(d, axis=1)[:, :4]
    mc, md = metrics_of_positions(xy, [4], D, EPS)
    assert mc[0] == pytest.approx((near.mean(axis=1) - D).mean())
    assert md[0] == pytest.approx(((near >= D - EPS) & (near <= D + EPS)).mean())
    assert 0.0 <= md[0] <= 1.0


def test_central_metrics_eq14():
    offsets = np.array([[0.6, 0.0], [0.0, 0.5], [-1.0, 0.0], [0.0, -1.4]])
    mc, md = central_metrics(offsets, [3], D, EPS)
    assert mc[0] == pytest.approx((0.6 + 0.5 + 1.0) / 3 - D)
    assert md[0] == pytest.approx(2 / 3)


def test_k_must_be_below_n():
    with pytest.raises(ValueError, match="N - 1"):
        check_ks([3], 3)
    with pytest.raises(ValueError):
        check_ks([0], 5)


def test_time_mean_drops_transient():
    steps = np.arange(10)
    df = pd.DataFrame(
        {
            "run": 0,
            "step": steps,
            "t": steps * 0.05,
            "k": 3,
            "mc": np.where(steps < 4, 100.0, 1.0),
            "md": 0.5,
        }
    )
    per_run = time_mean(df, 4)
    assert per_run["mc"].iloc[0] == 1.0
    summ = summary_over_runs(per_run)
    assert summ["n_runs"].iloc[0] == 1
