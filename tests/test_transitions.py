"""Recorded uM-C transition probabilities (Table 1) and the geometry of the zones (eqs. 8-18)."""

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
    probabilities,
    recorded_probabilities,
    table1,
    transition_counts,
    zone_code,
)
from flockpipe.geometry import (
    initial_fractions,
    n_neighbours,
    n_neighbours_max,
    transition_zone_probabilities,
)

D, EPS, R_S = 0.6, 0.15, 1.5


def two_robots(distances):
    """Run of two robots: robot 0 at the origin, robot 1 on the x axis at the given distances."""
    poses = np.zeros((1, len(distances), 2, 3))
    poses[0, :, 1, 0] = distances
    return poses


# R, F, F, A, A, F, out, A, R: transitions R-F, F-F, F-A, A-A, A-F, (F-out), (out-A), A-R
HAND = [0.3, 0.5, 0.6, 0.8, 1.0, 0.7, 2.0, 1.0, 0.4]


def test_hand_built_two_robot_counts():
    counts = transition_counts(two_robots(HAND), D, EPS, R_S, k_start=0)
    # each pair is two neighbour-steps (seen from either robot); leaving/entering R_S not counted
    expected = np.array([[0, 2, 0], [0, 2, 2], [2, 2, 2]])
    np.testing.assert_array_equal(counts, expected)
    p = probabilities(counts)
    assert p[0, 1] == 1.0 and p[1, 0] == 0.0 and p[1, 2] == 0.5
    assert p[2, 1] == pytest.approx(1 / 3)


def test_k_start_drops_early_steps():
    counts = transition_counts(two_robots(HAND), D, EPS, R_S, k_start=2)
    np.testing.assert_array_equal(counts, [[0, 0, 0], [0, 0, 2], [2, 2, 2]])


def test_zone_boundaries():
    r_r, r_a = D - EPS, D + EPS
    assert zone_code(r_r - 1e-9, r_r, r_a, R_S) == 0
    assert zone_code(r_r, r_r, r_a, R_S) == 1
    assert zone_code(r_a, r_r, r_a, R_S) == 1
    assert zone_code(R_S, r_r, r_a, R_S) == 2
    assert zone_code(R_S + 1e-9, r_r, r_a, R_S) == -1


def test_table_rows_and_table1():
    df = fit_transitions(two_robots(HAND), 2, D, EPS, R_S, 0, 0.05, traj="eight")
    assert len(df) == 9 and set(df["traj"]) == {"eight"}
    np.testing.assert_allclose(recorded_probabilities(df, 2), [1.0, 0.0, 0.5, 1 / 3])
    t1 = table1(df)
    assert t1.loc["p_F-A", "N=2"] == 0.5 and t1.loc["count_A-F", "N=2"] == "2/6"
    with pytest.raises(ValueError, match="N = 5"):
        recorded_probabilities(df, 5)


# A second hand-built run, for the other trajectory: F, F, R, F, A, A, F, R, R: transitions F-F,
# F-R, R-F, F-A, A-A, A-F, F-R, R-R, so p_R-F = 1/2, p_F-R = 2/4, p_F-A = 1/4, p_A-F = 1/2
OTHER = [0.7, 0.7, 0.3, 0.5, 0.8, 0.8, 0.5, 0.3, 0.3]
HAND_P = [1.0, 0.0, 0.5, 1 / 3]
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
    assert table1(table, "static").loc["p_F-A", "N=2"] == 0.5
    assert table1(table, "eight").loc["p_F-A", "N=2"] == 0.25


@pytest.mark.parametrize("static_first", [True, False])
def test_recorded_uMC_runs_on_its_scenario_trajectory(static_first):
    """uM-C (recorded) takes the Table 1 column of its scenario's trajectory."""
    from flockpipe.models.canonical import chain_probabilities
    from flockpipe.scenario import Scenario

    table = both_trajectories(static_first)
    for traj, expected in (("static", HAND_P), ("eight", OTHER_P)):
        scen = Scenario().with_(kind=traj)
        got = chain_probabilities(scen, 2, "recorded", transitions=table)
        np.testing.assert_allclose(got, expected)


def test_extract_transitions_script_keeps_each_trajectory(tmp_path):
    """workflow/scripts/extract_transitions.py records each uM-A trajectory file under the
    trajectory that file was simulated on."""
    from flockpipe.io import read_table, write_table
    from flockpipe.models.base import traj_frame

    params = {"controller.D": D, "eps": EPS, "sensing.range": R_S, "sensing.control_period": 0.05}
    paths = []
    for traj, dists in (("static", HAND), ("eight", OTHER)):
        path = tmp_path / f"{traj}.traj.parquet"
        write_table(traj_frame(two_robots(dists)), path, "traj", n=2, traj=traj, params=params)
        paths.append(str(path))
    out = SimpleNamespace(
        table=str(tmp_path / "transitions.parquet"), csv=str(tmp_path / "table1.csv")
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
