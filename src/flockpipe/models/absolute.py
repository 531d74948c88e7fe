"""uM-A, the absolute microscopic model (Section 3): N point robots in the common frame.

Each robot senses every neighbour within R_w through the aggregated sensor, runs the shared
controller and moves with differential-drive kinematics (``kinematics=True``) or holonomically
(``False``). Friction, slip and collisions are neglected (Section 3.1); the whole motor chain is
one linear coefficient ``motor_gain`` (Section 3.2), calibrated against sub-uM. Runs are batched
in one numba kernel (parallel over runs when numba has more than one thread).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from flockpipe.control import holonomic_velocity, target_vector, wheel_speeds
from flockpipe.kinematics import diff_drive_step
from flockpipe.metrics import check_ks, flock_metrics, pairwise_d2
from flockpipe.models.base import Result, metrics_frame, traj_frame
from flockpipe.rng import kernel_states
from flockpipe.scenario import Scenario, initial_poses, reference_velocity
from flockpipe.sensing import aggregated_reading

MODEL_NAMES = {True: "mma", False: "mma-nokin"}


@nb.njit(cache=True)
def _sense(x, y, th, i, d2row, range2, sig_r, sig_b, state, rx, ry):
    """Readings of robot i (body frame) of every neighbour within R_w; returns their number."""
    c = math.cos(th[i])
    s = math.sin(th[i])
    n = 0
    for j in range(x.size):
        if j != i and d2row[j] <= range2:
            dx = x[j] - x[i]
            dy = y[j] - y[i]
            bx = c * dx + s * dy
            by = -s * dx + c * dy
            rx[n], ry[n] = aggregated_reading(bx, by, sig_r, sig_b, state)
            n += 1
    return n


@nb.njit(cache=True)
def _run(pose0, state, n_steps, dt, kin, traj_code, amp, period, D, z_min, k_u, k_w, k_mig,
         axle, v_max, gain, range2, sig_r, sig_b, ks, eps, mc_out, md_out, pose_out, record):
    """One run of uM-A: synchronous sense-control-move for n_steps periods, metrics every step."""
    n = pose0.shape[0]
    x = pose0[:, 0].copy()
    y = pose0[:, 1].copy()
    th = pose0[:, 2].copy()
    nx = np.empty(n)
    ny = np.empty(n)
    nth = np.empty(n)
    d2 = np.empty((n, n))
    rx = np.empty(n)
    ry = np.empty(n)
    buf = np.empty(ks[-1] if ks.size else 1)
    for step in range(n_steps + 1):
        pairwise_d2(x, y, d2)
        if ks.size:
            flock_metrics(d2, ks, D, eps, buf, mc_out[step], md_out[step])
        if record:
            pose_out[step, :, 0] = x
            pose_out[step, :, 1] = y
            pose_out[step, :, 2] = th
        if step == n_steps:
            break
        vrx, vry = reference_velocity(step * dt, traj_code, amp, period)
        for i in range(n):
            heading = th[i] if kin else 0.0
            th_i = th[i]
            if not kin:
                th[i] = 0.0
            m = _sense(x, y, th, i, d2[i], range2, sig_r, sig_b, state, rx, ry)
            th[i] = th_i
            xx, xy = target_vector(rx, ry, m, heading, vrx, vry, D, z_min, k_mig)
            if kin:
                vl, vr = wheel_speeds(xx, xy, k_u, k_w, axle, v_max)
                nx[i], ny[i], nth[i] = diff_drive_step(x[i], y[i], th[i], gain * vl, gain * vr,
                                                       axle, dt)
            else:
                vx, vy = holonomic_velocity(xx, xy, k_u, v_max)
                nx[i] = x[i] + gain * vx * dt
                ny[i] = y[i] + gain * vy * dt
                nth[i] = math.atan2(vy, vx) if vx != 0.0 or vy != 0.0 else th[i]
        x, nx = nx, x
        y, ny = ny, y
        th, nth = nth, th


@nb.njit(cache=True, parallel=True)
def _run_batch(poses0, states, n_steps, dt, kin, traj_code, amp, period, D, z_min, k_u, k_w,
               k_mig, axle, v_max, gain, range2, sig_r, sig_b, ks, eps, mc, md, poses, record):
    for r in nb.prange(poses0.shape[0]):
        _run(poses0[r], states[r], n_steps, dt, kin, traj_code, amp, period, D, z_min, k_u, k_w,
             k_mig, axle, v_max, gain, range2, sig_r, sig_b, ks, eps, mc[r], md[r],
             poses[r], record)


def run_arrays(scenario: Scenario, poses0: np.ndarray, states: np.ndarray, kinematics: bool = True,
               record_traj: bool = True, ks=None):
    """Run the kernel from given initial poses (R, N, 3) and RNG states (R, 4).

    Returns (mc, md, poses) with shapes (R, S+1, K), (R, S+1, K), (R, S+1, N, 3) (poses is None
    when not recorded). Used by :func:`simulate` and by callers that need their own placement.
    """
    poses0 = np.ascontiguousarray(poses0, dtype=np.float64)
    n_runs, n_rob, _ = poses0.shape
    s = scenario
    karr = check_ks(s.ks if ks is None else ks, n_rob) if n_rob > 1 else np.zeros(0, np.int64)
    steps = s.n_steps
    mc = np.full((n_runs, steps + 1, karr.size), np.nan)
    md = np.full((n_runs, steps + 1, karr.size), np.nan)
    shape = (n_runs, steps + 1 if record_traj else 1, n_rob, 3)
    poses = np.empty(shape)
    c, r, se = s.controller, s.robot, s.sensing
    _run_batch(poses0, states.copy(), steps, s.dt, kinematics, s.trajectory.code,
               s.trajectory.amplitude, s.trajectory.period, c.D, c.z_min, c.k_u, c.k_w, c.k_mig,
               r.axle_length, r.max_wheel_speed, s.motor_gain, se.range**2, se.range_noise,
               se.bearing_noise, karr, s.eps, mc, md, poses, record_traj)
    return mc, md, (poses if record_traj else None)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, kinematics: bool = True,
             record_traj: bool = True, ks=None) -> Result:
    """uM-A: ``n_runs`` independent runs of ``n_robots`` robots from random initial placement.

    Run r draws its placement and its noise from the streams (model, N, traj, r) of ``seed``.
    """
    model = MODEL_NAMES[kinematics]
    traj = scenario.trajectory.kind
    poses0 = initial_poses(seed, model, traj, n_robots, n_runs, scenario.robot.diameter)
    states = kernel_states(seed, model, n_robots, traj, n_runs=n_runs)
    karr = scenario.ks if ks is None else ks
    mc, md, poses = run_arrays(scenario, poses0, states, kinematics, record_traj, karr)
    meta = {"model": model, "n": n_robots, "traj": traj, "seed": seed, "runs": n_runs,
            "param_hash": scenario.param_hash(), "motor_gain": scenario.motor_gain}
    return Result(
        metrics=metrics_frame(mc, md, check_ks(karr, n_robots) if n_robots > 1 else [], scenario.dt),
        traj=traj_frame(poses) if record_traj else None,
        metadata=meta,
    )
