"""M_c,k and M_d,k (eqs. 3, 4, 14) and their time means (eq. 5)."""

import re

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flockpipe.metrics import (
    central_metrics,
    check_ks,
    flock_split,
    metrics_of_positions,
    one_group_mean,
    step_groups,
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


# --- check_ks: the accepted k and the messages --------------------------------------------------


def test_check_ks_sorts_deduplicates_and_makes_int64():
    """Repeated, unsorted or float-typed k give the sorted unique int64 array of k."""
    got = check_ks([3, 1, 3], 5)
    assert got.dtype == np.int64 and got.tolist() == [1, 3]
    got = check_ks([2.0, 1.0], 5)
    assert got.dtype == np.int64 and got.tolist() == [1, 2]


@pytest.mark.parametrize("ks", [[1], [4], [1, 4]])
def test_check_ks_accepts_1_to_n_minus_1(ks):
    """k = 1 and k = N - 1 are the inclusive ends of the valid range."""
    assert check_ks(ks, 5).tolist() == ks


@pytest.mark.parametrize(
    "ks, shown",
    [([0], "[0]"), ([5], "[5]"), ([0, 3], "[0, 3]"), ([1, 5], "[1, 5]"), ([1, 2, 5], "[1, 2, 5]")],
)
def test_check_ks_refuses_k_outside_1_to_n_minus_1(ks, shown):
    """Any k below 1 or above N - 1 is refused; the message gives N - 1 and the sorted k."""
    msg = f"metric k must satisfy 1 <= k <= N - 1 = 4, got {shown}"
    with pytest.raises(ValueError, match=f"^{re.escape(msg)}$"):
        check_ks(ks, 5)


def test_check_ks_needs_at_least_one_k():
    with pytest.raises(ValueError, match="^metrics need at least one k$"):
        check_ks([], 5)


# --- precision and the central robot ------------------------------------------------------------


def test_float32_positions_are_measured_in_double_precision():
    """Trajectory tables hold float32 positions: the metrics equal those of the same positions
    in float64, bit for bit (distances are not computed in float32)."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(-2, 2, size=(8, 2)).astype(np.float32)
    got = metrics_of_positions(xy, [1, 3], D, EPS)
    want = metrics_of_positions(xy.astype(np.float64), [1, 3], D, EPS)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
    offsets = rng.uniform(-1, 1, size=(6, 2)).astype(np.float32)
    got = central_metrics(offsets, [2, 6], D, EPS)
    want = central_metrics(offsets.astype(np.float64), [2, 6], D, EPS)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])


def test_central_metrics_k_may_be_every_neighbour_not_more():
    """With 4 neighbour offsets (N = 5) k = 4 averages them all; k = 5 is refused."""
    offsets = np.array([[0.6, 0.0], [0.0, 0.5], [-1.0, 0.0], [0.0, -1.4]])
    mc, md = central_metrics(offsets, [1, 4], D, EPS)
    np.testing.assert_allclose(mc, [0.5 - D, (0.6 + 0.5 + 1.0 + 1.4) / 4 - D])
    np.testing.assert_allclose(md, [1.0, 2 / 4])
    with pytest.raises(ValueError, match=re.escape("1 <= k <= N - 1 = 4, got [5]")):
        central_metrics(offsets, [5], D, EPS)


# --- time means (eq. 5) and the summary over runs -----------------------------------------------


def _long_metrics():
    """Two runs, k = 1 and 3, steps 0..3: mc = 10 run + step + k, md = step / 10 (+ 0.5 for
    k = 3)."""
    rows = [
        (run, step, k, 10.0 * run + step + k, step / 10 + (0.5 if k == 3 else 0.0))
        for run in (0, 1)
        for step in range(4)
        for k in (1, 3)
    ]
    return pd.DataFrame(rows, columns=["run", "step", "k", "mc", "md"])


def test_time_mean_keeps_step_k_start_and_groups_by_run_and_k():
    """Eq. 5 averages steps k_start .. k_max, k_start included, per (run, k)."""
    per_run = time_mean(_long_metrics(), 2)
    assert per_run.columns.tolist() == ["run", "k", "mc", "md"]
    assert per_run[["run", "k"]].values.tolist() == [[0, 1], [0, 3], [1, 1], [1, 3]]
    # steps 2 and 3: mean step 2.5
    np.testing.assert_allclose(per_run["mc"], [3.5, 5.5, 13.5, 15.5])
    np.testing.assert_allclose(per_run["md"], [0.25, 0.75, 0.25, 0.75])


def test_time_mean_of_md_only():
    """Without an mc column (uM-C records only M_d) the mean is of md alone."""
    per_run = time_mean(_long_metrics().drop(columns="mc"), 3)
    assert per_run.columns.tolist() == ["run", "k", "md"]
    np.testing.assert_allclose(per_run["md"], [0.3, 0.8, 0.3, 0.8])


def test_summary_over_runs_columns_and_values():
    """Per k: mean and sample standard deviation over runs, the number of runs and of split
    runs (an integer count)."""
    per_run = time_mean(_long_metrics(), 2)
    per_run["split"] = [True, True, False, False]
    summ = summary_over_runs(per_run)
    assert summ.columns.tolist() == [
        "k", "mc_mean", "mc_std", "md_mean", "md_std", "n_runs", "n_split"
    ]  # fmt: skip
    assert summ["k"].tolist() == [1, 3]
    np.testing.assert_allclose(summ["mc_mean"], [8.5, 10.5])
    np.testing.assert_allclose(summ["mc_std"], [np.sqrt(50), np.sqrt(50)])  # 10 apart, ddof 1
    np.testing.assert_allclose(summ["md_mean"], [0.25, 0.75])
    np.testing.assert_allclose(summ["md_std"], [0.0, 0.0], atol=1e-15)
    assert summ["n_runs"].tolist() == [2, 2]
    assert summ["n_split"].tolist() == [1, 1] and summ["n_split"].dtype.kind == "i"


def test_summary_over_runs_of_md_only_without_split():
    summ = summary_over_runs(time_mean(_long_metrics().drop(columns="mc"), 2))
    assert summ.columns.tolist() == ["k", "md_mean", "md_std", "n_runs"]


# --- flock_split ------------------------------------------------------------------------------

R_W = 1.5


def _split_traj():
    """Two runs (ids 3 and 7) of three robots over steps 0..3, sensing range 1.5 m.

    run 3: a line at 0, 1.5, 3 (every link exactly at R_w) at steps 0-1; robot 2 at 4.6 (1.6
    beyond robot 1) at step 2; robots at 0, 5, 10 at step 3: components 1, 1, 2, 3.
    run 7: three robots 1.6 apart at steps 0-2 (3 components), regrouped at 0, 1.5, 3 at step 3.
    """
    xs = {
        3: [[0, 1.5, 3], [0, 1.5, 3], [0, 1.5, 4.6], [0, 5, 10]],
        7: [[0, 1.6, 3.2], [0, 1.6, 3.2], [0, 1.6, 3.2], [0, 1.5, 3]],
    }
    rows = [
        (run, step, robot, x, 0.0, 0.5)
        for run, steps in xs.items()
        for step, line in enumerate(steps)
        for robot, x in enumerate(line)
    ]
    return pd.DataFrame(rows, columns=["run", "step", "robot", "x", "y", "theta"])


def test_flock_split_by_hand():
    """Components at the first and the last step, the fraction of steps >= k_start with
    several components (k_start included) and the split flag, per run in run order."""
    out = flock_split(_split_traj(), R_W, k_start=1)
    assert out.columns.tolist() == [
        "run", "components_start", "components", "split_fraction", "split"
    ]  # fmt: skip
    assert out["run"].tolist() == [3, 7]
    assert out["components_start"].tolist() == [1, 3]
    assert out["components"].tolist() == [3, 1]
    assert out["split_fraction"].tolist() == pytest.approx([2 / 3, 2 / 3])
    assert out["split"].tolist() == [True, False]


def test_flock_split_default_k_start_and_two_groups():
    """k_start defaults to 0; a flock in exactly two groups at the last step is split."""
    traj = _split_traj()
    traj = traj[traj["step"] <= 2]  # run 3 ends in 2 groups, run 7 in 3
    out = flock_split(traj, R_W)
    assert out["components"].tolist() == [2, 3]
    assert out["split"].tolist() == [True, True]
    assert out["split_fraction"].tolist() == pytest.approx([1 / 3, 1.0])


def test_flock_split_without_kept_steps():
    """k_start beyond the last step: no step is averaged, split_fraction is 0."""
    out = flock_split(_split_traj(), R_W, k_start=10)
    assert out["split_fraction"].tolist() == [0.0, 0.0]
    assert out["components"].tolist() == [3, 1]


def test_step_groups_by_hand():
    """Components at every step, one row per run and step in run and step order."""
    out = step_groups(_split_traj(), R_W)
    assert out.columns.tolist() == ["run", "step", "components"]
    assert out["run"].tolist() == [3] * 4 + [7] * 4
    assert out["step"].tolist() == [0, 1, 2, 3] * 2
    assert out["components"].tolist() == [1, 1, 2, 3, 3, 3, 3, 1]


def test_flock_split_from_given_groups_equals_its_own():
    """flock_split reads the step_groups it is given instead of recomputing them."""
    traj = _split_traj()
    own = flock_split(traj, R_W, k_start=1)
    pd.testing.assert_frame_equal(flock_split(traj, R_W, 1, step_groups(traj, R_W)), own)
    groups = step_groups(traj, R_W).assign(components=1)  # every step one group
    given_ = flock_split(traj, R_W, 1, groups)
    assert given_["split_fraction"].tolist() == [0.0, 0.0]


def _split_metrics():
    """Metrics of _split_traj's runs 3 and 7, k = 1 and 2, steps 0..3: mc = 10 step + k,
    md = run + step."""
    rows = [
        (run, step, k, 10.0 * step + k, float(run + step))
        for run in (3, 7)
        for step in range(4)
        for k in (1, 2)
    ]
    return pd.DataFrame(rows, columns=["run", "step", "k", "mc", "md"])


def test_one_group_mean_averages_the_one_group_steps_from_k_start():
    """Run 3 is one group at steps 0 and 1, run 7 at step 3 only: from k_start = 1 the mean is
    step 1's for run 3 and step 3's for run 7; from k_start = 0 run 3 averages steps 0 and 1."""
    groups = step_groups(_split_traj(), R_W)
    out = one_group_mean(_split_metrics(), groups, k_start=1)
    assert out.columns.tolist() == ["run", "k", "mc_one_group", "md_one_group", "one_group_steps"]
    assert out[["run", "k"]].values.tolist() == [[3, 1], [3, 2], [7, 1], [7, 2]]
    np.testing.assert_allclose(out["mc_one_group"], [11, 12, 31, 32])
    np.testing.assert_allclose(out["md_one_group"], [4, 4, 10, 10])
    assert out["one_group_steps"].tolist() == [1, 1, 1, 1]
    from_0 = one_group_mean(_split_metrics(), groups, k_start=0)
    np.testing.assert_allclose(from_0["mc_one_group"], [6, 7, 31, 32])
    assert from_0["one_group_steps"].tolist() == [2, 2, 1, 1]


def test_one_group_mean_of_a_run_never_split_is_its_eq_5_mean_exactly():
    """A run that is one group at every step gets time_mean's means bit for bit, beside a run
    split at every other step (no rounding noise that a bootstrap interval of the difference
    could read as a difference)."""
    rng = np.random.default_rng(3)
    steps = np.arange(200)
    metrics = pd.DataFrame(
        {
            "run": np.repeat([0, 1], steps.size),
            "step": np.tile(steps, 2),
            "k": 3,
            "mc": rng.normal(0.1, 0.05, 2 * steps.size),
            "md": rng.integers(0, 13, 2 * steps.size) / 12,  # N = 4, k = 3: multiples of 1/12
        }
    )
    groups = metrics[["run", "step"]].assign(components=1)
    groups.loc[(groups["run"] == 0) & (groups["step"] % 2 == 1), "components"] = 2
    out = one_group_mean(metrics, groups, k_start=50)
    every = time_mean(metrics, 50)
    assert out["one_group_steps"].tolist() == [75, 150]
    assert out["md_one_group"].iloc[1] == every["md"].iloc[1]
    assert out["mc_one_group"].iloc[1] == every["mc"].iloc[1]
    kept = metrics[(metrics["run"] == 0) & (metrics["step"] >= 50) & (metrics["step"] % 2 == 0)]
    assert out["md_one_group"].iloc[0] == pytest.approx(kept["md"].mean())


def test_one_group_mean_is_nan_without_a_one_group_step():
    """From k_start = 2 run 3 is never one group: NaN, no step; run 7 keeps step 3."""
    out = one_group_mean(_split_metrics(), step_groups(_split_traj(), R_W), k_start=2)
    assert out["mc_one_group"].isna().tolist() == [True, True, False, False]
    assert out["md_one_group"].isna().tolist() == [True, True, False, False]
    assert out["one_group_steps"].tolist() == [0, 0, 1, 1]
    np.testing.assert_allclose(out["md_one_group"].iloc[2:], [10, 10])


def test_one_group_mean_refuses_steps_without_a_group_count():
    groups = step_groups(_split_traj(), R_W)
    with pytest.raises(ValueError, match="group counts"):
        one_group_mean(_split_metrics(), groups[groups["step"] < 3], k_start=0)
