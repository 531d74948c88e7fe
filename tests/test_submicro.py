"""sub-uM (MuJoCo ground truth): motors, contacts, board sensor, flocking, seeding, both modes."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.sparse.csgraph import connected_components

from flockpipe.io import traj_array
from flockpipe.models import submicro
from flockpipe.rng import kernel_states
from flockpipe.scenario import initial_poses
from flockpipe.sensing import board_readings, board_state, reading_errors


def _steady(poses, first, last, dt):
    """Mean speed and yaw rate between two control periods of an open-loop run."""
    span = (last - first) * dt
    speed = np.hypot(*(poses[last, :2] - poses[first, :2])) / span
    yaw = np.unwrap(poses[:, 2])
    return speed, (yaw[last] - yaw[first]) / span


@pytest.mark.parametrize("mode", ["full", "kin"])
def test_straight_command_reaches_speed_and_drives_straight(scenario, mode):
    cmd = np.tile([0.3, 0.3], (60, 1))
    poses = submicro.open_loop(scenario, cmd, pose0=(0.2, -0.1, 0.4), mode=mode)
    speed, yaw_rate = _steady(poses, 30, 60, scenario.dt)
    assert speed == pytest.approx(0.3, rel=0.05)
    heading = math.atan2(*(poses[-1, 1::-1] - poses[0, 1::-1]))
    assert heading == pytest.approx(0.4, abs=0.01)
    assert abs(yaw_rate) < 1e-3 and abs(poses[-1, 2] - 0.4) < 0.01


@pytest.mark.parametrize("mode", ["full", "kin"])
def test_turn_command_yaw_rate_is_kinematic(scenario, mode):
    vl, vr = 0.1, 0.3
    poses = submicro.open_loop(scenario, np.tile([vl, vr], (60, 1)), mode=mode)
    _, yaw_rate = _steady(poses, 30, 60, scenario.dt)
    assert yaw_rate == pytest.approx((vr - vl) / scenario.robot.axle_length, rel=0.10)


def test_wheel_acceleration_is_limited(scenario):
    # from rest, one period at 130.45 rad/s^2 reaches at most a r T: the ramp, not the command
    poses = submicro.open_loop(scenario, np.tile([0.81, 0.81], (1, 1)), mode="kin")
    a = scenario.robot.max_wheel_acceleration * scenario.robot.wheel_radius
    assert np.hypot(*poses[1, :2]) <= 0.5 * a * scenario.dt**2 * 1.2


def test_mjcf_has_two_actuated_wheels_per_robot(scenario):
    import mujoco

    poses = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 1.0], [0.0, 0.5, 2.0]])
    model = mujoco.MjModel.from_xml_string(submicro.mjcf(scenario.robot, poses, submicro.Physics()))
    assert model.nu == 6 and model.nv == 3 * 8
    assert model.opt.timestep == pytest.approx(submicro.Physics().timestep)


def test_robots_collide_without_interpenetrating(scenario):
    # D below the diameter: every pair attracts, the flock packs into contact
    scen = scenario.with_(kind="static", n_steps=300, D=0.1)
    res = submicro.simulate(scen, 20, 1, seed=4, ks=[3])
    poses = traj_array(res.traj)[0]
    xy = poses[:, :, :2]
    d = np.linalg.norm(xy[:, :, None] - xy[:, None], axis=-1)
    d[:, np.arange(20), np.arange(20)] = np.inf
    closest = d.min(axis=(1, 2))
    assert closest.min() > scen.robot.diameter - 0.005
    assert closest[-1] < scen.robot.diameter + 0.01  # they did touch
    assert res.metrics.notna().all().all() and res.traj.notna().all().all()


@pytest.fixture(scope="module")
def flock10(scenario):
    return submicro.simulate(scenario.with_(n_steps=800), 10, 1, seed=11)


def test_flock_of_ten_stays_one_group(flock10):
    poses = traj_array(flock10.traj)
    for step in range(400, poses.shape[1], 100):
        xy = poses[0, step, :, :2]
        d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
        assert connected_components(d <= 1.5)[0] == 1
    assert flock10.metrics.notna().all().all()
    assert flock10.log.notna().all().all()


def test_same_seed_same_result_any_processes(scenario):
    scen = scenario.with_(n_steps=60)
    a = submicro.simulate(scen, 5, 2, seed=5)
    b = submicro.simulate(scen, 5, 2, seed=5, processes=2)
    c = submicro.simulate(scen, 5, 2, seed=6)
    pd.testing.assert_frame_equal(a.traj, b.traj, check_exact=True)
    pd.testing.assert_frame_equal(a.log, b.log, check_exact=True)
    assert not np.array_equal(a.traj[["x", "y"]].to_numpy(), c.traj[["x", "y"]].to_numpy())


def test_native_stepping_gives_the_python_loop_numbers(scenario):
    """The jitted loop calling MuJoCo's C mj_step and the Python loop over mujoco.mj_step."""
    assert submicro.native_runner() is not None, "MuJoCo's shared library was not found"
    scen = scenario.with_(n_steps=80)
    a = submicro.simulate(scen, 6, 1, seed=9)
    b = submicro.simulate(scen, 6, 1, seed=9, native_step=False)
    pd.testing.assert_frame_equal(a.traj, b.traj, check_exact=True)
    pd.testing.assert_frame_equal(a.metrics, b.metrics, check_exact=True)
    pd.testing.assert_frame_equal(a.log, b.log, check_exact=True)


def _job_poses(scen, mode, pose0, state):
    """Trajectory (S + 1, N, 3) of one sub-uM run of ``mode`` from given start poses and state."""
    ks = np.array([3], dtype=np.int64)
    job = submicro._Job(mode, scen, pose0, state, ks, True, submicro.Physics())
    return submicro._run_one(job)[2]


def test_kin_mode_differs_from_full_but_shares_the_start(scenario):
    """Full (MuJoCo) and kin modes from IDENTICAL start poses and noise state: the same start,
    then different paths (motors, contacts and slip against ideal arcs).

    Catches a run that ignores ``mode`` (kin running MuJoCo, or full the arc integration): both
    trajectories would then be the same. ``simulate`` keys each mode's placement by its model
    name, so two ``simulate`` calls start apart and differ whatever the modes do.
    """
    scen = scenario.with_(n_steps=100)
    pose0 = initial_poses(3, "eight", 6, 1, scen.robot.diameter)[0]
    state = kernel_states(3, "submicro", 6, "eight", n_runs=1)[0]
    full = _job_poses(scen, "full", pose0, state)
    kin = _job_poses(scen, "kin", pose0, state)
    np.testing.assert_array_equal(kin[0], pose0)
    # MuJoCo's start is the MJCF's (positions to 9 digits, heading through a quaternion)
    np.testing.assert_allclose(full[0, :, :2], pose0[:, :2], rtol=0, atol=1e-8)
    dth = np.angle(np.exp(1j * (full[0, :, 2] - pose0[:, 2])))
    assert np.abs(dth).max() < 1e-9
    assert np.isfinite(full).all() and np.isfinite(kin).all()
    gap = np.linalg.norm(full[1:, :, :2] - kin[1:, :, :2], axis=-1)
    assert gap[-1].max() > 0.05, "full and kin end where the other does"


@pytest.mark.parametrize("mode", ["full", "kin"])
def test_simulate_runs_the_mode_it_is_asked_for(scenario, mode):
    """``simulate(mode=...)`` is the run of that mode from the common placement and the mode's
    own noise stream.

    Catches ``simulate`` handing every run to one mode (or keying both modes' noise alike): its
    trajectory must equal a run of ``mode`` from the common start and the stream of that mode's
    model name, and differ from the other mode's run from the same start.
    """
    scen = scenario.with_(n_steps=40)
    res = submicro.simulate(scen, 5, 1, seed=2, mode=mode)
    model = submicro.MODES[mode]
    assert res.metadata["model"] == model
    pose0 = initial_poses(2, "eight", 5, 1, scen.robot.diameter)[0]
    state = kernel_states(2, model, 5, "eight", n_runs=1)[0]
    mine = _job_poses(scen, mode, pose0, state)
    other = _job_poses(scen, "kin" if mode == "full" else "full", pose0, state)
    got = traj_array(res.traj)[0]
    np.testing.assert_array_equal(got, mine.astype(np.float32))  # the table holds float32
    assert np.abs(got - other.astype(np.float32)).max() > 1e-4


def _board(n, p_loss, max_missed=3):
    x = np.linspace(0.0, 0.3 * (n - 1), n)
    y = np.zeros(n)
    th = np.zeros(n)
    held_x, held_y, missed = board_state(n)
    return x, y, th, held_x, held_y, missed


def test_board_noise_is_range_proportional():
    x, y, th, hx, hy, ms = _board(2, 0.0)
    x[1] = 1.2
    state = kernel_states(1, "board", n_runs=1)[0]
    rx, ry, idx = np.empty(2), np.empty(2), np.empty(2, dtype=np.int64)
    acc = np.zeros(5)
    for _ in range(20000):
        n = board_readings(
            x, y, th, 0, 2.25, 0.08, 0.1, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx
        )
        assert n == 1 and idx[0] == 1
        reading_errors(x, y, th, 0, rx, ry, idx, n, acc)
    assert math.sqrt(acc[2] / acc[0]) == pytest.approx(0.08, rel=0.05)
    assert math.sqrt(acc[4] / acc[0]) == pytest.approx(0.1, rel=0.05)
    assert abs(acc[1] / acc[0]) < 0.005


def test_board_holds_last_reading_then_drops_it():
    x, y, th, hx, hy, ms = _board(3, 0.0)
    state = kernel_states(2, "board", n_runs=1)[0]
    rx, ry, idx = np.empty(3), np.empty(3), np.empty(3, dtype=np.int64)
    args = (2.25, 0.0, 0.0)
    assert board_readings(x, y, th, 0, *args, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 2
    assert rx[:2] == pytest.approx([0.3, 0.6])
    x[1:] += 0.05  # they move, but every message is lost now
    for _ in range(2):  # two missed periods: the old readings are used
        n = board_readings(x, y, th, 0, *args, 1.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx)
        assert n == 2 and rx[:2] == pytest.approx([0.3, 0.6])
    assert board_readings(x, y, th, 0, *args, 1.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 0
    # out of range counts as missed too; a never-heard neighbour is not seen
    assert board_readings(x, y, th, 0, *args, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 2
    x[2] = 5.0
    assert board_readings(x, y, th, 0, *args, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 2
    assert board_readings(x, y, th, 0, *args, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 2
    assert board_readings(x, y, th, 0, *args, 0.0, 3, hx[0], hy[0], ms[0], state, rx, ry, idx) == 1
    assert board_readings(x, y, th, 1, *args, 1.0, 3, hx[1], hy[1], ms[1], state, rx, ry, idx) == 0


def test_board_loss_rate():
    x, y, th, hx, hy, ms = _board(2, 0.3)
    state = kernel_states(3, "board", n_runs=1)[0]
    rx, ry, idx = np.empty(2), np.empty(2), np.empty(2, dtype=np.int64)
    fresh = 0
    for _ in range(10000):
        board_readings(x, y, th, 0, 2.25, 0.0, 0.0, 0.3, 3, hx[0], hy[0], ms[0], state, rx, ry, idx)
        fresh += ms[0, 1] == 0
    assert fresh / 10000 == pytest.approx(0.7, abs=0.02)


def test_timestep_must_divide_control_period(scenario):
    with pytest.raises(ValueError, match="multiple"):
        submicro.simulate(scenario.with_(n_steps=2), 4, 1, 0, physics_timestep=0.003)
