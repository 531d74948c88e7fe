"""uM-A (Section 3): kinematics, cohesion, seeding, kin vs nokin."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.sparse.csgraph import connected_components

from flockpipe.io import read_table, traj_array, write_table
from flockpipe.models import absolute
from flockpipe.rng import kernel_states
from flockpipe.scenario import initial_poses, reference_state


@pytest.fixture(scope="module")
def flock10(scenario):
    return absolute.simulate(scenario, 10, 2, seed=11)


def test_single_robot_straight_covers_v_t(scenario):
    # a lone robot with a pure migration target straight ahead drives straight at K_u k_mig |v|
    # (velocity-only migration, k_nav = 0)
    scenario = scenario.with_(k_nav=0.0)
    scen = scenario.with_(kind="static", n_steps=200)
    pose0 = np.array([[[0.5, -0.2, 0.7]]])
    _, _, poses = absolute.run_arrays(scen, pose0, kernel_states(1, "t", n_runs=1), ks=[])
    assert np.allclose(poses[0, :, 0, :], pose0[0, 0])  # no neighbour, no migration: at rest
    # drive it with a constant body-frame target through the same kernel: the eight at t = 0
    scen = scenario.with_(n_steps=1, amplitude=2.0)
    vref = scen.trajectory.velocity(np.array([0.0]))[0]
    heading = math.atan2(vref[1], vref[0])
    pose0 = np.array([[[0.0, 0.0, heading]]])
    _, _, poses = absolute.run_arrays(scen, pose0, kernel_states(1, "t", n_runs=1), ks=[])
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
    """Kin and nokin from IDENTICAL start poses and noise states: same start, different paths.

    Catches a kernel (``run_arrays`` / ``_run``) that ignores ``kinematics`` and always moves the
    robots with differential drive (or always holonomically): both runs would then be
    bit-identical. ``simulate`` keys each mode's placement by its model name, so comparing two
    ``simulate`` calls would differ by their starts alone and could not catch it.
    """
    scen = scenario.with_(n_steps=200)
    poses0 = initial_poses(3, "eight", 8, 2, scen.robot.diameter)
    states = kernel_states(3, "mma", 8, "eight", n_runs=2)
    _, _, kin = absolute.run_arrays(scen, poses0, states, ks=[3])
    _, _, hol = absolute.run_arrays(scen, poses0, states, kinematics=False, ks=[3])
    np.testing.assert_array_equal(kin[:, 0], poses0)
    np.testing.assert_array_equal(hol[:, 0], poses0)
    for run in range(2):
        gap = np.linalg.norm(kin[run, 1:, :, :2] - hol[run, 1:, :, :2], axis=-1)
        assert gap[-1].max() > 0.05, "kin and nokin end where the other does"
        assert (gap[0] > 0).any(), "kin and nokin take the same first step"


def test_simulate_without_kinematics_moves_a_lone_robot_holonomically(scenario):
    """``simulate(kinematics=False)``: a lone robot moves by exactly g K_u k_mig v_ref(kT) T
    (velocity-only migration, k_nav = 0).

    Catches ``absolute.simulate`` passing kinematics=True to the kernel whatever it is asked
    (planted bug). With no neighbour the target is X = k_mig v_ref; a holonomic robot moves along
    it at once, whatever its random start heading, and faces that way (|K_u X| < v_max on the
    eight); a differential-drive robot drives along its own start heading and has to turn first.
    Hand-computed from the reference velocity; positions are float32 in the trajectory table.
    """
    scen = scenario.with_(n_steps=40, motor_gain=0.8, k_nav=0.0)
    c = scen.controller
    hol = absolute.simulate(scen, 1, 2, seed=7, kinematics=False)
    kin = absolute.simulate(scen, 1, 2, seed=7, kinematics=True)
    assert kin.metadata["model"] == "mma" and hol.metadata["model"] == "mma-nokin"
    vref = scen.trajectory.velocity(np.arange(scen.n_steps) * scen.dt)
    assert (c.k_u * c.k_mig * np.hypot(*vref.T)).max() < scen.robot.max_wheel_speed
    want = scen.motor_gain * c.k_u * c.k_mig * vref * scen.dt  # (S, 2) per-step displacement
    poses = traj_array(hol.traj)[:, :, 0]  # (R, S + 1, 3)
    moved = np.diff(poses[:, :, :2], axis=1)
    np.testing.assert_allclose(moved, np.broadcast_to(want, moved.shape), rtol=0, atol=5e-7)
    heading = np.arctan2(want[:, 1], want[:, 0])
    np.testing.assert_allclose(poses[:, 1:, 2], np.broadcast_to(heading, (2, 40)), atol=1e-6)
    kin_moved = np.diff(traj_array(kin.traj)[:, :, 0, :2], axis=1)
    for run in range(2):
        assert np.abs(kin_moved[run, 0] - want[0]).max() > 1e-4  # not holonomic


@pytest.mark.parametrize("kinematics", [True, False])
def test_simulated_flock_moves_the_way_its_mode_says(scenario, kinematics):
    """Every step of a flock from ``simulate``: the chord of a differential-drive robot lies
    on the line of its mid heading (theta + dtheta / 2, a circular arc; forwards or backwards),
    a holonomic robot's along its new heading (it faces where it went).

    Catches ``absolute.simulate`` (or the kernel) moving the flock in the other mode than the
    one asked for (planted bug: simulate always passes kinematics=True): the mid heading and
    the new one differ by half a turn, up to 0.15 rad a period here.
    """
    scen = scenario.with_(n_steps=100)
    res = absolute.simulate(scen, 8, 1, seed=3, kinematics=kinematics)
    poses = traj_array(res.traj)[0]  # (S + 1, N, 3), float32 values
    d = np.diff(poses[:, :, :2], axis=0)
    chord = np.arctan2(d[..., 1], d[..., 0])
    moving = np.hypot(d[..., 0], d[..., 1]) > 1e-3  # float32 rounding: 2e-4 rad at most there
    th0, th1 = poses[:-1, :, 2], poses[1:, :, 2]
    dth = np.angle(np.exp(1j * (th1 - th0)))

    def off(a, line=False):
        e = np.abs(np.angle(np.exp(1j * (chord - a))))[moving]
        return np.minimum(e, np.pi - e) if line else e

    assert moving.sum() > 100
    if kinematics:
        assert off(th0 + dth / 2, line=True).max() < 1e-3
        assert off(th1, line=True).max() > 0.02
    else:
        assert off(th1).max() < 1e-3
        assert off(th0 + dth / 2, line=True).max() > 0.02


def test_motor_gain_scales_displacement(scenario):
    scen = scenario.with_(n_steps=1)
    vref = scen.trajectory.velocity(np.array([0.0]))[0]
    pose0 = np.array([[[0.0, 0.0, math.atan2(vref[1], vref[0])]]])
    states = kernel_states(1, "t", n_runs=1)
    _, _, full = absolute.run_arrays(scen, pose0, states, ks=[])
    _, _, half = absolute.run_arrays(scen.with_(motor_gain=0.5), pose0, states, ks=[])
    assert np.hypot(*half[0, 1, 0, :2]) == pytest.approx(0.5 * np.hypot(*full[0, 1, 0, :2]))


@pytest.mark.parametrize("kinematics", [True, False])
def test_block_size_does_not_change_the_numbers(scenario, kinematics):
    """Blocks of 1 reading (robot by robot), 7, the default and the whole flock: same numbers."""
    scen = scenario.with_(n_steps=60, bearing_noise=0.4)
    poses0 = np.random.default_rng(2).uniform(-1.0, 1.0, size=(2, 30, 3))
    states = kernel_states(4, "blocks", n_runs=2)
    runs = [
        absolute.run_arrays(scen, poses0, states, kinematics=kinematics, ks=[1, 3], block=b)
        for b in (1, 7, absolute.READING_BLOCK, 10**6)
    ]
    for other in runs[1:]:
        for a, b in zip(runs[0], other, strict=True):
            np.testing.assert_array_equal(a, b)


def test_one_step_is_the_robot_by_robot_sensor_and_controller(scenario):
    """One step of the block kernel against the sensor, flocking term, controller and arc of
    each robot in turn, with a bearing noise large enough that some readings take libm."""
    from flockpipe.control import body_target, flocking_term, migration_vector, wheel_speeds
    from flockpipe.kinematics import diff_drive_arc
    from flockpipe.rng import normal_pair
    from flockpipe.sensing import noisy_offset
    from flockpipe.trig import SMALL_ANGLE

    scen = scenario.with_(n_steps=1, bearing_noise=0.4, k_nav=0.3)
    c, r, se = scen.controller, scen.robot, scen.sensing
    pose0 = np.random.default_rng(8).uniform(-1.2, 1.2, size=(12, 3))
    state = kernel_states(2, "one-step", n_runs=1)
    _, _, poses = absolute.run_arrays(scen, pose0[None], state, ks=[3])
    s = state[0].copy()
    ref = reference_state(0.0, scen.trajectory.code, scen.trajectory.amplitude, 120.0)
    big = 0
    for i in range(12):
        fx = fy = 0.0
        m = 0
        for j in range(12):
            dx, dy = pose0[j, 0] - pose0[i, 0], pose0[j, 1] - pose0[i, 1]
            if j == i or dx * dx + dy * dy > se.range**2:
                continue
            probe = s.copy()  # the bearing error this reading will draw: its second normal
            big += abs(se.bearing_noise * normal_pair(probe)[1]) > SMALL_ANGLE
            rx, ry = noisy_offset(dx, dy, se.range_noise, se.bearing_noise, s)
            tx, ty = flocking_term(rx, ry, math.sqrt(rx * rx + ry * ry), c.D, c.z_min)
            fx, fy, m = fx + tx, fy + ty, m + 1
        fx, fy = (fx / m, fy / m) if m else (0.0, 0.0)
        th = pose0[i, 2]
        mx, my = migration_vector(pose0[i, 0], pose0[i, 1], ref, c.k_mig, c.k_nav)
        xx, xy = body_target(fx, fy, math.cos(th), math.sin(th), mx, my)
        vl, vr = wheel_speeds(xx, xy, c.k_u, c.k_w, r.axle_length, r.max_wheel_speed)
        g = scen.motor_gain
        expected = diff_drive_arc(
            pose0[i, 0],
            pose0[i, 1],
            th,
            math.cos(th),
            math.sin(th),
            g * vl,
            g * vr,
            r.axle_length,
            scen.dt,
        )[:3]
        assert tuple(poses[0, 1, i]) == expected
    assert big > 0  # the libm path of the rotation was taken


@pytest.mark.parametrize("heading", [0.7, 2.0, 3.6, 4.0, 5.5, -2.5])
def test_lone_robot_without_target_rests_whatever_its_heading(scenario, heading):
    # no neighbour and a static reference: F + M = 0, whose body-frame rotation has signed
    # zeros; atan2(+0, -0) = pi once made a robot heading into the third quadrant spin
    # (velocity-only migration: with k_nav > 0 the static reference would pull it home)
    scen = scenario.with_(kind="static", n_steps=50, k_nav=0.0)
    pose0 = np.array([[[0.5, -0.2, heading]]])
    _, _, poses = absolute.run_arrays(scen, pose0, kernel_states(1, "t", n_runs=1), ks=[])
    np.testing.assert_array_equal(poses[0, :, 0, :], np.broadcast_to(pose0[0, 0], (51, 3)))


@pytest.mark.parametrize("kinematics", [True, False])
def test_move_block_moves_every_robot_as_robot_move(scenario, kinematics):
    """The vectorised passes of move_block (bearings, then wheel speeds and arcs with Taylor
    cosines, then the sharp turns redone) move each robot exactly as _robot_move does, for
    targets from gentle to turn-in-place; a stiff heading gain makes some turns exceed
    SMALL_ANGLE (with the paper's gains a period's turn stays below 0.32 rad)."""
    from flockpipe.trig import SMALL_ANGLE

    scenario = scenario.with_(k_w=8.0, k_nav=0.3)
    rng = np.random.default_rng(4)
    n, m = 64, 5
    seg = np.arange(0, (n + 1) * m, m, dtype=np.int64)
    seg[10:] -= m  # robot 9 sees nobody
    scale = np.repeat(np.geomspace(1e-3, 3.0, n), m)[: seg[-1]]
    tx, ty = rng.normal(0.0, 1.0, (2, seg[-1])) * scale
    x, y = rng.uniform(-2.0, 2.0, (2, n))
    th = rng.uniform(-math.pi, math.pi, n)
    cth, sth = np.cos(th), np.sin(th)
    prm = absolute.kernel_params(scenario)
    ref = (0.03, -0.02, 0.4, -0.3)
    out = absolute.Flock(*(np.empty(n) for _ in range(5)))
    ctl = absolute._move_work(n)
    buf = absolute._readings(int(seg[-1]), n)
    buf.seg[:], buf.tx[:], buf.ty[:] = seg, tx, ty
    flock = absolute.Flock(x, y, th, cth, sth)
    absolute.move_block(0, n, buf, ctl, flock, kinematics, ref, prm, out)
    fxs, fys, dths = ctl.fx, ctl.fy, ctl.dth
    for i in range(n):
        want = absolute._robot_move.py_func(
            x[i], y[i], th[i], cth[i], sth[i], fxs[i], fys[i], kinematics, ref, prm
        )
        assert tuple(o[i] for o in out) == want
    if kinematics:
        assert (np.abs(dths) > SMALL_ANGLE).any() and (np.abs(dths) <= SMALL_ANGLE).any()
