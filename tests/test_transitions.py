"""Recorded uM-C transition probabilities (Table 1) and the geometry of the zones (eqs. 8-18)."""

import math
import re
import runpy
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flockpipe.calibration.transitions import (
    fit_transitions,
    mean_speed,
    population_occupancy,
    probabilities,
    record_transitions,
    recorded_probabilities,
    run_counts,
    table1,
    transition_counts,
    zone_code,
)
from flockpipe.geometry import (
    geometric_probabilities,
    initial_fractions,
    n_neighbours,
    n_neighbours_max,
    scenario_radii,
    transition_zone_probabilities,
    zone_radii,
)
from flockpipe.scenario import Scenario

D, EPS, R_S = 0.6, 0.15, 1.5


def two_robots(distances):
    """Run of two robots: robot 0 at the origin, robot 1 on the x axis at the given distances."""
    poses = np.zeros((1, len(distances), 2, 3))
    poses[0, :, 1, 0] = distances
    return poses


# R, F, F, A, A, F, A (beyond R_S), A, R: transitions R-F, F-F, F-A, A-A, A-F, F-A, A-A, A-R
HAND = [0.3, 0.5, 0.6, 0.8, 1.0, 0.7, 2.0, 1.0, 0.4]


def test_hand_built_two_robot_counts():
    counts, occupancy = transition_counts(two_robots(HAND), 1, D, EPS, k_start=0)
    # each pair is two neighbour-steps (seen from either robot); zone A is not bounded by R_S
    expected = np.array([[0, 2, 0], [0, 2, 4], [2, 2, 4]])
    np.testing.assert_array_equal(counts, expected)
    np.testing.assert_array_equal(occupancy, [2, 6, 8])  # steps 0..7 of both robots
    p = probabilities(counts)
    assert p[0, 1] == 1.0 and p[1, 0] == 0.0 and p[1, 2] == pytest.approx(2 / 3)
    assert p[2, 1] == 0.25


def test_k_start_drops_early_steps():
    counts, occupancy = transition_counts(two_robots(HAND), 1, D, EPS, k_start=2)
    np.testing.assert_array_equal(counts, [[0, 0, 0], [0, 0, 4], [2, 2, 4]])
    np.testing.assert_array_equal(occupancy, [0, 4, 8])


def test_zone_boundaries():
    r_r, r_a = D - EPS, D + EPS
    assert zone_code(r_r - 1e-9, r_r, r_a) == 0
    assert zone_code(r_r, r_r, r_a) == 1
    assert zone_code(r_a, r_r, r_a) == 1
    assert zone_code(r_a + 1e-9, r_r, r_a) == 2
    assert zone_code(R_S + 1e-9, r_r, r_a) == 2  # zone A is not bounded by R_S


def test_table_rows_and_table1():
    df = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05, traj="eight")
    assert len(df) == 9 and set(df["traj"]) == {"eight"}
    np.testing.assert_allclose(recorded_probabilities(df, 2), [1.0, 0.0, 2 / 3, 0.25])
    t1 = table1(df)
    assert t1.loc["p_F-A", "N=2"] == pytest.approx(2 / 3) and t1.loc["count_A-F", "N=2"] == "2/8"
    with pytest.raises(ValueError, match="N = 5"):
        recorded_probabilities(df, 5)


# A second hand-built run, for the other trajectory: F, F, R, F, A, A, F, R, R: transitions F-F,
# F-R, R-F, F-A, A-A, A-F, F-R, R-R, so p_R-F = 1/2, p_F-R = 2/4, p_F-A = 1/4, p_A-F = 1/2
OTHER = [0.7, 0.7, 0.3, 0.5, 0.8, 0.8, 0.5, 0.3, 0.3]
HAND_P = [1.0, 0.0, 2 / 3, 0.25]
OTHER_P = [0.5, 0.5, 0.25, 0.5]  # every one differs from HAND_P


def both_trajectories(static_first):
    """A Table 1 of N = 2 holding different probabilities for 'static' and 'eight'."""
    static = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05, traj="static")
    eight = fit_transitions(two_robots(OTHER), 2, D, EPS, R_S, 0, 0.05, traj="eight")
    parts = [static, eight] if static_first else [eight, static]
    return pd.concat(parts, ignore_index=True)


def test_fit_transitions_labels_the_trajectory_it_is_asked_for():
    for traj in ("static", "eight"):
        df = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05, traj=traj)
        assert set(df["traj"]) == {traj}
    np.testing.assert_allclose(
        recorded_probabilities(
            fit_transitions(two_robots(OTHER), 2, D, EPS, R_S, 0, 0.05, traj="eight"), 2
        ),
        OTHER_P,
    )


@pytest.mark.parametrize("static_first", [True, False])
def test_recorded_probabilities_are_those_of_the_trajectory_asked_for(static_first):
    table = both_trajectories(static_first)
    np.testing.assert_allclose(recorded_probabilities(table, 2, "static"), HAND_P)
    np.testing.assert_allclose(recorded_probabilities(table, 2, "eight"), OTHER_P)
    np.testing.assert_allclose(recorded_probabilities(table, 2), OTHER_P)  # default: eight
    with pytest.raises(ValueError, match="no recorded transition probabilities for N = 2, eight"):
        recorded_probabilities(table[table["traj"] == "static"], 2, "eight")
    assert table1(table, "static").loc["p_F-A", "N=2"] == pytest.approx(2 / 3)
    assert table1(table, "eight").loc["p_F-A", "N=2"] == 0.25


@pytest.mark.parametrize("static_first", [True, False])
def test_recorded_uMC_runs_on_its_scenario_trajectory(static_first):
    """uM-C (recorded) takes the Table 1 column of its scenario's trajectory."""
    from flockpipe.calibration.inputs import model_inputs
    from flockpipe.scenario import Scenario

    table = both_trajectories(static_first)
    for traj, expected in (("static", HAND_P), ("eight", OTHER_P)):
        scen = Scenario().with_(kind=traj)
        got = model_inputs(scen, 2, transitions=table)["p"]
        np.testing.assert_allclose(got, expected)


def test_extract_transitions_script_keeps_each_trajectory(tmp_path):
    """workflow/scripts/extract_transitions.py records each uM-A trajectory file under the
    trajectory that file was simulated on."""
    from flockpipe.io import read_table, write_table
    from flockpipe.trajectories import traj_frame

    params = {"controller.D": D, "eps": EPS, "sensing.range": R_S, "sensing.control_period": 0.05}
    paths = []
    for traj, dists in (("static", HAND), ("eight", OTHER)):
        path = tmp_path / f"{traj}.traj.parquet"
        write_table(traj_frame(two_robots(dists)), path, "traj", n=2, traj=traj, params=params)
        paths.append(str(path))
    out = SimpleNamespace(
        table=str(tmp_path / "transitions.parquet"),
        runs=str(tmp_path / "transition_runs.parquet"),
        csv=str(tmp_path / "table1.csv"),
    )
    sm = SimpleNamespace(
        input=SimpleNamespace(traj=paths),
        output=out,
        log=[str(tmp_path / "log.txt")],
        threads=1,
        params=SimpleNamespace(D=D, eps=EPS, R_S=R_S, k_start=0, dt=0.05, main_traj="eight"),
    )
    script = Path(__file__).resolve().parents[1] / "workflow/scripts/extract_transitions.py"
    runpy.run_path(str(script), init_globals={"snakemake": sm})
    table = read_table(out.table, "transitions")
    assert sorted(set(table["traj"])) == ["eight", "static"]
    np.testing.assert_allclose(recorded_probabilities(table, 2, "static"), HAND_P)
    np.testing.assert_allclose(recorded_probabilities(table, 2, "eight"), OTHER_P)
    csv = pd.read_csv(out.csv, index_col=0)
    assert float(csv.loc["p_F-A", "N=2"]) == 0.25  # Table 1 of the main trajectory, eight
    runs = read_table(out.runs, "transition_runs")  # one run per file: its counts are the pooled
    keys = ["traj", "n", "source", "target"]
    merged = table.merge(runs, on=keys, suffixes=("", "_run"))
    assert len(merged) == len(table) == 18 and set(runs["run"]) == {0}
    assert (merged["count"] == merged["count_run"]).all()
    assert (merged["total"] == merged["total_run"]).all()


def test_counts_per_run_add_up_to_the_pooled_counts():
    """record_transitions keeps each run's counts: run 0 is HAND, run 1 the same robots held at
    0.5 m (zone F throughout), so only run 0 has transitions out of F, and the pooled table's
    counts and totals are the sums over the two runs."""
    poses = np.concatenate([two_robots(HAND), two_robots([0.5] * len(HAND))])
    pooled, runs = record_transitions(poses, 2, D, EPS, R_S, 0, 0.05)
    counts, _ = run_counts(poses, 1, D, EPS, 0)
    np.testing.assert_array_equal(counts[0], [[0, 2, 0], [0, 2, 4], [2, 2, 4]])
    np.testing.assert_array_equal(counts[1], [[0, 0, 0], [0, 16, 0], [0, 0, 0]])
    fa = runs[(runs["source"] == "F") & (runs["target"] == "A")].set_index("run")
    assert fa["count"].to_dict() == {0: 4, 1: 0} and fa["total"].to_dict() == {0: 6, 1: 16}
    summed = runs.groupby(["source", "target"])[["count", "total"]].sum()
    by_pair = pooled.set_index(["source", "target"])[["count", "total"]]
    pd.testing.assert_frame_equal(summed.sort_index(), by_pair.sort_index())


def test_mean_speed_of_constant_motion():
    poses = np.zeros((2, 11, 3, 3))
    poses[:, :, :, 1] = (0.1 * 0.05 * np.arange(11))[None, :, None]
    assert mean_speed(poses, 0.05, 4) == pytest.approx(0.1)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_probabilities_are_valid(seed):
    rng = np.random.default_rng(seed)
    steps = rng.normal(0, 0.05, size=(1, 60, 5, 3))
    poses = np.cumsum(steps, axis=1) + rng.uniform(-0.8, 0.8, size=(1, 1, 5, 3))
    df = fit_transitions(poses, 5, D, EPS, R_S, 0, 0.05)
    p = df["p"].dropna()
    assert ((p >= 0) & (p <= 1)).all()
    out = df[df["source"] != df["target"]].groupby("source")["p"].sum(min_count=1).dropna()
    assert (out <= 1 + 1e-12).all()
    assert (df["count"] <= df["total"]).all()


def test_n_neighbours_eqs_15_to_18():
    assert n_neighbours_max(0.6, 1.5) == 23
    assert n_neighbours(4, 0.6, 1.5) == 3
    assert n_neighbours(100, 0.6, 1.5) == 23
    # D = 0.5, R_w = 1: l_max = 2, N_0 = 5, N_1 = floor(3.606) + 1 = 4, N_2 = 2 + 1 = 3 -> 18
    assert n_neighbours_max(0.5, 1.0) == 18
    with pytest.raises(ValueError):
        n_neighbours(1, 0.6, 1.5)


def test_eq8_by_hand():
    p = transition_zone_probabilities(0.1, 0.05, 0.45, 0.75, 1.5, 0.14)
    w = 0.01
    assert p[0] == pytest.approx((0.45**2 - 0.44**2) / (0.45**2 - 0.14**2))
    assert p[1] == pytest.approx(((0.45 + w) ** 2 - 0.45**2) / (0.75**2 - 0.45**2))
    assert p[2] == pytest.approx((0.75**2 - 0.74**2) / (0.75**2 - 0.45**2))
    assert p[3] == pytest.approx((0.76**2 - 0.75**2) / (1.5**2 - 0.75**2))
    assert np.all(transition_zone_probabilities(50.0, 0.05, 0.45, 0.75, 1.5, 0.14) <= 1.0)


def test_initial_fractions():
    paper = initial_fractions(0.45, 0.75, 1.5, "paper")
    area = initial_fractions(0.45, 0.75, 1.5, "area")
    assert paper.sum() == pytest.approx(1.0) and area.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(paper, np.array([0.09, 0.04, 0.25]) / 0.38)
    np.testing.assert_allclose(area, [0.09, 0.16, 0.75])
    with pytest.raises(ValueError):
        initial_fractions(0.45, 0.75, 1.5, "other")


def test_table_is_a_registered_kind(tmp_path):
    from flockpipe.io import read_table, write_table

    df = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05)
    write_table(df, tmp_path / "t.parquet", "transitions")
    back = read_table(tmp_path / "t.parquet", "transitions")
    pd.testing.assert_frame_equal(back[df.columns], df, check_dtype=False)


# --- geometry of the ideal flock and of the zones: boundaries, defaults and messages ------------


@pytest.mark.parametrize(
    "D, R_w, expected",
    [
        # N_0 = floor(2 sqrt 3) + 1 = 4, N_1 = floor(sqrt(12 - 3) / 1) + 1 = 4 (sqrt(9) is 3 less
        # one ulp in floating point: the 1e-12 of eq. 16 keeps it 3); l_max = 1 because
        # 2 R_w / (sqrt(3) D) = 2 exactly and eq. 17 is strict: 4 + 2 * 4 - 1 = 11
        (1.0, math.sqrt(3.0), 11),
        # bound 2 R_w / (sqrt(3) D) = 1 exactly: only row 0, N_0 = floor(sqrt 3) + 1 = 2 -> 1
        (1.0, math.sqrt(3.0) / 2.0, 1),
        (1.0, 1.0, 6),  # N_0 = 3, N_1 = floor(1) + 1 = 2: the hexagon of six
        (1.0, 0.4, 0),  # sensing range below the spacing: N_0 = 1 (the robot itself), none sensed
        (0.3, 1.5, 96),  # rows 11, 10, 10, 9, 8, 6: 11 + 2 * 43 - 1
    ],
)
def test_n_neighbours_max_hand_values(D, R_w, expected):
    """Eqs. 15-17 on lattices where a row ends exactly on the sensing circle or l_max is exact."""
    assert n_neighbours_max(D, R_w) == expected


@pytest.mark.parametrize("D, R_w", [(0.0, 1.5), (-0.6, 1.5), (0.6, 0.0), (0.6, -1.5)])
def test_n_neighbours_max_needs_positive_lengths(D, R_w):
    """A zero or negative spacing or range is refused with the values in the message."""
    with pytest.raises(ValueError, match=rf"^need D > 0 and R_w > 0, got D = {D}, R_w = {R_w}$"):
        n_neighbours_max(D, R_w)


def test_n_neighbours_of_the_smallest_flock_and_the_message():
    """N = 2 is the smallest flock (one neighbour); N = 1 is refused, with its message."""
    assert n_neighbours(2, 0.6, 1.5) == 1
    assert n_neighbours(3, 0.6, 1.5) == 2
    assert n_neighbours(24, 0.6, 1.5) == 23 and n_neighbours(25, 0.6, 1.5) == 23
    with pytest.raises(ValueError, match=r"^a flock needs N >= 2 robots, got 1$"):
        n_neighbours(1, 0.6, 1.5)


def test_zone_radii_of_the_paper_and_the_closed_outer_bound():
    """(R_R, R_A, R_S) = (D - eps, D + eps, R_S); R_A = R_S is allowed (zone A empty)."""
    assert zone_radii(0.6, 0.15, 1.5) == (0.6 - 0.15, 0.6 + 0.15, 1.5)
    assert zone_radii(0.5, 0.25, 0.75) == (0.25, 0.75, 0.75)
    assert zone_radii(0.5, 0.5 - 1e-9, 1.5)[0] == pytest.approx(1e-9)


@pytest.mark.parametrize(
    "D, eps, R_S, shown",
    [
        (0.5, 0.5, 1.5, "0.0, 1.0, 1.5"),  # R_R = 0
        (0.6, 0.0, 1.5, "0.6, 0.6, 1.5"),  # zone F of width 0
        (0.5, -0.25, 1.5, "0.75, 0.25, 1.5"),  # R_R > R_A
        (0.5, 0.25, 0.7, "0.25, 0.75, 0.7"),  # R_A beyond the sensing range
    ],
)
def test_zone_radii_refuses_inconsistent_zones(D, eps, R_S, shown):
    with pytest.raises(
        ValueError, match=rf"^zones need 0 < D - eps < D \+ eps <= R_S, got {shown}$"
    ):
        zone_radii(D, eps, R_S)


def test_eq8_at_rest_and_for_a_negative_speed():
    """V = 0: no band, no transition; a negative speed is refused with its message."""
    np.testing.assert_array_equal(
        transition_zone_probabilities(0.0, 0.05, 0.45, 0.75, 1.5, 0.14), np.zeros(4)
    )
    with pytest.raises(ValueError, match=r"^speed must be >= 0, got -0.1$"):
        transition_zone_probabilities(-0.1, 0.05, 0.45, 0.75, 1.5, 0.14)


def test_eq8_band_wider_than_zone_R():
    """A band 2 V T wider than R_R covers zone R whole: max(R_R - w, 0) keeps p_R-F = 1."""
    p = transition_zone_probabilities(2.0, 0.05, 0.15, 0.75, 1.5, 0.0)  # w = 0.2 > R_R
    assert p[0] == 1.0
    assert p[1] == pytest.approx((0.35**2 - 0.15**2) / (0.75**2 - 0.15**2))
    assert p[2] == pytest.approx((0.75**2 - 0.55**2) / (0.75**2 - 0.15**2))
    assert p[3] == pytest.approx((0.95**2 - 0.75**2) / (1.5**2 - 0.75**2))


def test_eq8_is_clipped_below_at_zero():
    """With R_p > R_R zone R has negative area and the raw eq. 8 ratio is negative: the
    documented clipping to [0, 1] returns 0 for it."""
    p = transition_zone_probabilities(0.1, 0.05, 0.45, 0.75, 1.5, 0.5)
    assert p[0] == 0.0 and 0.0 < p[1] < 1.0


def test_initial_fractions_default_mode_and_message():
    """The default init mode is ``paper``; an unknown mode names the two choices."""
    np.testing.assert_array_equal(
        initial_fractions(0.45, 0.75, 1.5), initial_fractions(0.45, 0.75, 1.5, "paper")
    )
    with pytest.raises(
        ValueError, match=r"^unknown init mode 'other'; choose from \('paper', 'area'\)$"
    ):
        initial_fractions(0.45, 0.75, 1.5, "other")


def test_eq9_is_eq8_at_the_scenarios_radii_times_gamma_clipped_to_0_1():
    """P_T(X-Y)|X of eq. 8 at the scenario's radii (R_p the robot's diameter unless given)
    times Gamma_X-Y, each Gamma clipped to [0, 1] first."""
    scen = Scenario()
    r_r, r_a, r_s = scenario_radii(scen)
    assert (r_r, r_a, r_s) == zone_radii(scen.controller.D, scen.eps, scen.sensing.range)
    gamma = [0.5, 2.0, -0.5, 1.0]
    for r_p, default in ((scen.robot.diameter, None), (0.05, 0.05)):
        pt = transition_zone_probabilities(0.12, scen.dt, r_r, r_a, r_s, r_p)
        got = geometric_probabilities(scen, 0.12, gamma, default)
        np.testing.assert_array_equal(got, pt * [0.5, 1.0, 0.0, 1.0])
        assert got.dtype == np.float64


# --- transitions: dtypes, precision, the empty zone, Table 1 rows --------------------------------


def test_counts_are_int64_and_summed_over_runs():
    """Counts are integer neighbour-steps, added up over the runs of ``poses``."""
    both = np.concatenate([two_robots(HAND), two_robots(OTHER)])
    counts, occupancy = transition_counts(both, 1, D, EPS, k_start=0)
    assert counts.dtype == occupancy.dtype == np.int64
    hand, other = (transition_counts(two_robots(x), 1, D, EPS, 0) for x in (HAND, OTHER))
    np.testing.assert_array_equal(counts, hand[0] + other[0])
    np.testing.assert_array_equal(occupancy, hand[1] + other[1])


def test_float32_poses_are_measured_in_double_precision():
    """Trajectory tables store float32 positions; distances are taken in float64, so a
    neighbour at hypot(0.75, 1e-4) = 0.750000007 m is beyond D + eps = 0.75 m (zone A), which a
    float32 hypot would round onto the boundary (zone F)."""
    poses = np.zeros((1, 2, 2, 3), dtype=np.float32)
    poses[0, :, 1, 0] = 0.75
    poses[0, :, 1, 1] = [0.0, 1e-4]
    counts, _ = transition_counts(poses, 1, D, EPS, k_start=0)
    np.testing.assert_array_equal(counts, [[0, 0, 0], [0, 0, 2], [0, 0, 0]])  # F -> A


def test_float32_poses_give_the_float64_mean_speed():
    """mean_speed computes in float64 whatever the dtype of the stored poses."""
    rng = np.random.default_rng(4)
    poses = rng.uniform(-1, 1, size=(2, 6, 3, 3)).astype(np.float32)
    assert mean_speed(poses, 0.05, 1) == mean_speed(poses.astype(np.float64), 0.05, 1)


def test_mean_speed_of_robots_with_different_speeds_after_k_start():
    """Robot 0 moves 0.01 m per step along x, robot 1 (0.03, 0.04) m per step (0.05 m), with
    T = 0.1 s: 0.1 and 0.5 m/s, mean 0.3 m/s; the two steps before k_start = 2 are at rest."""
    poses = np.zeros((1, 7, 2, 3))
    moving = np.arange(5)  # steps 2..6
    poses[0, :, 1, 0] = 1.0
    poses[0, 2:, 0, 0] = 0.01 * moving
    poses[0, 2:, 1, 0] += 0.03 * moving
    poses[0, 2:, 1, 1] = 0.04 * moving
    poses[0, :, :, 2] = 1.0  # headings play no part in the speed
    assert mean_speed(poses, 0.1, 2) == pytest.approx(0.3)
    assert mean_speed(poses, 0.1, 0) == pytest.approx(0.3 * 4 / 6)  # two resting steps in
    assert fit_transitions(poses, 2, D, EPS, R_S, 2, 0.1)["speed"].tolist() == pytest.approx(
        [0.3] * 9
    )


@pytest.mark.parametrize(
    "counts, expected",
    [
        # zone F never visited: its row is NaN, the others are normalised
        ([[0, 2, 0], [0, 0, 0], [2, 2, 4]], [[0, 1, 0], [np.nan] * 3, [0.25, 0.25, 0.5]]),
        # a single neighbour-step leaving zone R: p_R-F = 1
        ([[0, 1, 0], [1, 1, 2], [0, 0, 0]], [[0, 1, 0], [0.25, 0.25, 0.5], [np.nan] * 3]),
        # weighted (fractional) counts with row sums below 1
        ([[0.25, 0.25, 0.0], [0.1, 0.3, 0.0], [0.0, 0.5, 0.5]],
         [[0.5, 0.5, 0], [0.25, 0.75, 0], [0, 0.5, 0.5]]),
    ],
)  # fmt: skip
def test_probabilities_by_hand(counts, expected):
    """p_X-Y = counts[X, Y] / sum_Y counts[X, Y], NaN for a zone never visited."""
    p = probabilities(np.array(counts))
    assert p.dtype == np.float64
    np.testing.assert_allclose(p, expected, rtol=1e-15)


def test_probabilities_of_float32_counts_are_float64():
    """p is a float64 column of the transitions table, whatever the dtype of the counts."""
    counts = np.array([[1, 2, 0], [0, 3, 3], [1, 1, 1]], dtype=np.float32)
    p = probabilities(counts)
    assert p.dtype == np.float64
    assert p[0, 0] == 1 / 3 and p[2, 1] == 1 / 3


def test_fit_transitions_columns_and_default_trajectory():
    """Columns of the transitions table in schema order; the default trajectory is ``eight``."""
    df = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05)
    assert list(df.columns) == [
        "traj", "n", "n_ngb", "source", "target", "count", "total", "p", "occupancy", "speed",
    ]  # fmt: skip
    assert set(df["traj"]) == {"eight"} and set(df["n"]) == {2}
    assert list(zip(df["source"], df["target"], strict=True)) == [
        (a, b) for a in "RFA" for b in "RFA"
    ]
    assert df["count"].tolist() == [0, 2, 0, 0, 2, 4, 2, 2, 4]
    assert df["total"].tolist() == [2, 2, 2, 6, 6, 6, 8, 8, 8]
    assert df["n_ngb"].tolist() == [1] * 9
    assert df["occupancy"].tolist() == [2 / 16] * 3 + [6 / 16] * 3 + [8 / 16] * 3


@pytest.mark.parametrize("static_first", [True, False])
def test_population_occupancy_is_per_zone_of_the_trajectory_asked_for(static_first):
    """(N_R, N_F, N_A) in zone order, from the rows of the trajectory asked for only."""
    table = both_trajectories(static_first)
    np.testing.assert_array_equal(
        population_occupancy(table, 2, "static"), [2 / 16, 6 / 16, 8 / 16]
    )
    eight = table[table["traj"] == "eight"].drop_duplicates("source").set_index("source")
    np.testing.assert_array_equal(
        population_occupancy(table, 2), eight.loc[["R", "F", "A"], "occupancy"].to_numpy()
    )


def test_recorded_probabilities_message_lists_the_table():
    """A missing (N, trajectory) names what the table holds, N as an integer."""
    table = both_trajectories(True)
    msg = (
        "no recorded transition probabilities for N = 5, eight; "
        "table has [('eight', 2), ('static', 2)]"
    )
    with pytest.raises(ValueError, match=f"^{re.escape(msg)}$"):
        recorded_probabilities(table, 5)


def test_recorded_probabilities_are_float64_from_whole_number_p():
    """A Table 1 whose p are all 0 or 1 (stored as integers) still yields float64 p."""
    table = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05)
    table["p"] = table["p"].fillna(0).round().astype(int)
    got = recorded_probabilities(table, 2)
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, [1.0, 0.0, 1.0, 0.0])


def test_table1_rows_and_default_trajectory():
    """Table 1 of the main trajectory by default: p rows, count rows "count/total", the R-A and
    A-R count (transitions that skip zone F) and the mean speed V."""
    table = both_trajectories(True)
    t1 = table1(table)
    assert t1.columns.tolist() == ["N=2"]
    assert t1.index.tolist() == [
        "p_R-F", "p_F-R", "p_F-A", "p_A-F",
        "count_R-F", "count_F-R", "count_F-A", "count_A-F",
        "count_R-A+A-R", "V [m/s]", "N_ngb",
        "N_R uM-A", "N_R chains", "N_F uM-A", "N_F chains", "N_A uM-A", "N_A chains",
    ]  # fmt: skip
    assert t1.loc["p_F-A", "N=2"] == 0.25  # the eight (OTHER) run
    static = table1(table, "static")["N=2"]
    assert static["count_R-F"] == "2/2" and static["count_F-A"] == "4/6"
    assert static["count_R-A+A-R"] == 2  # HAND ends with A (1.0) -> R (0.4)
    assert static["V [m/s]"] == mean_speed(two_robots(HAND), 0.05, 0)
    # the population's mean counts are those of the trajectory asked for: HAND's 2, 6, 8 of 16
    occupancy = [static[f"N_{z} uM-A"] for z in "RFA"]
    assert occupancy == [2 / 16, 6 / 16, 8 / 16]
    assert occupancy != [table1(table)["N=2"][f"N_{z} uM-A"] for z in "RFA"]


def test_population_occupancy_is_float64_from_whole_number_counts():
    """A Table 1 whose mean counts are whole numbers stored as integers still yields float64."""
    table = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05)
    table["occupancy"] = [1, 1, 1, 0, 0, 0, 0, 0, 0]
    got = population_occupancy(table, 2)
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, [1.0, 0.0, 0.0])
