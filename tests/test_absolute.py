"""uM-A (Section 3): kinematics, cohesion, seeding, kin vs nokin."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.sparse.csgraph import connected_components

from flockpipe.io import read_table, write_table
from flockpipe.models import absolute
from flockpipe.models.base import traj_array
from flockpipe.rng import kernel_states


@pytest.fixture(scope="module")
def flock10(scenario):
    return absolute.simulate(scenario, 10, 2, seed=11)


def test_single_robot_straight_covers_v_t(scenario):
    # a lone robot with a pure migration target straight ahead drives straight at K_u k_mig |v|
    scen = scenario.with_(kind="static", n_steps=200)
    pose0 = np.array([[[0.5, -0.2, 0.7]]])
    _, _, poses = absolute.run_arrays(scen, pose0, kernel_states(1, "t", n_runs=1), True, True, [])
    assert np.allclose(poses[0, :, 0, :], pose0[0, 0])  # no neighbour, no migration: at rest
    # drive it with a constant body-frame target through the same kernel: the eight at t = 0
    scen = scenario.with_(n_steps=1, amplitude=2.0)
    vref = scen.trajectory.velocity(np.array([0.0]))[0]
    heading = math.atan2(vref[1], vref[0])
    pose0 = np.array([[[0.0, 0.0, heading]]])
    _, _, poses = absolute.run_arrays(scen, pose0, kernel_states(1, "t", n_runs=1), True, True, [])
    v = scen.controller.k_u * scen.controller.k_mig * np.hypot(*vref)
    moved = poses[0, 1, 0, :2] - poses[0, 0, 0, :2]
    assert np.hypot(*moved) == pytest.approx(v * scen.dt, rel=1e-9)
    assert math.atan2(moved[1], moved[0]) == pytest.approx(heading)


def test_flock_of_ten_stays_connected_and_spaced(flock10, scenario):
    poses = traj_array(flock10.traj)
    for run in range(poses.shape[0]):
        for step in range(scenario.k_start, poses.shape[1], 100):
            xy = poses[run, step, :, :2]
            d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
            assert connected_components(d <= 1.5)[0] == 1
    m = flock10.metrics
    mean_mc = m[m.step >= scenario.k_start].groupby("run")["mc"].mean()
    assert (mean_mc.abs() < 0.2).all()
    assert m["md"].between(0, 1).all() and m.notna().all().all()


def test_same_seed_bit_identical_parquet(tmp_path, scenario):
    scen = scenario.with_(n_steps=100)
    a = absolute.simulate(scen, 6, 2, seed=5)
    b = absolute.simulate(scen, 6, 2, seed=5)
    c = absolute.simulate(scen, 6, 2, seed=6)
    for name, res in (("a", a), ("b", b)):
        write_table(res.traj, tmp_path / f"{name}.parquet", "traj", **res.metadata)
    ta = read_table(tmp_path / "a.parquet", "traj")
    tb = read_table(tmp_path / "b.parquet", "traj")
    pd.testing.assert_frame_equal(ta, tb, check_exact=True)
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()
    assert not np.array_equal(a.traj[["x", "y"]].to_numpy(), c.traj[["x", "y"]].to_numpy())


def test_runs_independent_of_batch_size(scenario):
    scen = scenario.with_(n_steps=50)
    three = absolute.simulate(scen, 5, 3, seed=9)
    one = absolute.simulate(scen, 5, 1, seed=9)
    first = three.traj[three.traj.run == 0].reset_index(drop=True)
    pd.testing.assert_frame_equal(first, one.traj, check_exact=True)


def test_kinematics_change_the_trajectories(scenario):
    scen = scenario.with_(n_steps=200)
    kin = absolute.simulate(scen, 8, 1, seed=3, kinematics=True)
    hol = absolute.simulate(scen, 8, 1, seed=3, kinematics=False)
    assert kin.metadata["model"] == "mma" and hol.metadata["model"] == "mma-nokin"
    assert not np.allclose(kin.traj[["x", "y"]].to_numpy(), hol.traj[["x", "y"]].to_numpy())


def test_motor_gain_scales_displacement(scenario):
    scen = scenario.with_(n_steps=1)
    vref = scen.trajectory.velocity(np.array([0.0]))[0]
    pose0 = np.array([[[0.0, 0.0, math.atan2(vref[1], vref[0])]]])
    states = kernel_states(1, "t", n_runs=1)
    _, _, full = absolute.run_arrays(scen, pose0, states, True, True, [])
    _, _, half = absolute.run_arrays(scen.with_(motor_gain=0.5), pose0, states, True, True, [])
    assert np.hypot(*half[0, 1, 0, :2]) == pytest.approx(0.5 * np.hypot(*full[0, 1, 0, :2]))
