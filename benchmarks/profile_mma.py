"""Where uM-A's time goes: its step replayed on recorded poses, one stage added at a time.

Stages (cumulative), each built from the very functions the uM-A kernel calls:
``neighbours`` (neighbours within R_w and the k nearest: Verlet lists below CELL_LIST_MIN_N, the
cell list above), ``metrics`` (+ M_c,k, M_d,k of eqs. 3-4), ``noise`` (+ the aggregated sensor:
two normal draws and a rotation per reading, in the common frame), ``controller`` (+ flocking
terms, one rotation into the body frame, wheel speeds and the differential-drive arc). The
difference between consecutive stages is the cost of the stage added.
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from flockpipe.control import body_target, flocking_term, wheel_speeds
from flockpipe.kinematics import diff_drive_arc
from flockpipe.metrics import accumulate_knn
from flockpipe.models.absolute import kernel_params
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
from flockpipe.scenario import Scenario
from flockpipe.sensing import aggregated_reading

STAGES = ("neighbours", "metrics", "noise", "controller")


@nb.njit(cache=True)
def _replay(poses, level, use_cells, ks, state, range2, eps, prm):
    D, z_min, k_u, k_w, k_mig, axle, v_max, _, dt, sig_r, sig_b = prm
    n = poses.shape[2]
    nbr = np.empty(n, np.int64)
    work = scratch(n)
    knn = np.empty(ks[-1])
    rx = np.empty(n)
    ry = np.empty(n)
    order = np.empty(n, np.int64)
    xs = np.empty(n)
    ys = np.empty(n)
    r_w = math.sqrt(range2)
    grid = build_grid(poses[0, 0], poses[0, 1], r_w, 1, order, xs, ys)
    lists = verlet_lists(1 if use_cells else n)
    mc = np.zeros(ks.size)
    md = np.zeros(ks.size)
    sink = 0.0
    for step in range(poses.shape[0]):
        x = poses[step, 0]
        y = poses[step, 1]
        th = poses[step, 2]
        if use_cells:
            grid = build_grid(x, y, r_w, 4 * n + 16, order, xs, ys)
        else:
            lists, _ = refresh_verlet(x, y, r_w + VERLET_SKIN, VERLET_SKIN, lists)
        for i in range(n):
            if use_cells:
                m, f = gather(x, y, i, grid, range2, ks[-1], knn, nbr, work)
            else:
                m, f = gather_verlet(x, y, i, lists, range2, ks[-1], knn, nbr, work)
            sink += m
            if level >= 1:
                for q in range(f):
                    knn[q] = math.sqrt(knn[q])
                accumulate_knn(knn, ks, D, eps, mc, md)
            if level >= 2:
                for q in range(m):
                    j = nbr[q]
                    rx[q], ry[q] = aggregated_reading(x[j] - x[i], y[j] - y[i], sig_r, sig_b, state)
                sink += rx[0]
            if level >= 3:
                fx = 0.0
                fy = 0.0
                for q in range(m):
                    tx, ty = flocking_term(
                        rx[q], ry[q], math.sqrt(rx[q] * rx[q] + ry[q] * ry[q]), D, z_min
                    )
                    fx += tx
                    fy += ty
                c = math.cos(th[i])  # the kernel keeps these from the previous step's arc
                s = math.sin(th[i])
                xx, xy = body_target(fx / max(m, 1), fy / max(m, 1), c, s, 0.1, 0.1, k_mig)
                vl, vr = wheel_speeds(xx, xy, k_u, k_w, axle, v_max)
                a, b, t, c1, s1 = diff_drive_arc(x[i], y[i], th[i], c, s, vl, vr, axle, dt)
                sink += a + b + t + c1 + s1
    return sink + mc[0] + md[0]


def stage_times(scenario: Scenario, poses: np.ndarray, use_cells: bool, repeat: int = 3):
    """Best seconds of each cumulative stage on recorded poses (S+1, N, 3) of one run."""
    frames = np.ascontiguousarray(poses.transpose(0, 2, 1))
    ks = np.asarray(scenario.ks, dtype=np.int64)
    fixed = (scenario.sensing.range**2, scenario.eps, kernel_params(scenario))
    out = {}
    for level, name in enumerate(STAGES):
        state = kernel_states(1, "profile", n_runs=1)[0].copy()
        _replay(frames[:2], level, use_cells, ks, state, *fixed)
        best = math.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            _replay(frames, level, use_cells, ks, state, *fixed)
            best = min(best, time.perf_counter() - t0)
        out[name] = best
    return out
