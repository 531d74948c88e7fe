"""The cell list (neighbours.py) finds what all pairs find; uM-A gives the same numbers on both."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flockpipe.metrics import metrics_of_positions
from flockpipe.models.absolute import run_arrays, simulate, use_cell_list
from flockpipe.neighbours import (
    VERLET_SKIN,
    gather_verlet,
    neighbours_of,
    refresh_verlet,
    scratch,
    verlet_lists,
)
from flockpipe.rng import kernel_states
from flockpipe.scenario import Scenario

R_W = 1.5


def brute_force(xy: np.ndarray, r_w: float, kmax: int):
    d = np.linalg.norm(xy[:, None, :] - xy[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    return [(np.flatnonzero(row <= r_w), np.sort(row)[:kmax]) for row in d]


def offsets(n: int):
    """Room for one robot's neighbour offsets (dxs, dys, first index) of a gather."""
    return np.empty(n), np.empty(n), 0


def assert_same(xy: np.ndarray, kmax: int) -> None:
    expected = brute_force(xy, R_W, kmax)
    for cells in (False, True):
        got = neighbours_of(xy[:, 0], xy[:, 1], R_W, kmax, cells=cells)
        for (e_idx, e_knn), (g_idx, g_knn) in zip(expected, got, strict=True):
            np.testing.assert_array_equal(g_idx, e_idx)
            np.testing.assert_allclose(g_knn, e_knn, rtol=1e-12)


def test_hand_computed_line():
    # robots at x = 0, 1, 2.5, 10 on a line: within 1.5 m: 0-1, 1-2.5 (exactly 1.5 m counts)
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [2.5, 0.0], [10.0, 0.0]])
    got = neighbours_of(xy[:, 0], xy[:, 1], R_W, 2, cells=True)
    assert [g[0].tolist() for g in got] == [[1], [0, 2], [1], []]
    np.testing.assert_allclose(got[3][1], [7.5, 9.0])  # kNN of the isolated robot: far rings
    np.testing.assert_allclose(got[0][1], [1.0, 2.5])


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(2, 120),
    spread=st.floats(0.5, 40.0),
    kmax=st.integers(1, 19),
    seed=st.integers(0, 2**31),
)
def test_cell_list_equals_all_pairs(n, spread, kmax, seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-spread, spread, size=(n, 2))
    assert_same(xy, min(kmax, n - 1))


@pytest.mark.parametrize("seed, kmax", [(0, 3), (1, 3), (2, 1), (3, 4), (4, 6)])
def test_verlet_lists_follow_a_moving_flock(seed, kmax):
    """Robots moving up to 0.04 m a step: the Verlet lists give the all-pairs answer every
    step, are reused between rebuilds, and are rebuilt once someone moved skin / 2. kmax up
    to KNN_IN_REGISTERS = 4 takes the kNN kept in registers, 6 the buffer in memory."""
    rng = np.random.default_rng(seed)
    n = 60
    xy = rng.uniform(-3.0, 3.0, size=(n, 2))
    xy[:20] *= 0.2  # a dense core: more than the 32 candidates a robot gets at first
    lists = verlet_lists(n)
    work = scratch(n, kmax)
    rebuilds = []
    for _ in range(40):
        x, y = xy[:, 0].copy(), xy[:, 1].copy()
        lists, rebuilt = refresh_verlet(x, y, R_W + VERLET_SKIN, VERLET_SKIN, lists)
        rebuilds.append(rebuilt)
        for i, (e_idx, e_knn) in enumerate(brute_force(xy, R_W, kmax)):
            m, f = gather_verlet(x, y, i, lists, R_W**2, kmax, work, *offsets(n))
            np.testing.assert_array_equal(work.nbr[:m], e_idx)
            np.testing.assert_allclose(np.sqrt(work.knn[:f]), e_knn, rtol=1e-12)
        step = rng.uniform(0.0, 0.04, size=(n, 1))
        ang = rng.uniform(0.0, 2 * np.pi, size=(n, 1))
        xy = xy + step * np.hstack([np.cos(ang), np.sin(ang)])
    assert rebuilds[0] and 1 < sum(rebuilds) < len(rebuilds)


def test_verlet_lists_grow_for_a_crowd():
    rng = np.random.default_rng(5)
    xy = rng.uniform(0.0, 1.0, size=(80, 2))  # everybody sees everybody: 80 x 79 candidates
    lists = verlet_lists(80)
    before = lists.cand.size
    lists, rebuilt = refresh_verlet(xy[:, 0], xy[:, 1], R_W + VERLET_SKIN, VERLET_SKIN, lists)
    assert rebuilt and before < 80 * 79 <= lists.cand.size
    work = scratch(80, 5)
    for i, (e_idx, e_knn) in enumerate(brute_force(xy, R_W, 5)):
        m, f = gather_verlet(xy[:, 0], xy[:, 1], i, lists, R_W**2, 5, work, *offsets(80))
        np.testing.assert_array_equal(work.nbr[:m], e_idx)
        np.testing.assert_allclose(np.sqrt(work.knn[:f]), e_knn, rtol=1e-12)


def test_verlet_kNN_of_a_robot_with_few_neighbours():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [9.0, 0.0], [20.0, 0.0]])
    lists = verlet_lists(4)
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    lists, _ = refresh_verlet(x, y, R_W + VERLET_SKIN, VERLET_SKIN, lists)
    work = scratch(4, 3)
    m, f = gather_verlet(x, y, 0, lists, R_W**2, 3, work, *offsets(4))
    assert (m, f) == (1, 3)
    np.testing.assert_allclose(np.sqrt(work.knn), [1.0, 9.0, 20.0])


def test_clustered_flock_with_outliers():
    rng = np.random.default_rng(3)
    core = rng.normal(0.0, 1.0, size=(300, 2))
    far = np.array([[50.0, 50.0], [-80.0, 3.0], [51.0, 50.0]])
    assert_same(np.vstack([core, far]), 10)


def test_many_cells_grow_cell_side():
    # a few robots spread over a huge box: the cell side grows beyond R_w, results unchanged
    xy = np.array([[0.0, 0.0], [1000.0, 0.0], [0.0, 1000.0], [1000.5, 0.3], [0.2, 0.1]])
    assert_same(xy, 2)


@pytest.mark.parametrize("kinematics", [True, False])
def test_mma_cells_bit_identical_to_all_pairs(kinematics):
    scen = Scenario().with_(n_steps=60, ks=(1, 3, 5))
    a = simulate(scen, 60, 2, 11, kinematics=kinematics, neighbours="all")
    b = simulate(scen, 60, 2, 11, kinematics=kinematics, neighbours="cells")
    assert a.metrics.equals(b.metrics)
    assert a.traj.equals(b.traj)


@pytest.mark.parametrize("mode", ["all", "cells"])
@pytest.mark.parametrize("ks", [(3,), (3, 5)])
@pytest.mark.parametrize("spread", [3.0, 6.0])
def test_mma_metrics_match_positions(mode, ks, spread):
    """The per-step metrics of the fused kernel equal metrics_of_positions of the recorded poses,
    for the kNN kept in registers (k = 3) and in memory (k = 5), and for sparse flocks whose
    robots have fewer than k neighbours within R_w (the kNN completed from all robots)."""
    scen = Scenario().with_(n_steps=20, ks=ks)
    n = 30
    poses0 = np.random.default_rng(0).uniform(-spread, spread, size=(1, n, 3))
    xy = poses0[0, :, :2]
    within = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) <= R_W
    assert (within.sum(axis=1) - 1 < 3).any()  # some robot completes its kNN from all robots
    mc, md, poses = run_arrays(scen, poses0, kernel_states(1, "t", n_runs=1), neighbours=mode)
    for step in (0, 7, 20):
        emc, emd = metrics_of_positions(poses[0, step, :, :2], ks, 0.6, scen.eps)
        np.testing.assert_allclose(mc[0, step], emc, rtol=1e-12)
        np.testing.assert_allclose(md[0, step], emd, rtol=1e-12)


def test_neighbour_mode_choice():
    assert not use_cell_list(100)
    assert use_cell_list(10_000)
    assert use_cell_list(4, "cells")
    assert not use_cell_list(10_000, "all")
    with pytest.raises(ValueError):
        use_cell_list(10, "kdtree")


def test_crowd_beyond_rank_sort():
    # 150 robots inside R_w of each other: neighbour lists longer than the rank-sort limit
    xy = np.random.default_rng(5).uniform(0.0, 1.0, size=(150, 2))
    assert_same(xy, 19)
