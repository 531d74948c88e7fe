"""uM-A, the absolute microscopic model (Section 3): N point robots in the common frame.

Each robot senses every neighbour within R_w through the aggregated sensor, runs the shared
controller and moves with differential-drive kinematics (``kinematics=True``) or holonomically
(``False``). Friction, slip and collisions are neglected (Section 3.1); the whole motor chain is
one linear coefficient ``motor_gain`` (Section 3.2), calibrated against sub-uM. Runs are batched
in one numba kernel (parallel over runs when numba has more than one thread). Neighbours come
from Verlet lists refreshed by an all-pairs pass every few steps or, for large flocks, from a
cell list (``neighbours.py``), with bit-identical results: the cost of a step grows as O(N)
instead of O(N^2).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from flockpipe.control import body_target, flocking_term, holonomic_velocity, wheel_speeds
from flockpipe.kinematics import diff_drive_arc
from flockpipe.metrics import accumulate_knn, check_ks
from flockpipe.models.base import Result, metrics_frame, provenance, traj_frame
from flockpipe.neighbours import (
    VERLET_SKIN,
    build_grid,
    gather,
    gather_verlet,
    refresh_verlet,
    scratch,
    verlet_lists,
)
from flockpipe.rng import kernel_states
from flockpipe.scenario import Scenario, initial_poses, reference_velocity
from flockpipe.sensing import aggregated_reading

MODEL_NAMES = {True: "mma", False: "mma-nokin"}


# Flocks of at least this many robots use the cell list (neighbours.py) by default; smaller ones
# use Verlet lists refreshed by an all-pairs pass every few steps, which are cheaper over a whole
# run up to here (CPU seconds of 2400 steps on the figure eight: N = 800 Verlet 1.18 s, cells
# 1.41 s; N = 1200 1.97 s against 2.16 s; N = 2000 3.52 s against 3.38 s). The Verlet lists hold
# N (N - 1) indices at most (18 MB at N = 1500).
CELL_LIST_MIN_N = 1500
NEIGHBOUR_MODES = ("auto", "all", "cells")


@nb.njit(inline="always")
def _robot_update(i, x, y, th, cth, sth, nbr, m, state, kin, vrx, vry, prm):
    """Sense the m neighbours nbr[:m] of robot i (in that order), run the controller, move it.

    The aggregated sensor reads the common-frame offsets (a rotation by the bearing error
    commutes with the rotation into the body frame) and the flocking vector is summed there;
    it is rotated into the body frame once (``control.body_target``), with the robot's cos /
    sin of heading kept in cth, sth (heading 0 without kinematics). ``prm`` holds the
    scenario's numbers (see :func:`_run`). Returns the new pose and cos / sin of heading.
    """
    D, z_min, k_u, k_w, k_mig, axle, v_max, gain, dt, sig_r, sig_b = prm
    xi = x[i]
    yi = y[i]
    fx = 0.0
    fy = 0.0
    for q in range(m):
        j = nbr[q]
        rx, ry = aggregated_reading(x[j] - xi, y[j] - yi, sig_r, sig_b, state)
        tx, ty = flocking_term(rx, ry, math.sqrt(rx * rx + ry * ry), D, z_min)
        fx += tx
        fy += ty
    if m:
        fx /= m
        fy /= m
    if kin:
        c = cth[i]
        s = sth[i]
        xx, xy = body_target(fx, fy, c, s, vrx, vry, k_mig)
        vl, vr = wheel_speeds(xx, xy, k_u, k_w, axle, v_max)
        return diff_drive_arc(xi, yi, th[i], c, s, gain * vl, gain * vr, axle, dt)
    xx, xy = body_target(fx, fy, 1.0, 0.0, vrx, vry, k_mig)
    vx, vy = holonomic_velocity(xx, xy, k_u, v_max)
    nth = math.atan2(vy, vx) if vx != 0.0 or vy != 0.0 else th[i]
    return xi + gain * vx * dt, yi + gain * vy * dt, nth, 1.0, 0.0


@nb.njit(cache=True)
def _run(
    pose0,
    state,
    n_steps,
    kin,
    traj,
    prm,
    range2,
    ks,
    eps,
    mc_out,
    md_out,
    pose_out,
    record,
    use_cells,
):
    """One run of uM-A: synchronous sense-control-move for n_steps periods, metrics every step.

    One pass per robot and step finds its neighbours within R_w and its k nearest (Verlet lists,
    or the cell list when ``use_cells``), adds its M_c,k and M_d,k (eqs. 3, 4) and computes its
    move from the positions of the step: no N x N matrix is stored.
    """
    traj_code, amp, period = traj
    D, dt = prm[0], prm[8]
    n = pose0.shape[0]
    x = pose0[:, 0].copy()
    y = pose0[:, 1].copy()
    th = pose0[:, 2].copy()
    cth = np.cos(th)
    sth = np.sin(th)
    nx = np.empty(n)
    ny = np.empty(n)
    nth = np.empty(n)
    ncth = np.empty(n)
    nsth = np.empty(n)
    nbr = np.empty(n, np.int64)
    work = scratch(n)
    kmax = ks[-1] if ks.size else 0
    knn = np.empty(max(kmax, 1))
    order = np.empty(n, np.int64)
    xs = np.empty(n)
    ys = np.empty(n)
    r_w = math.sqrt(range2)
    grid = build_grid(x, y, r_w, 1, order, xs, ys)  # one cell until the first step
    lists = verlet_lists(1 if use_cells else n)
    for step in range(n_steps + 1):
        if record:
            pose_out[step, :, 0] = x
            pose_out[step, :, 1] = y
            pose_out[step, :, 2] = th
        last = step == n_steps
        if use_cells:
            grid = build_grid(x, y, r_w, 4 * n + 16, order, xs, ys)
        else:
            lists, _ = refresh_verlet(x, y, r_w + VERLET_SKIN, VERLET_SKIN, lists)
        mc = mc_out[step]
        md = md_out[step]
        mc[:] = 0.0
        md[:] = 0.0
        vrx, vry = reference_velocity(step * dt, traj_code, amp, period)
        for i in range(n):
            if use_cells:
                m, filled = gather(x, y, i, grid, range2, kmax, knn, nbr, work)
            else:
                m, filled = gather_verlet(x, y, i, lists, range2, kmax, knn, nbr, work)
            if kmax:
                for q in range(filled):
                    knn[q] = math.sqrt(knn[q])
                accumulate_knn(knn, ks, D, eps, mc, md)
            if not last:
                nx[i], ny[i], nth[i], ncth[i], nsth[i] = _robot_update(
                    i, x, y, th, cth, sth, nbr, m, state, kin, vrx, vry, prm
                )
        mc /= n
        md /= n
        if last:
            break
        x, nx = nx, x
        y, ny = ny, y
        th, nth = nth, th
        cth, ncth = ncth, cth
        sth, nsth = nsth, sth


@nb.njit(cache=True, parallel=True)
def _run_batch(
    poses0, states, n_steps, kin, traj, prm, range2, ks, eps, mc, md, poses, record, use_cells
):
    """Independent runs of :func:`_run`, in parallel over runs when numba has several threads."""
    for r in nb.prange(poses0.shape[0]):
        _run(
            poses0[r],
            states[r],
            n_steps,
            kin,
            traj,
            prm,
            range2,
            ks,
            eps,
            mc[r],
            md[r],
            poses[r],
            record,
            use_cells,
        )


def use_cell_list(n_robots: int, neighbours: str = "auto") -> bool:
    """Whether a flock of ``n_robots`` runs on the cell list: ``auto`` from CELL_LIST_MIN_N on."""
    if neighbours not in NEIGHBOUR_MODES:
        raise ValueError(f"neighbours must be one of {NEIGHBOUR_MODES}, got {neighbours!r}")
    return neighbours == "cells" or (neighbours == "auto" and n_robots >= CELL_LIST_MIN_N)


def kernel_params(scenario: Scenario) -> tuple[float, ...]:
    """The scenario's numbers in the order :func:`_robot_update` unpacks them."""
    c, r, se = scenario.controller, scenario.robot, scenario.sensing
    return (
        c.D,
        c.z_min,
        c.k_u,
        c.k_w,
        c.k_mig,
        r.axle_length,
        r.max_wheel_speed,
        scenario.motor_gain,
        scenario.dt,
        se.range_noise,
        se.bearing_noise,
    )


def run_arrays(
    scenario: Scenario,
    poses0: np.ndarray,
    states: np.ndarray,
    kinematics: bool = True,
    record_traj: bool = True,
    ks=None,
    neighbours: str = "auto",
):
    """Run the kernel from given initial poses (R, N, 3) and RNG states (R, 4).

    ``neighbours``: ``all`` (Verlet lists built from all pairs), ``cells`` (cell list) or
    ``auto``; both give the same numbers (same neighbours, same noise draws in the same order).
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
    traj = (s.trajectory.code, s.trajectory.amplitude, s.trajectory.period)
    prm = kernel_params(s)
    _run_batch(
        poses0,
        states.copy(),
        steps,
        kinematics,
        traj,
        prm,
        s.sensing.range**2,
        karr,
        s.eps,
        mc,
        md,
        poses,
        record_traj,
        use_cell_list(n_rob, neighbours),
    )
    return mc, md, (poses if record_traj else None)


def simulate(
    scenario: Scenario,
    n_robots: int,
    n_runs: int,
    seed: int,
    kinematics: bool = True,
    record_traj: bool = True,
    ks=None,
    neighbours: str = "auto",
) -> Result:
    """uM-A: ``n_runs`` independent runs of ``n_robots`` robots from random initial placement.

    Run r draws its placement and its noise from the streams (model, N, traj, r) of ``seed``.
    """
    model = MODEL_NAMES[kinematics]
    traj = scenario.trajectory.kind
    poses0 = initial_poses(seed, model, traj, n_robots, n_runs, scenario.robot.diameter)
    states = kernel_states(seed, model, n_robots, traj, n_runs=n_runs)
    karr = scenario.ks if ks is None else ks
    mc, md, poses = run_arrays(scenario, poses0, states, kinematics, record_traj, karr, neighbours)
    meta = provenance(model, scenario, n_robots, seed, n_runs, motor_gain=scenario.motor_gain)
    return Result(
        metrics=metrics_frame(
            mc, md, check_ks(karr, n_robots) if n_robots > 1 else [], scenario.dt
        ),
        traj=traj_frame(poses) if record_traj else None,
        metadata=meta,
    )
