"""uM-A, the absolute microscopic model (Section 3): N point robots in the common frame.

Each robot senses every neighbour within R_w through the aggregated sensor, runs the shared
controller and moves with differential-drive kinematics (``kinematics=True``) or holonomically
(``False``). Friction, slip and collisions are neglected (Section 3.1); the whole motor chain is
one linear coefficient ``motor_gain`` (Section 3.2), calibrated against sub-uM. Runs are batched
in one numba kernel (parallel over runs when numba has more than one thread). Neighbours come
from Verlet lists refreshed by an all-pairs pass every few steps or, for large flocks, from a
cell list (``neighbours.py``), with bit-identical results: the cost of a step grows as O(N)
instead of O(N^2). A step takes the robots in blocks of a few thousand readings: neighbours
first, then the block's normal draws in one go and its flocking terms in one vectorised pass,
then each robot's move. The numbers are those of a robot-by-robot loop (same draws in the same
order, same arithmetic), whatever the block size.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from flockpipe.control import (
    body_target,
    flocking_term,
    holonomic_velocity,
    migration_vector,
    target_bearing,
    wheel_speeds,
    wheel_speeds_at,
)
from flockpipe.indexing import ix
from flockpipe.kinematics import arc_turned, diff_drive_arc, turn
from flockpipe.metrics import accumulate_knn, check_ks
from flockpipe.models.base import Result, Runs, provenance, result, with_run_fields
from flockpipe.neighbours import (
    KNN_IN_REGISTERS,
    VERLET_SKIN,
    build_grid,
    cell_scan,
    knn_done,
    knn_of_neighbours,
    knn_rest,
    knn_ring,
    refresh_verlet,
    scratch,
    verlet_lists,
    verlet_scan,
)
from flockpipe.registry import names_by_option
from flockpipe.rng import fill_normal_pairs, kernel_states
from flockpipe.scenario import Scenario, initial_poses, reference_state
from flockpipe.sensing import noisy_rotation
from flockpipe.trig import SMALL_ANGLE, cos_sin, taylor_cos_sin

MODEL_NAMES = names_by_option(__name__, "kinematics")  # {True: "mma", False: "mma-nokin"}


# Flocks of at least this many robots use the cell list (neighbours.py) by default; smaller ones
# use Verlet lists refreshed by an all-pairs pass every few steps: below 2500 robots they are
# faster than the cell list over a whole run (BENCHMARKS.md, Flocks of 10,000). The Verlet
# lists hold N (N - 1) indices at most (50 MB at N = 2500), a few dozen per robot in a flock.
CELL_LIST_MIN_N = 2500
NEIGHBOUR_MODES = ("auto", "all", "cells")


# Readings gathered (robot by robot) before their noise and flocking terms are computed in one
# pass; a block holds up to this many plus one robot's candidates (N - 1 at most). A step of a
# 100-robot flock (about 1,800 readings) is one block: each block costs calls and loop set-ups,
# so blocks of 512 readings make `flockpipe bench mma --n 100` about 4 % slower, of 128 20 %.
READING_BLOCK = 4096


class Params(NamedTuple):
    """The scenario's numbers that the uM-A kernels read (:func:`kernel_params`), SI units."""

    D: float  # desired inter-robot distance of eq. 2 [m]
    z_min: float  # lower clamp of z in u(z), the robot diameter [m]
    k_u: float  # forward gain K_u [m/s per unit of |X|]
    k_w: float  # angular gain K_w [rad/s per rad]
    k_mig: float  # migration gain on the reference velocity [1/(m/s)]
    k_nav: float  # navigational feedback gain on s(p_ref - p) (0: velocity-only migration)
    axle: float  # distance between the wheels L [m]
    v_max: float  # wheel speed limit [m/s]
    gain: float  # motor coefficient: displacement per commanded displacement (Section 3.2)
    dt: float  # control period T [s]
    sig_r: float  # range noise sigma, a fraction of the range
    sig_b: float  # bearing noise sigma [rad]


class TrajectoryParams(NamedTuple):
    """The reference trajectory as :func:`flockpipe.scenario.reference_state` reads it."""

    code: int  # 0: static, 1: figure eight
    amplitude: float  # A of the figure eight [m]
    period: float  # P of the figure eight [s]


class MoveWork(NamedTuple):
    """Work arrays of :func:`move_block`, one entry per robot (shape (N,) each)."""

    fx: np.ndarray  # mean flocking vector F, common frame, x
    fy: np.ndarray  # and y
    xx: np.ndarray  # body-frame x of the target X = F + M
    alpha: np.ndarray  # bearing of the target [rad]
    dth: np.ndarray  # turn of the step [rad]


@nb.njit(inline="always")
def _reading_term(dx, dy, n_range, sig_r, c, sn, D, z_min):
    """Flocking term u(z') r' / z' (eq. 2) of the reading r' of offset (dx, dy) with range
    normal n_range and the bearing error's cosine and sine c, sn."""
    rx, ry = noisy_rotation(dx, dy, n_range, sig_r, c, sn)
    return flocking_term(rx, ry, math.sqrt(rx * rx + ry * ry), D, z_min)


@nb.njit(cache=True, error_model="numpy")
def _flocking_terms(dxs, dys, nrm, count, prm, tx, ty):
    """Flocking terms u(z') r' / z' (eq. 2) of the noisy readings r' of the offsets dxs, dys.

    Reading r uses the standard normals nrm[2 r] (range) and nrm[2 r + 1] (bearing), drawn in
    that order as :func:`flockpipe.sensing.noisy_offset` draws them; ``prm`` is the
    :class:`Params` of :func:`kernel_params`. The pass over all readings is branch-free and
    vectorised (Taylor polynomials for the bearing rotation); the rare readings with a bearing
    error beyond their range are then redone with libm, so every term is the one
    ``flocking_term(noisy_offset(...))`` gives, to the last bit.
    """
    D, z_min, sig_r, sig_b = prm.D, prm.z_min, prm.sig_r, prm.sig_b
    for r in range(count):
        c, sn = taylor_cos_sin(sig_b * nrm[2 * r + 1])
        tx[r], ty[r] = _reading_term(dxs[r], dys[r], nrm[2 * r], sig_r, c, sn, D, z_min)
    for r in range(count):
        a = sig_b * nrm[2 * r + 1]
        if abs(a) > SMALL_ANGLE:
            c, sn = cos_sin(a)
            tx[r], ty[r] = _reading_term(dxs[r], dys[r], nrm[2 * r], sig_r, c, sn, D, z_min)


@nb.njit(inline="always")
def gather_block(
    x, y, i0, block, use_cells, grid, lists, range2, ks, knn, nbr, work, dxs, dys, seg,
    metrics, D, eps, mc, md,
):  # fmt: skip
    """Gather robots i0, i0 + 1, ... until the block holds ``block`` readings: their offsets go
    to dxs, dys (robot i's from seg[i] to seg[i + 1]) and, with ``metrics``, their M_c,k and
    M_d,k (eqs. 3, 4) are added to mc, md. Returns (first robot after the block, readings).

    The robots' loop is compiled three times: for the cell list, and for the Verlet lists with
    kmax <= KNN_IN_REGISTERS (the paper's k = 3) without the kNN path of larger k (``small_k``
    of :func:`flockpipe.neighbours.verlet_scan`) or with it. Each copy holds one neighbour
    search only: with the cell list's code in it, the Verlet loop makes whole 100-robot runs
    about 8 % slower.
    """
    if use_cells:
        return _gather_robots(
            x, y, i0, block, grid, lists, range2, ks, knn, nbr, work, dxs, dys, seg,
            metrics, D, eps, mc, md, True, False,
        )  # fmt: skip
    if ks.size and ks[-1] > KNN_IN_REGISTERS:
        return _gather_robots(
            x, y, i0, block, grid, lists, range2, ks, knn, nbr, work, dxs, dys, seg,
            metrics, D, eps, mc, md, False, False,
        )  # fmt: skip
    return _gather_robots(
        x, y, i0, block, grid, lists, range2, ks, knn, nbr, work, dxs, dys, seg,
        metrics, D, eps, mc, md, False, True,
    )  # fmt: skip


@nb.njit(inline="always")
def _gather_robots(
    x, y, i0, block, grid, lists, range2, ks, knn, nbr, work, dxs, dys, seg,
    metrics, D, eps, mc, md, cells, small_k,
):  # fmt: skip
    """:func:`gather_block` for literal ``cells`` (the cell list, else the Verlet lists) and
    ``small_k``."""
    n = x.size
    kmax = ks[-1] if ks.size else 0
    cand, start, _, _ = lists
    cell, ncx, ncy, h, cstart, order, xs, ys = grid
    nd2, d2buf, found = work
    count = 0
    i1 = i0
    while i1 < n and count < block:
        seg[ix(i1)] = count
        if cells:
            m = cell_scan(
                x, y, i1, cell, ncx, ncy, cstart, order, xs, ys, range2, nbr, nd2, d2buf, found,
                dxs, dys, count,
            )  # fmt: skip
            if kmax <= m:
                filled = knn_of_neighbours(nd2, m, knn, kmax)
            else:
                filled = knn_ring(x, y, i1, cell, ncx, ncy, h, cstart, order, xs, ys, kmax, knn)
        else:
            m = verlet_scan(
                x, y, i1, cand, start, range2, kmax, knn, nbr, nd2, dxs, dys, count, small_k
            )
            filled = kmax
            if not knn_done(m, kmax):
                filled = knn_rest(x, y, i1, m, kmax, knn, nd2)
        if metrics:
            for q in range(filled):
                knn[q] = math.sqrt(knn[q])
            accumulate_knn(knn, ks, D, eps, mc, md)
        count += m
        i1 += 1
    seg[ix(i1)] = count
    return i1, count


@nb.njit(inline="always")
def _robot_move(x, y, th, c, s, fx, fy, kin, ref, prm):
    """Controller and motion of a robot at pose (x, y, th), with c, s = cos, sin of its heading
    (1, 0 without kinematics), from its mean flocking vector (fx, fy), common frame, and the
    reference state ``ref`` of the step (:func:`flockpipe.scenario.reference_state`).

    F + M is rotated into the body frame once (``control.body_target``). ``prm`` holds the
    scenario's numbers (:class:`Params`). Returns the new pose and cos / sin of heading.
    Scalars only: arrays passed to an inlined function cost atomic reference-count updates
    per call wherever numba cannot prune them (see :func:`flockpipe.neighbours.verlet_scan`).
    """
    mx, my = migration_vector(x, y, ref, prm.k_mig, prm.k_nav)
    gain, dt = prm.gain, prm.dt
    if kin:
        xx, xy = body_target(fx, fy, c, s, mx, my)
        vl, vr = wheel_speeds(xx, xy, prm.k_u, prm.k_w, prm.axle, prm.v_max)
        return diff_drive_arc(x, y, th, c, s, gain * vl, gain * vr, prm.axle, dt)
    xx, xy = body_target(fx, fy, 1.0, 0.0, mx, my)
    vx, vy = holonomic_velocity(xx, xy, prm.k_u, prm.v_max)
    nth = math.atan2(vy, vx) if vx != 0.0 or vy != 0.0 else th
    return x + gain * vx * dt, y + gain * vy * dt, nth, 1.0, 0.0


@nb.njit(error_model="numpy")
def move_block(
    i0, i1, seg, tx, ty, ctl, x, y, th, cth, sth, kin, ref, prm, nx, ny, nth, ncth, nsth,
):  # fmt: skip
    """Robots i0 .. i1 - 1 of a block: each one's mean flocking term from its readings' terms
    tx, ty (seg as from :func:`gather_block`), then its move (:func:`_robot_move`) into nx, ny,
    nth, ncth, nsth; ``ctl`` is the :class:`MoveWork` of :func:`_move_work`.

    Each stage is a pass over the block's robots of its own: the sums, so that the robots' sums
    overlap (and the function is not inlined, which makes whole runs of `flockpipe bench` 3 to
    5 % faster); with kinematics the bearings of the targets (atan2, a libm call), then the wheel
    speeds and arcs in one vectorised pass (Taylor polynomials for the cosine and sine of the
    turn), then the rare robots that turned by more than SMALL_ANGLE redone by
    :func:`_robot_move`: every robot moves as :func:`_robot_move` moves it, to the last bit.
    """
    fxs, fys, xxs, als, dths = ctl.fx, ctl.fy, ctl.xx, ctl.alpha, ctl.dth
    for q in range(i0, i1):
        i = ix(q)
        fx = 0.0
        fy = 0.0
        for r in range(seg[i], seg[i + 1]):
            fx += tx[ix(r)]
            fy += ty[ix(r)]
        m = seg[i + 1] - seg[i]
        fxs[i] = fx / m if m else 0.0
        fys[i] = fy / m if m else 0.0
    if not kin:
        for q in range(i0, i1):
            i = ix(q)
            nx[i], ny[i], nth[i], ncth[i], nsth[i] = _robot_move(
                x[i], y[i], th[i], cth[i], sth[i], fxs[i], fys[i], kin, ref, prm
            )
        return
    k_u, k_w, k_mig, k_nav = prm.k_u, prm.k_w, prm.k_mig, prm.k_nav
    axle, v_max, gain, dt = prm.axle, prm.v_max, prm.gain, prm.dt
    for q in range(i0, i1):
        i = ix(q)
        mx, my = migration_vector(x[i], y[i], ref, k_mig, k_nav)
        xx, xy = body_target(fxs[i], fys[i], cth[i], sth[i], mx, my)
        xxs[i] = xx
        als[i] = target_bearing(xx, xy)
    for q in range(i0, i1):
        i = ix(q)
        vl, vr = wheel_speeds_at(xxs[i], als[i], k_u, k_w, axle, v_max)
        vl *= gain
        vr *= gain
        dth = turn(vl, vr, axle, dt)[1]
        dths[i] = dth
        cd, sd = taylor_cos_sin(dth)
        nx[i], ny[i], nth[i], ncth[i], nsth[i] = arc_turned(
            x[i], y[i], th[i], cth[i], sth[i], vl, vr, axle, dt, cd, sd
        )
    for q in range(i0, i1):
        i = ix(q)
        if abs(dths[i]) > SMALL_ANGLE:
            nx[i], ny[i], nth[i], ncth[i], nsth[i] = _robot_move(
                x[i], y[i], th[i], cth[i], sth[i], fxs[i], fys[i], kin, ref, prm
            )


@nb.njit(cache=True)
def _move_work(n):
    """The :class:`MoveWork` of :func:`move_block` for n robots (uninitialised)."""
    return MoveWork(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))


@nb.njit(cache=True, error_model="numpy")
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
    block,
):
    """One run of uM-A: synchronous sense-control-move for n_steps periods, metrics every step.

    Robots are taken in blocks. For each robot of a block, one pass finds its neighbours within
    R_w and its k nearest (Verlet lists, or the cell list when ``use_cells``), adds its M_c,k
    and M_d,k (eqs. 3, 4) and appends its neighbour offsets to the block. Then the block's
    normals are drawn in one go (two per reading, robot by robot, neighbours in index order:
    the order a robot-by-robot loop draws them in), the flocking terms of all its readings are
    computed in one vectorised pass (:func:`_flocking_terms`), and each robot sums its own and
    moves. A block ends with the robot that brings it to ``block`` readings; the block size does
    not change the numbers. No N x N matrix is stored.

    pose0 (N, 3) and pose_out (S+1, N, 3) or (1, N, 3) hold (x [m], y [m], theta [rad]);
    ``state`` is the run's xoshiro256** state (4,), advanced in place; ``traj`` the
    :class:`TrajectoryParams`, ``prm`` the :class:`Params`; range2 = R_w^2 [m^2]; ``ks`` the
    k of the metrics (K,), ascending, with ``eps`` [m] of eq. 4; mc_out, md_out (S+1, K) get
    M_c,k and M_d,k of every step. ``record``: whether poses are written; ``use_cells``: the
    cell list instead of the Verlet lists; ``block``: readings per block (at least 1).
    """
    D, dt = prm.D, prm.dt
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
    cap = block + n
    dxs = np.empty(cap)
    dys = np.empty(cap)
    nrm = np.empty(2 * cap)
    tx = np.empty(cap)
    ty = np.empty(cap)
    seg = np.empty(n + 1, np.int64)
    ctl = _move_work(n)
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
        ref = reference_state(step * dt, traj.code, traj.amplitude, traj.period)
        i0 = 0
        while i0 < n:
            i1, count = gather_block(
                x, y, i0, block, use_cells, grid, lists, range2, ks, knn, nbr, work,
                dxs, dys, seg, kmax > 0, D, eps, mc, md,
            )  # fmt: skip
            if not last:
                fill_normal_pairs(state, nrm[: 2 * count])
                _flocking_terms(dxs, dys, nrm, count, prm, tx, ty)
                move_block(
                    i0, i1, seg, tx, ty, ctl, x, y, th, cth, sth, kin, ref, prm,
                    nx, ny, nth, ncth, nsth,
                )  # fmt: skip
            i0 = i1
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
    poses0,
    states,
    n_steps,
    kin,
    traj,
    prm,
    range2,
    ks,
    eps,
    mc,
    md,
    poses,
    record,
    use_cells,
    block,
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
            block,
        )


def use_cell_list(n_robots: int, neighbours: str = "auto") -> bool:
    """Whether a flock of ``n_robots`` runs on the cell list: ``auto`` from CELL_LIST_MIN_N on."""
    if neighbours not in NEIGHBOUR_MODES:
        raise ValueError(f"neighbours must be one of {NEIGHBOUR_MODES}, got {neighbours!r}")
    return neighbours == "cells" or (neighbours == "auto" and n_robots >= CELL_LIST_MIN_N)


def _check_block(block: int) -> int:
    if isinstance(block, bool) or not isinstance(block, (int, np.integer)) or block < 1:
        raise ValueError(f"block must be a positive number of readings, got {block!r}")
    return int(block)


def kernel_params(scenario: Scenario) -> Params:
    """The scenario's numbers that the kernels read (:class:`Params`)."""
    c, r, se = scenario.controller, scenario.robot, scenario.sensing
    return Params(
        c.D,
        c.z_min,
        c.k_u,
        c.k_w,
        c.k_mig,
        c.k_nav,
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
    block: int = READING_BLOCK,
):
    """Run the kernel from given initial poses (R, N, 3) and RNG states (R, 4).

    ``neighbours``: ``all`` (Verlet lists built from all pairs), ``cells`` (cell list) or
    ``auto``; both give the same numbers (same neighbours, same noise draws in the same order),
    and so does any ``block`` (readings per block of robots, at least 1).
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
    traj = TrajectoryParams(s.trajectory.code, s.trajectory.amplitude, s.trajectory.period)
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
        _check_block(block),
    )
    return mc, md, (poses if record_traj else None)


class Setup(NamedTuple):
    """What the runs of a uM-A run set share (:func:`setup`)."""

    scenario: Scenario
    n_robots: int
    kinematics: bool
    record_traj: bool
    ks: np.ndarray  # (K,) checked k; empty for a single robot
    neighbours: str
    metadata: dict[str, Any]  # provenance, seed and runs still None


def setup(
    scenario: Scenario,
    n_robots: int,
    kinematics: bool = True,
    record_traj: bool = True,
    ks=None,
    neighbours: str = "auto",
) -> Setup:
    """The checked k and neighbour mode and the provenance of a uM-A run set (:func:`run`)."""
    karr = scenario.ks if ks is None else ks
    karr = check_ks(karr, n_robots) if n_robots > 1 else np.zeros(0, np.int64)
    use_cell_list(n_robots, neighbours)  # refuse an unknown mode before any run
    model = MODEL_NAMES[kinematics]
    meta = provenance(model, scenario, n_robots, None, None, motor_gain=scenario.motor_gain)
    return Setup(scenario, n_robots, kinematics, record_traj, karr, neighbours, meta)


def run(s: Setup, n_runs: int, seed: int) -> Runs:
    """uM-A: ``n_runs`` independent runs from random initial placement.

    Run r draws its placement and its noise from the streams (model, N, traj, r) of ``seed``.
    """
    model, traj = s.metadata["model"], s.scenario.trajectory.kind
    poses0 = initial_poses(seed, traj, s.n_robots, n_runs, s.scenario.robot.diameter)
    states = kernel_states(seed, model, s.n_robots, traj, n_runs=n_runs)
    mc, md, poses = run_arrays(
        s.scenario, poses0, states, s.kinematics, s.record_traj, s.ks, s.neighbours
    )
    meta = with_run_fields(s.metadata, seed=seed, runs=n_runs)
    return Runs(mc, md, s.ks, s.scenario.dt, meta, poses)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, **options: Any) -> Result:
    """uM-A's run set as tables: :func:`run` of :func:`setup` (whose keywords ``options`` are)."""
    return result(run(setup(scenario, n_robots, **options), n_runs, seed))
