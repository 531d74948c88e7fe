"""Where uM-A's time goes: its step replayed on recorded poses, one stage added at a time.

Stages (cumulative), each built from the very functions the uM-A kernel calls, in blocks of
robots as the kernel takes them: ``neighbours`` (neighbours within R_w with their offsets and
the k nearest: Verlet lists below CELL_LIST_MIN_N, the cell list above), ``metrics`` (+ M_c,k,
M_d,k of eqs. 3-4), ``noise`` (+ the block's normal draws, two per reading), ``terms`` (+ the
vectorised pass of noisy readings and flocking terms, eq. 2), ``controller`` (+ each robot's sum
of its terms, one rotation into the body frame, wheel speeds and the differential-drive arc;
without kinematics, ``kin=False``, the holonomic move of uM-A without kinematics instead).
The difference between consecutive stages is the cost of the stage added.
"""

from __future__ import annotations

import functools
import math
import time

import numba as nb
import numpy as np

from flockpipe.models.absolute import (
    READING_BLOCK,
    Flock,
    _flocking_terms,
    _move_work,
    _readings,
    gather_block,
    kernel_params,
    move_block,
)
from flockpipe.neighbours import (
    VERLET_SKIN,
    build_grid,
    refresh_verlet,
    scratch,
    verlet_lists,
)
from flockpipe.rng import fill_normal_pairs, kernel_states
from flockpipe.scenario import Scenario

STAGES = ("neighbours", "metrics", "noise", "terms", "controller")


@functools.cache
def _replay(level: int, kin: bool = True):
    """The step replayed up to stage ``level``, compiled for that stage: the level is a
    constant of the compiled code (as a runtime flag it would leave every stage's code in the
    loop, and the full replay of a 100-robot run would take 30 % longer than the run itself);
    so is ``kin``, the move with (differential drive) or without kinematics (holonomic)."""

    ref = (0.1, 0.1, 0.0, 0.0)  # a reference state (v_ref, p_ref) of the figure eight's size

    @nb.njit(error_model="numpy")
    def replay(poses, use_cells, ks, state, prm):
        n = poses.shape[2]
        work = scratch(n, ks[-1])
        buf = _readings(READING_BLOCK + n, n)
        buf.tx[:] = 0.0
        buf.ty[:] = 0.0
        buf.nrm[:] = 0.0
        ctl = _move_work(n)
        new = Flock(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))
        order = np.empty(n, np.int64)
        xs = np.empty(n)
        ys = np.empty(n)
        r_w = math.sqrt(prm.range2)
        grid = build_grid(poses[0, 0], poses[0, 1], r_w, 1, order, xs, ys)
        lists = verlet_lists(1 if use_cells else n)
        mc = np.zeros(ks.size)
        md = np.zeros(ks.size)
        sink = 0.0
        for step in range(poses.shape[0]):
            x = poses[step, 0]
            y = poses[step, 1]
            # the kernel keeps cos, sin of the headings from the previous step's arc
            flock = Flock(x, y, poses[step, 2], poses[step, 3], poses[step, 4])
            if use_cells:
                grid = build_grid(x, y, r_w, 4 * n + 16, order, xs, ys)
            else:
                lists, _ = refresh_verlet(x, y, r_w + VERLET_SKIN, VERLET_SKIN, lists)
            i0 = 0
            while i0 < n:
                i1, count = gather_block(
                    flock, i0, READING_BLOCK, use_cells, grid, lists, work, buf, ks, prm,
                    level >= 1, mc, md,
                )  # fmt: skip
                if level >= 2:
                    fill_normal_pairs(state, buf.nrm[: 2 * count])
                if level >= 3:
                    _flocking_terms(buf, count, prm)
                if level >= 4:
                    move_block(i0, i1, buf, ctl, flock, kin, ref, prm, new)
                    sink += new.x[i0] + new.y[i0] + new.th[i0] + new.cth[i0] + new.sth[i0]
                sink += count + buf.nrm[0] + buf.tx[0]
                i0 = i1
        return sink + mc[0] + md[0]

    return replay


def replayer(scenario: Scenario, poses: np.ndarray, use_cells: bool):
    """A function ``(level, kin) -> CPU seconds`` of one replay of the step up to stage
    ``level`` on recorded poses (S+1, N, 3) of one run (their headings' cosines and sines
    computed beforehand, as the kernel keeps them), compiled before it is first timed."""
    frames = poses.transpose(0, 2, 1)
    frames = np.ascontiguousarray(
        np.concatenate([frames, np.cos(frames[:, 2:3]), np.sin(frames[:, 2:3])], axis=1)
    )
    ks = np.asarray(scenario.ks, dtype=np.int64)
    prm = kernel_params(scenario)
    state = kernel_states(1, "profile", n_runs=1)[0].copy()

    def replay(level: int, kin: bool = True) -> float:
        step = _replay(level, kin)
        step(frames[:2], use_cells, ks, state, prm)  # compiled (once), then timed
        t0 = time.process_time()
        step(frames, use_cells, ks, state, prm)
        return time.process_time() - t0

    return replay


def stage_times(
    scenario: Scenario, poses: np.ndarray, use_cells: bool, repeat: int = 3, kin: bool = True
):
    """Best CPU seconds of each cumulative stage on recorded poses (S+1, N, 3) of one run
    (:func:`replayer`), over ``repeat`` rounds of all stages; ``kin``: the move with
    kinematics (uM-A) or without."""
    replay = replayer(scenario, poses, use_cells)
    # rounds outside, stages inside: the machine's speed drifts over seconds, and a slow spell
    # then costs every stage of a round alike instead of one stage all its repeats
    out = dict.fromkeys(STAGES, math.inf)
    for _ in range(repeat):
        for level, name in enumerate(STAGES):
            out[name] = min(out[name], replay(level, kin))
    return out
