"""Numerical edge cases: each has a defined result or a clear error.

- N = 1: no neighbour, so no k satisfies 1 <= k <= N - 1: the metrics table is empty, the robot
  moves by migration alone; asking for a metric of one robot is an error naming k.
- N = 2: k = 1 is the only metric; hand-computed equilibrium and approach.
- Robots on top of each other (z = 0): no bearing, so that neighbour adds nothing to F but is
  counted in N_seen; M_c = -D, M_d = 0; everything stays finite.
- A neighbour exactly at the sensing range R_w is sensed (z <= R_w), one ulp farther is not;
  a distance exactly D +- eps is inside the ideal range of M_d (closed interval).
- A flock that breaks apart (groups beyond R_w of each other): M_c, M_d stay defined and finite,
  ``flock_split`` flags the run and ``summary_over_runs`` counts the flagged runs.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from flockpipe.control import action, flocking_vector
from flockpipe.metrics import (
    flock_split,
    metrics_of_positions,
    sensing_components,
    summary_over_runs,
    time_mean,
)
from flockpipe.models.absolute import run_arrays, simulate
from flockpipe.models.base import metrics_frame
from flockpipe.rng import kernel_states
from flockpipe.sensing import noisy_offset
from flockpipe.trajectories import traj_frame

# exact readings and the velocity-only migration (k_nav = 0): hand-computable steps, in which a
# static reference does not pull the robots towards the origin
QUIET = {"range_noise": 0.0, "bearing_noise": 0.0, "k_nav": 0.0}


def scen(scenario, steps=5, kind="static", **changes):
    return scenario.with_(n_steps=steps, kind=kind, **{**QUIET, **changes})


def run(scenario, poses, ks=(1,), kinematics=True):
    """run_arrays for hand-placed poses (one run); returns mc, md (S+1, K) and poses (S+1, N, 3)."""
    poses0 = np.asarray(poses, dtype=float)[None]
    states = kernel_states(0, "edge", poses0.shape[1], "static", n_runs=1)
    mc, md, traj = run_arrays(scenario, poses0, states, kinematics=kinematics, ks=ks)
    return mc[0], md[0], traj[0]


# --- N = 1 ----------------------------------------------------------------------------------------


def test_one_robot_has_no_metric_and_moves_by_migration_only(scenario):
    static = simulate(scen(scenario, 20), 1, 2, 5)
    assert static.metrics.empty and list(static.metrics.columns) == [
        "run",
        "step",
        "t",
        "k",
        "mc",
        "md",
    ]
    xy = static.traj[["x", "y"]].to_numpy().reshape(2, 21, 2)
    assert np.all(xy == xy[:, :1])  # F = 0 and M = 0: it stays where it was placed
    eight = simulate(scen(scenario, 20, kind="eight"), 1, 1, 5)
    moved = eight.traj[["x", "y"]].to_numpy()
    assert np.isfinite(moved).all() and np.ptp(moved[:, 0]) > 0.01  # follows the figure eight


def test_metric_of_one_robot_is_an_error_naming_k():
    with pytest.raises(ValueError, match=r"k <= N - 1 = 0"):
        metrics_of_positions(np.zeros((1, 2)), [1], 0.6, 0.15)


# --- N = 2 ----------------------------------------------------------------------------------------


def test_two_robots_at_D_are_an_equilibrium(scenario):
    D = scenario.controller.D
    mc, md, traj = run(scen(scenario), [[0.0, 0.0, 0.0], [D, 0.0, math.pi]])
    assert np.all(traj == traj[:1])  # u(D) = 0 exactly: no motion
    assert np.all(mc == 0.0) and np.all(md == 1.0)


def test_two_robots_approach_from_afar(scenario):
    D = scenario.controller.D
    mc, md, traj = run(scen(scenario, 40), [[0.0, 0.0, 0.0], [1.2, 0.0, math.pi]])
    gap = np.hypot(*(traj[:, 1, :2] - traj[:, 0, :2]).T)
    assert np.all(np.diff(gap) <= 0) and gap[1] < gap[0]  # attraction: they close in
    assert np.all(gap >= D - 1e-12) and gap[-1] == pytest.approx(D, abs=1e-9)  # settle at D
    assert np.allclose(mc[:, 0], gap - D) and np.all(md[:, 0] == (np.abs(gap - D) <= 0.15))


def test_two_robots_with_k_3_is_an_error_naming_k(scenario):
    with pytest.raises(ValueError, match=r"k <= N - 1 = 1"):
        simulate(scen(scenario, 2), 2, 1, 0, ks=(3,))


# --- robots on top of each other ------------------------------------------------------------------


def test_stacked_neighbour_has_no_bearing_but_is_counted():
    D, z_min = 0.6, 0.14
    fx, fy = flocking_vector(np.array([0.0, 1.0]), np.array([0.0, 0.0]), 2, D, z_min)
    assert fx == pytest.approx(action(1.0, D, z_min) / 2) and fy == 0.0
    assert flocking_vector(np.zeros(1), np.zeros(1), 1, D, z_min) == (0.0, 0.0)
    state = kernel_states(0, "edge", 1, "x", n_runs=1)[0]
    assert noisy_offset(0.0, 0.0, 0.08, 0.1, state) == (0.0, 0.0)


def test_stacked_robots_give_finite_defined_metrics(scenario):
    D = scenario.controller.D
    mc, md, traj = run(
        scen(scenario, 10, **{"range_noise": 0.08, "bearing_noise": 0.1}),
        [[0.3, 0.2, 0.0], [0.3, 0.2, 1.0]],
    )
    assert np.isfinite(traj).all() and np.isfinite(mc).all() and np.isfinite(md).all()
    assert np.all(traj[:, :, :2] == traj[0, 0, :2])  # no bearing to act on: they stay
    assert np.all(mc == -D) and np.all(md == 0.0)
    mc3, md3 = metrics_of_positions(np.array([[0.0, 0.0], [0.0, 0.0], [D, 0.0]]), [1, 2], D, 0.15)
    # by hand: k = 1: z = 0, 0, D; k = 2: mean z = D/2, D/2, D; ideal: 0, 0, 1 and 1/2, 1/2, 1
    assert mc3.tolist() == pytest.approx([-2 * D / 3, -D / 3])
    assert md3.tolist() == pytest.approx([1 / 3, 2 / 3])


# --- neighbours exactly at the sensing range and at the ideal-range bounds ------------------------


def test_neighbour_exactly_at_sensing_range_is_sensed(scenario):
    s = scen(scenario, 1)
    r_w = s.sensing.range
    _, _, at = run(s, [[0.0, 0.0, 0.0], [r_w, 0.0, math.pi]])
    # hand-computed first step: straight ahead at v = K_u u(R_w) (below v_max), for dt
    v = s.controller.k_u * action(r_w, s.controller.D, s.controller.z_min)
    assert v < s.robot.max_wheel_speed
    assert at[1, 0, 0] == pytest.approx(v * s.dt, rel=1e-12) and at[1, 0, 1] == 0.0
    beyond = math.nextafter(r_w, math.inf)
    _, _, out = run(s, [[0.0, 0.0, 0.0], [beyond, 0.0, math.pi]])
    assert np.all(out[1] == out[0])  # one ulp beyond R_w: nobody sensed, nobody moves


def test_ideal_range_is_closed(scenario):
    D, eps = 0.6, 0.15
    for z, inside in [
        (D + eps, 1.0),
        (D - eps, 1.0),
        (math.nextafter(D + eps, 9.0), 0.0),
        (math.nextafter(D - eps, 0.0), 0.0),
    ]:
        mc, md = metrics_of_positions(np.array([[0.0, 0.0], [z, 0.0]]), [1], D, eps)
        assert md[0] == inside and mc[0] == pytest.approx(z - D)


def test_controller_at_z_min_and_below_is_finite():
    D, z_min = 0.6, 0.14
    assert action(z_min, D, z_min) == action(1e-300, D, z_min) == action(z_min / 2, D, z_min)
    assert math.isfinite(action(1e-300, D, z_min)) and action(D, D, z_min) == 0.0


# --- a flock that breaks apart --------------------------------------------------------------------


def _two_groups(D, gap):
    return [[0.0, 0.0, 0.0], [D, 0.0, math.pi], [gap, 0.0, 0.0], [gap + D, 0.0, math.pi]]


def test_components_of_the_sensing_graph():
    parent = np.empty(4, np.int64)
    x = np.array([0.0, 1.5, 3.0, 10.0])
    assert sensing_components(x, np.zeros(4), 1.5**2, parent) == 2  # chain at exactly R_w
    assert sensing_components(x[:1], np.zeros(1), 2.25, parent) == 1
    assert sensing_components(x, np.zeros(4), 0.0, parent) == 4


def test_broken_flock_has_defined_metrics_and_is_flagged(scenario):
    s = scen(scenario, 30)
    D, r_w = s.controller.D, s.sensing.range
    poses0 = np.array([_two_groups(D, 5.0), _two_groups(D, D + 0.7)])  # run 0 split, run 1 not
    states = kernel_states(0, "edge", 4, "static", n_runs=2)
    mc, md, traj = run_arrays(s, poses0, states, ks=(1, 3))
    assert np.isfinite(mc).all() and np.isfinite(md).all()
    # run 0: each pair sits at D (M_*,1 ideal); the third neighbour is the far group's nearest
    assert np.allclose(mc[0, :, 0], 0.0, atol=1e-12) and np.all(md[0, :, 0] == 1.0)
    assert np.all(mc[0, :, 1] > r_w - D)
    split = flock_split(traj_frame(traj), r_w, k_start=10)
    assert split["split"].tolist() == [True, False]
    assert split["components"].tolist() == [2, 1] and split["split_fraction"].tolist() == [1.0, 0.0]
    assert split["components_start"].tolist() == [2, 1]
    per_run = time_mean(metrics_frame(mc, md, [1, 3], s.dt), 10).merge(split, on="run")
    summary = summary_over_runs(per_run)
    assert summary["n_split"].tolist() == [1, 1] and summary["n_runs"].tolist() == [2, 2]
    assert "n_split" not in summary_over_runs(per_run.drop(columns="split")).columns


def test_flock_split_of_random_runs_is_well_formed(scenario):
    res = simulate(scen(scenario, 20, kind="eight"), 6, 3, 1)
    out = flock_split(res.traj, scenario.sensing.range)
    assert list(out.columns) == [
        "run", "components_start", "components", "split_fraction", "split"
    ]  # fmt: skip
    assert out["run"].tolist() == [0, 1, 2] and (out["components"] >= 1).all()
    assert isinstance(out, pd.DataFrame) and out["split_fraction"].between(0, 1).all()


def test_cohesion_table_counts_one_group_runs_per_model_and_n():
    """Hand-made per-run summaries: runs that are one group at the first and at the last step,
    groups at the last step, only the first k of each (model, traj, N) counted."""
    from flockpipe.analysis.stats import COHESION_COLUMNS, cohesion_table

    rows = [
        # model, traj, n, run, k, components_start, components, split_fraction
        ("mma", "eight", 10, 0, 3, 1, 1, 0.0),
        ("mma", "eight", 10, 1, 3, 2, 1, 0.5),
        ("mma", "eight", 10, 2, 3, 1, 3, 0.25),
        ("mma", "eight", 10, 0, 5, 9, 9, 1.0),  # a second k: not counted again
        ("submicro", "eight", 10, 0, 3, 1, 2, 1.0),
    ]
    runs = pd.DataFrame(
        rows, columns=["model", "traj", "n", "run", "k", "components_start", "components",
                       "split_fraction"],
    )  # fmt: skip
    table = cohesion_table(runs)
    assert list(table.columns) == list(COHESION_COLUMNS)
    mma = table.set_index("model").loc["mma"]
    assert (mma["runs"], mma["one_group_start"], mma["one_group"]) == (3, 2, 2)
    assert mma["groups_mean"] == pytest.approx(5 / 3) and mma["groups_max"] == 3
    assert mma["split_fraction_mean"] == pytest.approx(0.25)
    sub = table.set_index("model").loc["submicro"]
    assert (sub["runs"], sub["one_group"], sub["groups_max"]) == (1, 0, 2)
