"""Behaviours of the models that follow from the paper's equations, checked against numbers
computed by hand: the realised sensor noise of uM-A, the motor coefficient's effect, straight
driving, and a compact flock staying one group in uM-A and sub-uM."""

import math

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.motor import apply_motor_calibration
from flockpipe.metrics import flock_split
from flockpipe.models import absolute, submicro
from flockpipe.rng import kernel_states
from flockpipe.sensing import aggregated_reading, noisy_rotation
from flockpipe.trajectories import traj_frame

# --- realised sensor noise of uM-A -------------------------------------------------------------


def _within_3se(sample, sigma):
    """Sample mean 0 and RMS sigma, each within 3 standard errors of a Gaussian of sigma
    (se of the mean sigma / sqrt(n), of the RMS about sigma / sqrt(2 n))."""
    n = sample.size
    rms = math.sqrt(np.mean(sample**2))
    assert abs(sample.mean()) < 3 * sigma / math.sqrt(n), (sample.mean(), sigma)
    assert abs(rms - sigma) < 3 * sigma / math.sqrt(2 * n), (rms, sigma)


@pytest.mark.parametrize("z", [0.3, 1.2])
def test_aggregated_sensor_noise_has_the_configured_sigmas(scenario, z):
    """The uM-A / uM-R sensor (``aggregated_reading`` -> ``noisy_offset`` -> ``noisy_rotation``)
    reads z' = z (1 + s_r n1) and b' = b + s_b n2: the range error is Gaussian with sigma
    s_r z (multiplicative), the bearing error Gaussian with sigma s_b whatever the range.

    Catches the planted bug "sensing.noisy_rotation range noise doubled" (realised range sigma
    2 s_r z, some 140 standard errors off) and any bias or wrong sigma of either error.
    """
    se = scenario.sensing
    n = 20_000
    b = 0.7
    dx, dy = z * math.cos(b), z * math.sin(b)
    s = kernel_states(12, "aggregated", n_runs=1)[0].copy()
    reads = np.array(
        [aggregated_reading(dx, dy, se.range_noise, se.bearing_noise, s) for _ in range(n)]
    )
    range_err = np.hypot(reads[:, 0], reads[:, 1]) - z
    bearing_err = np.angle(np.exp(1j * (np.arctan2(reads[:, 1], reads[:, 0]) - b)))
    _within_3se(range_err, se.range_noise * z)
    _within_3se(bearing_err, se.bearing_noise)


def test_noisy_rotation_scales_by_one_plus_sigma_n():
    """``noisy_rotation`` by hand: the offset scaled by 1 + s_r n (clamped at 0) and rotated by
    the given cosine and sine. Catches a rescaled range noise (the doubled-noise bug) directly."""
    c, sn = math.cos(0.3), math.sin(0.3)
    rx, ry = noisy_rotation(1.0, 2.0, 1.5, 0.08, c, sn)
    scale = 1.0 + 0.08 * 1.5
    assert rx == pytest.approx(scale * (c * 1.0 - sn * 2.0), rel=1e-15)
    assert ry == pytest.approx(scale * (sn * 1.0 + c * 2.0), rel=1e-15)
    assert noisy_rotation(1.0, 2.0, -20.0, 0.08, c, sn) == (0.0, 0.0)  # 1 - 1.6 clamped at 0


def test_um_a_kernel_realises_the_sensor_sigmas(scenario):
    """The noise uM-A's kernel itself applies (its own, vectorised, reading path), recovered
    from the moves: 10,000 one-step runs of two holonomic robots 1 m apart on the static
    trajectory. Each robot then moves by exactly K_u F T with F = u(z') e' (eq. 2), so
    z' = D (1 - |F|)^(-1/7) and b' = atan2(F) give the reading it used.

    Catches the planted bug "sensing.noisy_rotation range noise doubled" as the model feels it,
    and a kernel passing the wrong sigmas (e.g. range and bearing swapped) to its sensor.
    """
    scen = scenario.with_(kind="static", n_steps=1, motor_gain=1.0, k_nav=0.0)
    c, se = scen.controller, scen.sensing
    runs, z, b = 10_000, 1.0, 0.4
    poses0 = np.zeros((runs, 2, 3))
    poses0[:, 1, :2] = z * math.cos(b), z * math.sin(b)
    states = kernel_states(13, "kernel-noise", n_runs=runs)
    _, _, poses = absolute.run_arrays(scen, poses0, states, kinematics=False, ks=[1])
    force = (poses[:, 1, :, :2] - poses[:, 0, :, :2]) / (c.k_u * scen.dt)  # (R, 2, 2)
    norm = np.hypot(force[..., 0], force[..., 1])
    assert (c.k_u * norm).max() < scen.robot.max_wheel_speed  # not capped: F is exact
    seen = c.D * (1.0 - norm) ** (-1.0 / 7.0)  # u > 0: every reading beyond D here
    true_bearing = np.array([b, b + math.pi])
    bearing = np.arctan2(force[..., 1], force[..., 0])
    _within_3se((seen - z).ravel(), se.range_noise * z)
    _within_3se(np.angle(np.exp(1j * (bearing - true_bearing))).ravel(), se.bearing_noise)


# --- straight driving and the motor coefficient ------------------------------------------------


def _straight(scenario, speed):
    """The scenario with a reference velocity (c, c) constant to 1e-10 over 10 s (an eight of
    huge period), c chosen so that the migration target asks for ``speed``: K_u k_mig |v_ref|.
    Without navigational feedback (k_nav = 0), so the target is the velocity feed-forward only."""
    ctl = scenario.controller
    c = speed / (ctl.k_u * ctl.k_mig * math.sqrt(2.0))
    period = 1e7
    return scenario.with_(
        amplitude=c * period / (2 * math.pi), period=period, n_steps=200, k_nav=0.0
    )


def _table(gain, scenario):
    return pd.DataFrame(
        {
            "parameter": ["motor_gain", "range_noise", "bearing_noise"],
            "value": [gain, scenario.sensing.range_noise, scenario.sensing.bearing_noise],
            "stderr": [0.0] * 3,
            "n_samples": [1] * 3,
        }
    )


@pytest.mark.parametrize("kinematics", [True, False])
@pytest.mark.parametrize("speed", [0.3, 1.2])  # below and above v_max = 0.81
@pytest.mark.parametrize("gain", [1.0, 0.5])
def test_lone_robot_told_to_drive_straight_covers_g_v_t(scenario, kinematics, speed, gain):
    """A lone uM-A robot facing a constant target drives straight and covers g v t after t,
    v = min(K_u k_mig |v_ref|, v_max) the commanded speed and g the motor coefficient of a
    (hand-made) calibration table: eq. d = g v T every period, for 10 s.

    Catches a wrong speed (saturation, K_u, k_mig), a motor gain not applied or applied twice,
    a calibration table's gain not reaching the kernel, and a robot that veers off its line.
    """
    scen = apply_motor_calibration(_straight(scenario, speed), _table(gain, scenario))
    assert scen.motor_gain == gain
    v = min(speed, scen.robot.max_wheel_speed)
    t = scen.n_steps * scen.dt
    pose0 = np.array([[[0.3, -0.2, math.pi / 4 if kinematics else 2.0]]])
    states = kernel_states(1, "straight", n_runs=1)
    _, _, poses = absolute.run_arrays(scen, pose0, states, kinematics=kinematics, ks=[])
    moved = poses[0, :, 0, :2] - pose0[0, 0, :2]
    dist = np.hypot(moved[:, 0], moved[:, 1])
    np.testing.assert_allclose(dist, gain * v * scen.dt * np.arange(scen.n_steps + 1), rtol=1e-9)
    assert dist[-1] == pytest.approx(gain * v * t, rel=1e-9)
    np.testing.assert_allclose(np.arctan2(moved[1:, 1], moved[1:, 0]), math.pi / 4, atol=1e-9)
    np.testing.assert_allclose(poses[0, 1:, 0, 2], math.pi / 4, atol=1e-9)


def test_differential_drive_turns_before_it_covers_v_t(scenario):
    """Off its line, a differential-drive robot turns first and falls short of v t; a holonomic
    one covers v t from any heading. Catches kinematics that do not change the motion."""
    scen = _straight(scenario, 0.3)
    pose0 = np.array([[[0.0, 0.0, math.pi / 4 + 1.5]]])
    states = kernel_states(1, "straight", n_runs=1)
    ends = {
        kin: np.hypot(
            *absolute.run_arrays(scen, pose0, states, kinematics=kin, ks=[])[2][0, -1, 0, :2]
        )
        for kin in (True, False)
    }
    vt = 0.3 * scen.n_steps * scen.dt
    assert ends[False] == pytest.approx(vt, rel=1e-9)
    assert ends[True] < vt - 0.05


def _compact_starts(seed, runs, n=10, half=0.5, min_distance=0.25):
    """Start poses (runs, n, 3): uniform in a 1 m square (diameter 1.41 m < R_w, so one group)
    at >= min_distance (more than a robot diameter) apart, uniform headings."""
    rng = np.random.default_rng(seed)
    out = np.empty((runs, n, 3))
    for r in range(runs):
        pts = []
        while len(pts) < n:
            p = rng.uniform(-half, half, 2)
            if all(math.dist(p, q) >= min_distance for q in pts):
                pts.append(p)
        out[r, :, :2] = pts
        out[r, :, 2] = rng.uniform(-math.pi, math.pi, n)
    return out


@pytest.mark.parametrize("kinematics", [True, False])
def test_motor_gain_below_one_slows_the_flock(scenario, kinematics):
    """A calibrated uM-A (g = 0.5 from a calibration table) moves a flock of 10 on the eight
    more slowly than the uncalibrated one (g = 1), and g = 1.5 faster, from identical starts.

    Quantified with the flock's centroid over 20 s, without navigational feedback (k_nav = 0):
    the flocking terms nearly cancel over the flock, so in the holonomic model the centroid
    follows g K_u k_mig (p(t) - p(0)), within 10 % on average over the runs and 15 % in each
    (measured: 3 to 12 %, the flock lagging a little more at g = 1.5); the displacement ratio
    of g = 0.5 to g = 1 is 0.5 within 0.1 in both models (measured 0.46 kin, 0.50 nokin).
    Catches a motor coefficient applied the wrong way round (d = v T / g), not applied to the
    flock, or lost by ``apply_motor_calibration``.
    """
    base = scenario.with_(n_steps=400, k_nav=0.0)
    poses0 = _compact_starts(5, 4)
    states = kernel_states(5, "gain", n_runs=4)
    net = {}
    for gain in (0.5, 1.0, 1.5):
        scen = apply_motor_calibration(base, _table(gain, scenario))
        _, _, poses = absolute.run_arrays(scen, poses0, states, kinematics=kinematics, ks=[3])
        centre = poses[:, :, :, :2].mean(axis=2)
        net[gain] = centre[:, -1] - centre[:, 0]  # (R, 2)
    dist = {g: np.hypot(d[:, 0], d[:, 1]) for g, d in net.items()}
    assert (dist[0.5] < dist[1.0]).all() and (dist[1.0] < dist[1.5]).all()
    assert dist[0.5].mean() / dist[1.0].mean() == pytest.approx(0.5, abs=0.1)
    if not kinematics:
        c = base.controller
        ref = base.trajectory.position(np.array([0.0, base.n_steps * base.dt]))
        for gain, d in net.items():
            want = gain * c.k_u * c.k_mig * (ref[1] - ref[0])
            assert np.hypot(*(d.mean(axis=0) - want)) < 0.10 * np.hypot(*want), gain
            assert np.hypot(*(d - want).T).max() < 0.15 * np.hypot(*want), gain


# --- cohesion: a flock of ten stays one group and settles at its spacing ----------------------


def _lattice_starts(seed, runs, spacing=1.2, jitter=0.05):
    """Start poses (runs, 10, 3) on a 4 x 3 lattice (10 of its sites) of ``spacing`` < R_w,
    jittered by up to ``jitter``: one group, each robot's nearest neighbour about 1.2 m away,
    twice D, so the flock has to contract."""
    rng = np.random.default_rng(seed)
    grid = np.array([(i % 4, i // 4) for i in range(10)], float) * spacing
    out = np.empty((runs, 10, 3))
    for r in range(runs):
        out[r, :, :2] = grid - grid.mean(axis=0) + rng.uniform(-jitter, jitter, (10, 2))
        out[r, :, 2] = rng.uniform(-math.pi, math.pi, 10)
    return out


def _starts(start, seed, runs):
    return _compact_starts(seed, runs) if start == "compact" else _lattice_starts(seed, runs)


def _mean_nearest(xy):
    d = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1).mean()


# Mean nearest-neighbour distance of a settled flock of 10: below D = 0.6 (each robot averages
# u over all its neighbours within R_w, second ones included). Measured after 20 s: 0.46 to 0.50
# in uM-A and sub-uM, kin or not, static or eight, from either start (compact ~0.3 m, lattice
# ~1.2 m): within these bounds the flock has both spread out and contracted to its spacing.
SETTLED = (0.40, 0.55)


def _check_flock(poses, scen, start):
    """One group at every step (flock_split, linked at R_w), start one group by construction,
    and the settled spacing at the end."""
    split = flock_split(traj_frame(poses), scen.sensing.range)
    assert (split["split_fraction"] == 0.0).all(), split
    for run in range(poses.shape[0]):
        first = _mean_nearest(poses[run, 0, :, :2])
        assert (first < 0.4) if start == "compact" else (first > 1.0)
        last = _mean_nearest(poses[run, -1, :, :2])
        assert SETTLED[0] < last < SETTLED[1], (run, first, last)


@pytest.mark.parametrize("start", ["compact", "lattice"])
@pytest.mark.parametrize("traj", ["static", "eight"])
@pytest.mark.parametrize("kinematics", [True, False])
def test_flock_of_ten_stays_one_group_um_a(scenario, traj, kinematics, start):
    """A flock of 10 started as one group, compact (1 m square) or spread (lattice of 1.2 m),
    stays one group, linked at R_w = 1.5 m, at every one of 400 steps (20 s), in each of 5 runs
    of uM-A (kin and nokin), and settles at the spacing of SETTLED from either side.

    Catches a controller that lets the flock break apart (a migration that outruns it, an
    uncapped speed, neighbours lost by stale neighbour lists) and one without attraction
    (the lattice would not contract) or without repulsion (the flock would collapse). From the
    pipeline's own placement in a sqrt(N) square some runs start as two groups and stay so (a
    split present at step 0 says nothing about the controller), hence the hand-made starts.
    """
    scen = scenario.with_(kind=traj, n_steps=400)
    states = kernel_states(1, "cohesion", traj, n_runs=5)
    poses0 = _starts(start, 1, 5)
    _, _, poses = absolute.run_arrays(scen, poses0, states, kinematics=kinematics, ks=[3])
    _check_flock(poses, scen, start)


@pytest.mark.parametrize("start", ["compact", "lattice"])
@pytest.mark.parametrize("traj", ["static", "eight"])
@pytest.mark.parametrize("mode", ["full", "kin"])
def test_flock_of_ten_stays_one_group_submicro(scenario, traj, mode, start):
    """sub-uM (MuJoCo and kin modes): the same flocks of 10 stay one group at every one of 400
    control periods in each of 3 runs and settle at the same spacing. Catches what the uM-A test
    catches, through the board sensor (loss, held readings) and the motors of sub-uM."""
    scen = scenario.with_(kind=traj, n_steps=400)
    poses0 = _starts(start, 2, 3)
    states = kernel_states(2, "cohesion", traj, n_runs=3)
    ks = np.array([3], dtype=np.int64)
    poses = np.stack(
        [
            submicro._run_one(
                submicro._Job(mode, scen, poses0[r], states[r], ks, True, submicro.Physics())
            )[2]
            for r in range(3)
        ]
    )
    _check_flock(poses, scen, start)
