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
    Gains,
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
from flockpipe.models.base import (
    Params,
    Result,
    Runs,
    kernel_params,
    provenance,
    result,
    with_run_fields,
)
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


class TrajectoryParams(NamedTuple):
    """The reference trajectory as :func:`flockpipe.scenario.reference_state` reads it."""

    code: int  # 0: static, 1: figure eight
    amplitude: float  # A of the figure eight [m]
    period: float  # P of the figure eight [s]


class Flock(NamedTuple):
    """The robots' poses at one step, each array of shape (N,)."""

    x: np.ndarray  # position x [m], common frame
    y: np.ndarray  # and y
    th: np.ndarray  # heading theta [rad]
    cth: np.ndarray  # cos(theta), carried from step to step (kinematics.diff_drive_arc)
    sth: np.ndarray  # sin(theta)


class Readings(NamedTuple):
    """A block's readings (:func:`_readings`): room for ``block`` + N of them (a block ends with
    the robot that brings it to ``block``), seg for each robot of the flock."""

    dxs: np.ndarray  # offsets x_j - x_i of the readings [m], robot by robot
    dys: np.ndarray  # and y_j - y_i
    seg: np.ndarray  # (N + 1,) int64: robot i's readings are seg[i]:seg[i + 1]
    nrm: np.ndarray  # two standard normals per reading: range, then bearing
    tx: np.ndarray  # flocking terms u(z') r' / z' of the readings (eq. 2), x
    ty: np.ndarray  # and y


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
def _flocking_terms(buf, count, prm):
    """Flocking terms u(z') r' / z' (eq. 2) of the first ``count`` noisy readings r' of the
    :class:`Readings` buf, into buf.tx, buf.ty.

    Reading r uses the standard normals nrm[2 r] (range) and nrm[2 r + 1] (bearing), drawn in
    that order as :func:`flockpipe.sensing.noisy_offset` draws them; ``prm`` is the
    :class:`Params` of :func:`kernel_params`. The pass over all readings is branch-free and
    vectorised (Taylor polynomials for the bearing rotation); the rare readings with a bearing
    error beyond their range are then redone with libm, so every term is the one
    ``flocking_term(noisy_offset(...))`` gives, to the last bit.
    """
    dxs, dys, nrm, tx, ty = buf.dxs, buf.dys, buf.nrm, buf.tx, buf.ty
    D, z_min, sig_r, sig_b = prm.gains.D, prm.gains.z_min, prm.sig_r, prm.sig_b
    for r in range(count):
        c, sn = taylor_cos_sin(sig_b * nrm[2 * r + 1])
        tx[r], ty[r] = _reading_term(dxs[r], dys[r], nrm[2 * r], sig_r, c, sn, D, z_min)
    for r in range(count):
        a = sig_b * nrm[2 * r + 1]
        if abs(a) > SMALL_ANGLE:
            c, sn = cos_sin(a)
            tx[r], ty[r] = _reading_term(dxs[r], dys[r], nrm[2 * r], sig_r, c, sn, D, z_min)


@nb.njit(inline="always")
def gather_block(flock, i0, block, use_cells, grid, lists, work, buf, ks, prm, metrics, mc, md):
    """Gather robots i0, i0 + 1, ... of the :class:`Flock` until the block holds ``block``
    readings: their offsets go to buf.dxs, buf.dys (robot i's from seg[i] to seg[i + 1], of the
    :class:`Readings` buf) and, with ``metrics``, their M_c,k and M_d,k (eqs. 3, 4) for the k of
    ``ks`` are added to mc, md. Neighbours come from the :class:`flockpipe.neighbours.Grid` when
    ``use_cells``, else from the :class:`flockpipe.neighbours.VerletLists`; ``work`` is the
    :class:`flockpipe.neighbours.Scratch`. Returns (first robot after the block, readings).

    The robots' loop is compiled three times: for the cell list, and for the Verlet lists with
    kmax <= KNN_IN_REGISTERS (the paper's k = 3) without the kNN path of larger k (``small_k``
    of :func:`flockpipe.neighbours.verlet_scan`) or with it. Each copy holds one neighbour
    search only: with the cell list's code in it, the Verlet loop makes whole 100-robot runs
    about 8 % slower.
    """
    if use_cells:
        return _gather_robots(
            flock, i0, block, grid, lists, work, buf, ks, prm, metrics, mc, md, True, False
        )
    if ks.size and ks[-1] > KNN_IN_REGISTERS:
        return _gather_robots(
            flock, i0, block, grid, lists, work, buf, ks, prm, metrics, mc, md, False, False
        )
    return _gather_robots(
        flock, i0, block, grid, lists, work, buf, ks, prm, metrics, mc, md, False, True
    )


@nb.njit(inline="always")
def _gather_robots(
    flock, i0, block, grid, lists, work, buf, ks, prm, metrics, mc, md, cells, small_k
):
    """:func:`gather_block` for literal ``cells`` (the cell list, else the Verlet lists) and
    ``small_k``. Every tuple is unpacked here, once per block (see
    :func:`flockpipe.neighbours.cell_scan`)."""
    x, y = flock.x, flock.y
    n = x.size
    kmax = ks[-1] if ks.size else 0
    D, eps, range2 = prm.gains.D, prm.eps, prm.range2
    cand, start = lists.cand, lists.start
    cell, ncx, ncy, _, cstart, order, xs, ys = grid
    nbr, knn, nd2 = work.nbr, work.knn, work.nd2
    dxs, dys, seg = buf.dxs, buf.dys, buf.seg
    count = 0
    i1 = i0
    while i1 < n and count < block:
        seg[ix(i1)] = count
        if cells:
            m = cell_scan(
                x, y, i1, cell, ncx, ncy, cstart, order, xs, ys, range2, work, dxs, dys, count
            )
            if kmax <= m:
                filled = knn_of_neighbours(nd2, m, knn, kmax)
            else:
                filled = knn_ring(x, y, i1, grid, kmax, knn)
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
    g = prm.gains
    mx, my = migration_vector(x, y, ref, g.k_mig, g.k_nav)
    gain, dt = prm.motor_gain, prm.dt
    if kin:
        xx, xy = body_target(fx, fy, c, s, mx, my)
        vl, vr = wheel_speeds(xx, xy, g.k_u, g.k_w, g.axle, g.v_max)
        return diff_drive_arc(x, y, th, c, s, gain * vl, gain * vr, g.axle, dt)
    xx, xy = body_target(fx, fy, 1.0, 0.0, mx, my)
    vx, vy = holonomic_velocity(xx, xy, g.k_u, g.v_max)
    nth = math.atan2(vy, vx) if vx != 0.0 or vy != 0.0 else th
    return x + gain * vx * dt, y + gain * vy * dt, nth, 1.0, 0.0


@nb.njit(error_model="numpy")
def move_block(i0, i1, buf, ctl, flock, kin, ref, prm, new):
    """Robots i0 .. i1 - 1 of a block of the :class:`Flock`: each one's mean flocking term from
    its readings' terms (the :class:`Readings` buf, as from :func:`gather_block` and
    :func:`_flocking_terms`), then its move (:func:`_robot_move`) into the :class:`Flock` new;
    ``ctl`` is the :class:`MoveWork` of :func:`_move_work`.

    Each stage is a pass over the block's robots of its own: the sums, so that the robots' sums
    overlap (and the function is not inlined, which makes whole runs of `flockpipe bench` 3 to
    5 % faster); with kinematics the bearings of the targets (atan2, a libm call), then the wheel
    speeds and arcs in one vectorised pass (Taylor polynomials for the cosine and sine of the
    turn), then the rare robots that turned by more than SMALL_ANGLE redone by
    :func:`_robot_move`: every robot moves as :func:`_robot_move` moves it, to the last bit.
    """
    fxs, fys, xxs, als, dths = ctl.fx, ctl.fy, ctl.xx, ctl.alpha, ctl.dth
    seg, tx, ty = buf.seg, buf.tx, buf.ty
    x, y, th, cth, sth = flock
    nx, ny, nth, ncth, nsth = new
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
    g = prm.gains
    k_u, k_w, k_mig, k_nav = g.k_u, g.k_w, g.k_mig, g.k_nav
    axle, v_max, gain, dt = g.axle, g.v_max, prm.motor_gain, prm.dt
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
def _readings(cap, n):
    """The :class:`Readings` of a block of up to ``cap`` readings in a flock of n robots."""
    return Readings(
        np.empty(cap), np.empty(cap), np.empty(n + 1, np.int64), np.empty(2 * cap),
        np.empty(cap), np.empty(cap),
    )  # fmt: skip


@nb.njit(cache=True)
def _move_work(n):
    """The :class:`MoveWork` of :func:`move_block` for n robots (uninitialised)."""
    return MoveWork(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))


@nb.njit(cache=True, error_model="numpy")
def _run(pose0, state, n_steps, kin, traj, prm, ks, mc_out, md_out, pose_out, record, use_cells,
         block):  # fmt: skip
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
    :class:`TrajectoryParams`, ``prm`` the :class:`Params`; ``ks`` the k of the metrics (K,),
    ascending; mc_out, md_out (S+1, K) get M_c,k and M_d,k of every step. ``record``: whether
    poses are written; ``use_cells``: the cell list instead of the Verlet lists; ``block``:
    readings per block (at least 1).
    """
    dt = prm.dt
    n = pose0.shape[0]
    th = pose0[:, 2].copy()
    flock = Flock(pose0[:, 0].copy(), pose0[:, 1].copy(), th, np.cos(th), np.sin(th))
    new = Flock(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))
    kmax = ks[-1] if ks.size else 0
    work = scratch(n, kmax)
    buf = _readings(block + n, n)
    ctl = _move_work(n)
    order = np.empty(n, np.int64)
    xs = np.empty(n)
    ys = np.empty(n)
    r_w = math.sqrt(prm.range2)
    grid = build_grid(flock.x, flock.y, r_w, 1, order, xs, ys)  # one cell until the first step
    lists = verlet_lists(1 if use_cells else n)
    for step in range(n_steps + 1):
        x, y = flock.x, flock.y
        if record:
            pose_out[step, :, 0] = x
            pose_out[step, :, 1] = y
            pose_out[step, :, 2] = flock.th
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
                flock, i0, block, use_cells, grid, lists, work, buf, ks, prm, kmax > 0, mc, md
            )
            if not last:
                fill_normal_pairs(state, buf.nrm[: 2 * count])
                _flocking_terms(buf, count, prm)
                move_block(i0, i1, buf, ctl, flock, kin, ref, prm, new)
            i0 = i1
        mc /= n
        md /= n
        if last:
            break
        flock, new = new, flock


@nb.njit(cache=True, parallel=True)
def _run_batch(poses0, states, n_steps, kin, traj, prm, ks, mc, md, poses, record, use_cells,
               block):  # fmt: skip
    """Independent runs of :func:`_run`, in parallel over runs when numba has several threads.

    numba's parallel loop takes no tuple inside a tuple: ``prm`` crosses it as scalars and is
    put together again inside."""
    (D, z_min, k_u, k_w, k_mig, k_nav, axle, v_max), motor_gain, dt, range2, sig_r, sig_b, eps = prm
    for r in nb.prange(poses0.shape[0]):
        g = Gains(D, z_min, k_u, k_w, k_mig, k_nav, axle, v_max)
        p = Params(g, motor_gain, dt, range2, sig_r, sig_b, eps)
        _run(
            poses0[r], states[r], n_steps, kin, traj, p, ks, mc[r], md[r], poses[r], record,
            use_cells, block,
        )  # fmt: skip


def use_cell_list(n_robots: int, neighbours: str = "auto") -> bool:
    """Whether a flock of ``n_robots`` runs on the cell list: ``auto`` from CELL_LIST_MIN_N on."""
    if neighbours not in NEIGHBOUR_MODES:
        raise ValueError(f"neighbours must be one of {NEIGHBOUR_MODES}, got {neighbours!r}")
    return neighbours == "cells" or (neighbours == "auto" and n_robots >= CELL_LIST_MIN_N)


def _check_block(block: int) -> int:
    if isinstance(block, bool) or not isinstance(block, (int, np.integer)) or block < 1:
        raise ValueError(f"block must be a positive number of readings, got {block!r}")
    return int(block)


def run_arrays(
    scenario: Scenario,
    poses0: np.ndarray,
    states: np.ndarray,
    *,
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
        poses0, states.copy(), steps, kinematics, traj, prm, karr, mc, md, poses, record_traj,
        use_cell_list(n_rob, neighbours), _check_block(block),
    )  # fmt: skip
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
        s.scenario,
        poses0,
        states,
        kinematics=s.kinematics,
        record_traj=s.record_traj,
        ks=s.ks,
        neighbours=s.neighbours,
    )
    meta = with_run_fields(s.metadata, seed=seed, runs=n_runs)
    return Runs(mc, md, s.ks, s.scenario.dt, meta, poses)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, **options: Any) -> Result:
    """uM-A's run set as tables: :func:`run` of :func:`setup` (whose keywords ``options`` are)."""
    return result(run(setup(scenario, n_robots, **options), n_runs, seed))
