"""Neighbour search of uM-A: Verlet lists for flocks up to a few thousand robots
(``absolute.CELL_LIST_MIN_N``), and for larger flocks a uniform cell list (grid of square cells
of side h >= R_w).

Every robot within R_w of robot i lies in the 3 x 3 block of cells around i's cell, so a step of
uM-A costs O(N) instead of O(N^2) once the flock is larger than a few cells. The k nearest
neighbours of the metrics (eqs. 3, 4) are searched ring by ring around the robot's cell until
the k-th distance found is no larger than the distance to any cell not yet searched: the result is
exactly the all-pairs one. Candidates of one cell are in ascending robot index (stable counting
sort), and :func:`gather` returns the neighbours within R_w sorted by index, with their offsets
appended to the caller's block of readings in that order, so a caller that draws noise per
neighbour in that order draws the same numbers as an all-pairs loop.

The Verlet lists (:func:`refresh_verlet`, :func:`verlet_scan`) keep, per robot, the robots
within R_w plus a skin, in index order, rebuilt by an all-pairs pass only when some robot has
moved half the skin: the same neighbours, in the same order, as :func:`gather_all`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from flockpipe.indexing import ix

# Cell side h = R_w times this factor: a robot of a cell two rings away is then strictly farther
# than R_w, even at the boundary (a robot at exactly R_w is a neighbour).
_CELL_MARGIN = 1.0 + 1e-9
# Neighbour lists longer than this are sorted by quicksort instead of by rank.
RANK_SORT_MAX = 64
# Up to this many nearest neighbours (the paper's k = 3) the kNN buffer lives in registers.
KNN_IN_REGISTERS = 3


class Grid(NamedTuple):
    """The cell list of a flock of N robots at one step (:func:`build_grid`)."""

    cell: np.ndarray  # (N,) int64: the cell of each robot, cy * ncx + cx
    ncx: int  # cells along x
    ncy: int  # cells along y
    h: float  # side of a cell [m], at least R_w
    start: np.ndarray  # (ncx * ncy + 1,) int64: offsets of the cells in ``order``
    order: np.ndarray  # (N,) int64: robot indices cell by cell, ascending inside a cell
    xs: np.ndarray  # (N,) positions x [m] in that order
    ys: np.ndarray  # (N,) and y


class VerletLists(NamedTuple):
    """Per robot, the robots within R_w + skin at the last build (:func:`refresh_verlet`)."""

    cand: np.ndarray  # int64: robot i's candidates cand[start[i]:start[i + 1]], ascending
    start: np.ndarray  # (N + 1,) int64: offsets of the robots' candidates in ``cand``
    x_ref: np.ndarray  # (N,) positions x [m] at the last build (inf before the first)
    y_ref: np.ndarray  # (N,) and y


class Scratch(NamedTuple):
    """Work arrays of one robot's neighbour search, reused robot after robot (:func:`scratch`)."""

    nbr: np.ndarray  # (N,) int64: the robot's neighbours within R_w, by index
    knn: np.ndarray  # (max(kmax, 1),): squared distances of its kmax nearest, ascending
    nd2: np.ndarray  # (N,) squared distances of its neighbours, in the order of ``nbr``
    d2buf: np.ndarray  # (N,) squared distances of one range of a cell list's candidates
    found: np.ndarray  # (N,) int64: its neighbours before sorting by index


@nb.njit(cache=True)
def build_grid(x, y, r_w, max_cells, order, xs, ys):
    """Counting sort of the robots into square cells of side >= R_w over their bounding box:
    the :class:`Grid`, which holds ``order`` and ``xs, ys`` (written in place).

    The side grows beyond R_w only if the box would need more than ``max_cells`` cells.
    """
    n = x.size
    x0 = x.min()
    y0 = y.min()
    wx = x.max() - x0
    wy = y.max() - y0
    h = r_w * _CELL_MARGIN
    if (wx / h + 1.0) * (wy / h + 1.0) > max_cells:
        h = max(h, math.sqrt((wx + h) * (wy + h) / max_cells) * _CELL_MARGIN)
    ncx = int(wx / h) + 1
    ncy = int(wy / h) + 1
    cell = np.empty(n, np.int64)
    start = np.zeros(ncx * ncy + 1, np.int64)
    for i in range(n):
        cx = min(int((x[i] - x0) / h), ncx - 1)
        cy = min(int((y[i] - y0) / h), ncy - 1)
        c = cy * ncx + cx
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    for i in range(n):
        c = cell[i]
        k = fill[c]
        order[k] = i
        xs[k] = x[i]
        ys[k] = y[i]
        fill[c] = k + 1
    return Grid(cell, ncx, ncy, h, start, order, xs, ys)


@nb.njit(inline="always")
def knn_insert(out, filled, kmax, d):
    """Insert d into the ascending buffer out[:filled] of the kmax smallest; returns filled."""
    if filled == kmax and d >= out[kmax - 1]:
        return filled
    pos = filled if filled < kmax else kmax - 1
    while pos > 0 and out[pos - 1] > d:
        if pos < kmax:
            out[pos] = out[pos - 1]
        pos -= 1
    out[pos] = d
    return filled + 1 if filled < kmax else filled


@nb.njit(inline="always")
def _within(xi, yi, i, a, b, order, xs, ys, range2, d2buf, nbr, nd2, m):
    """Append the candidates order[a:b] within R_w of (xi, yi), other than robot i, to nbr / nd2.

    Two passes: squared distances of the whole range (a loop the compiler vectorises), then a
    branch-free compaction. Returns the new count m.
    """
    for k in range(a, b):
        dx = xs[k] - xi
        dy = ys[k] - yi
        d2buf[k - a] = dx * dx + dy * dy
    for k in range(a, b):
        j = order[k]
        d2 = d2buf[k - a]
        nbr[m] = j
        nd2[m] = d2
        m += (d2 <= range2) & (j != i)
    return m


@nb.njit(inline="always")
def _knn_scan(xi, yi, i, a, b, order, xs, ys, knn, filled, kmax):
    """kNN insertion of the squared distances of the candidates order[a:b] (robot i skipped)."""
    for k in range(a, b):
        if order[k] != i:
            dx = xs[k] - xi
            dy = ys[k] - yi
            filled = knn_insert(knn, filled, kmax, dx * dx + dy * dy)
    return filled


@nb.njit(inline="always")
def _rank_sort(src, dst, m):
    """dst[:m] = src[:m] in ascending order, for distinct values: each goes to its rank.

    O(m^2) but branch-free and vectorised, faster than insertion sort for the ~20 neighbours
    of a robot gathered from nine cells; crowds of more than RANK_SORT_MAX use quicksort.
    """
    if m > RANK_SORT_MAX:
        dst[:m] = np.sort(src[:m])
        return
    for p in range(m):
        v = src[p]
        r = 0
        for q in range(m):
            r += src[q] < v
        dst[r] = v


@nb.njit(inline="always")
def _insert3(b0, b1, b2, d):
    """d carried through the sorted b0 <= b1 <= b2 by min / max: branch-free insertion
    (distances arrive in random order, so a branching insertion mispredicts often). Three
    registers, not four: each one costs two of the loop's instructions per candidate."""
    b0, d = min(b0, d), max(b0, d)
    b1, d = min(b1, d), max(b1, d)
    return b0, b1, min(b2, d)


@nb.njit(inline="always")
def _store_knn(knn, kmax, b0, b1, b2):
    """The first kmax (<= KNN_IN_REGISTERS) of b0 .. b2 into knn."""
    for p, b in enumerate((b0, b1, b2)):
        if p < kmax:
            knn[p] = b


@nb.njit(inline="always")
def knn_of_neighbours(nd2, m, knn, kmax):
    """The kmax nearest from the neighbours within R_w, which hold them whenever m >= kmax.

    Branch-free insertion (:func:`_insert3`); up to KNN_IN_REGISTERS nearest the buffer is
    three scalars instead of an array in memory.
    """
    if kmax <= KNN_IN_REGISTERS:
        b0 = b1 = b2 = np.inf
        for q in range(m):
            b0, b1, b2 = _insert3(b0, b1, b2, nd2[q])
        _store_knn(knn, kmax, b0, b1, b2)
        return min(m, kmax)
    for p in range(kmax):
        knn[p] = np.inf
    for q in range(m):
        d = nd2[q]
        for p in range(kmax):
            b = knn[p]
            knn[p] = min(b, d)
            d = max(b, d)
    return min(m, kmax)


@nb.njit(cache=True)
def scratch(n, kmax):
    """The :class:`Scratch` of :func:`gather`, :func:`gather_all` and :func:`gather_verlet`
    for a flock of n robots and the kmax nearest (uninitialised)."""
    return Scratch(
        np.empty(n, np.int64), np.empty(max(kmax, 1)), np.empty(n), np.empty(n),
        np.empty(n, np.int64),
    )  # fmt: skip


@nb.njit(inline="always")
def cell_scan(x, y, i, cell, ncx, ncy, start, order, xs, ys, range2, work, dxs, dys, off):
    """Robot i's neighbours within R_w from the 3 x 3 cells around its own (the fields of a
    :class:`Grid`, and ``work`` a :class:`Scratch`): sorted by index into work.nbr, their
    squared distances into work.nd2 and their offsets into dxs, dys from off on. Returns their
    number m.

    The kNN follow from nd2 when m >= kmax (:func:`knn_of_neighbours`), else from
    :func:`knn_ring`, as in :func:`gather`. The grid comes as its fields: a caller's loop over
    robots unpacks it once, as unpacking it per robot (as :func:`gather`, for one robot, does)
    costs atomic reference-count updates (see :func:`verlet_scan`); without them a step of a
    10,000-robot flock on the cell list is 15 % faster.
    """
    nbr, nd2, d2buf, found = work.nbr, work.nd2, work.d2buf, work.found
    xi = x[i]
    yi = y[i]
    ci = cell[i]
    cx = ci % ncx
    cy = ci // ncx
    m = 0
    for gy in range(max(cy - 1, 0), min(cy + 2, ncy)):
        row = gy * ncx
        a = start[row + max(cx - 1, 0)]
        b = start[row + min(cx + 2, ncx)]
        m = _within(xi, yi, i, a, b, order, xs, ys, range2, d2buf, found, nd2, m)
    _rank_sort(found, nbr, m)
    for q in range(m):
        j = nbr[q]
        dxs[off + q] = x[j] - xi
        dys[off + q] = y[j] - yi
    return m


@nb.njit
def knn_ring(x, y, i, grid, kmax, knn):
    """The exact kmax nearest of robot i when fewer than kmax lie within R_w: the search grows
    ring by ring of cells of the :class:`Grid` while a closer robot could lie outside the block
    searched. Returns how many it filled (kmax unless the flock has fewer other robots)."""
    cell, ncx, ncy, h, start, order, xs, ys = grid
    xi = x[i]
    yi = y[i]
    ci = cell[i]
    cx = ci % ncx
    cy = ci // ncx
    filled = 0
    r = 0
    while True:
        for gy in range(cy - r, cy + r + 1):
            if gy < 0 or gy >= ncy:
                continue
            row = gy * ncx
            if gy == cy - r or gy == cy + r:
                a = start[row + max(cx - r, 0)]
                b = start[row + min(cx + r + 1, ncx)]
                filled = _knn_scan(xi, yi, i, a, b, order, xs, ys, knn, filled, kmax)
            else:
                for gx in (cx - r, cx + r):
                    if 0 <= gx < ncx:
                        a = start[row + gx]
                        b = start[row + gx + 1]
                        filled = _knn_scan(xi, yi, i, a, b, order, xs, ys, knn, filled, kmax)
        # every robot outside the block of radius r is farther than r h from robot i
        if filled == kmax and knn[kmax - 1] <= (r * h) ** 2:
            break
        if cx - r <= 0 and cy - r <= 0 and cx + r >= ncx - 1 and cy + r >= ncy - 1:
            break
        r += 1
    return filled


@nb.njit(cache=True)
def gather(x, y, i, grid, range2, kmax, work, dxs, dys, off):
    """Neighbours of robot i within R_w, sorted by index, into work.nbr, their offsets
    x_j - x_i, y_j - y_i into dxs, dys from index off on, and the sorted squared distances of
    its kmax nearest robots into work.knn (``grid`` a :class:`Grid`, ``work`` a
    :class:`Scratch`): :func:`cell_scan`, then the kNN from the neighbours or, with fewer than
    kmax within R_w, :func:`knn_ring`; the kNN are exact. Returns (neighbours, kNN filled)."""
    cell, ncx, ncy, _, start, order, xs, ys = grid
    m = cell_scan(x, y, i, cell, ncx, ncy, start, order, xs, ys, range2, work, dxs, dys, off)
    if kmax <= m:
        return m, knn_of_neighbours(work.nd2, m, work.knn, kmax)
    return m, knn_ring(x, y, i, grid, kmax, work.knn)


@nb.njit(cache=True)
def gather_all(x, y, i, ident, range2, kmax, work):
    """All-pairs version of :func:`gather` (offsets aside): one pass over every robot in index
    order.

    ``ident`` is ``arange(N)``: the whole flock is one cell, already in index order.
    """
    nbr, knn, nd2, d2buf = work.nbr, work.knn, work.nd2, work.d2buf
    m = _within(x[i], y[i], i, 0, x.size, ident, x, y, range2, d2buf, nbr, nd2, 0)
    if kmax == 0 or m >= kmax:
        return m, knn_of_neighbours(nd2, m, knn, kmax)
    return m, _knn_scan(x[i], y[i], i, 0, x.size, ident, x, y, knn, 0, kmax)


# --- Verlet lists (all-pairs mode): candidates within R_w + skin, rebuilt only when needed --------
#
# A robot that was farther than R_w + skin from robot i at the last build cannot have come within
# R_w while no robot has moved more than skin / 2 since: the lists are exact, and one all-pairs
# pass every few steps replaces one per step. Robots move at most v_max T = 0.04 m per period;
# flocks move much slower than that: with a skin of 0.3 m a 100-robot run of 2400 steps on the
# figure eight rebuilds its lists about 170 times, and a robot's list holds about 1.3 times its
# neighbours.
VERLET_SKIN = 0.3


@nb.njit(cache=True)
def verlet_lists(n):
    """Empty :class:`VerletLists` of n robots, built on the first refresh."""
    start = np.zeros(n + 1, np.int64)
    return VerletLists(
        np.empty(32 * n + 1, np.int64), start, np.full(n, np.inf), np.full(n, np.inf)
    )


@nb.njit(cache=True)
def refresh_verlet(x, y, reach, skin, lists):
    """Rebuild the :class:`VerletLists` if some robot moved more than skin / 2 since the last
    build: robot i's candidates are then the robots j != i within ``reach`` = R_w + skin.

    Returns (lists, rebuilt): the candidate array grows (doubling) when a build needs more room.
    """
    cand, start, x_ref, y_ref = lists
    n = x.size
    worst = 0.0
    for i in range(n):
        dx = x[i] - x_ref[i]
        dy = y[i] - y_ref[i]
        worst = max(worst, dx * dx + dy * dy)
    if 4.0 * worst <= skin * skin:
        return lists, False
    reach2 = reach * reach
    pos = 0
    for i in range(n):
        if cand.size - pos < n:
            grown = np.empty(2 * cand.size + n, np.int64)
            grown[:pos] = cand[:pos]
            cand = grown
        start[i] = pos
        xi = x[i]
        yi = y[i]
        for j in range(n):
            dx = x[j] - xi
            dy = y[j] - yi
            cand[ix(pos)] = j
            pos += (dx * dx + dy * dy <= reach2) & (j != i)
    start[n] = pos
    x_ref[:] = x
    y_ref[:] = y
    return VerletLists(cand, start, x_ref, y_ref), True


@nb.njit(inline="always")
def verlet_scan(x, y, i, cand, start, range2, kmax, knn, nbr, nd2, dxs, dys, off, small_k):
    """Robot i's Verlet candidates cand[start[i]:start[i + 1]]: its neighbours within R_w in
    index order into nbr, their offsets into dxs, dys from off on (room for the whole list),
    and the KNN_IN_REGISTERS nearest of them into knn; unless ``small_k`` (a literal: a caller
    that knows kmax <= KNN_IN_REGISTERS compiles a loop without the store) also their squared
    distances into nd2. Returns the number of neighbours m.

    The kNN are complete when :func:`knn_done`; otherwise :func:`knn_rest` completes them.
    That branch belongs to the caller's loop over robots, not to this inlined function: inside
    it, the out-of-line call keeps numba from pruning the reference counts of the arrays passed
    in, six atomic updates per robot, which make the neighbour loop of a 100-robot flock about
    45 % slower.
    """
    xi = x[i]
    yi = y[i]
    m = 0
    b0 = b1 = b2 = np.inf
    for k in range(start[i], start[i + 1]):
        j = cand[ix(k)]
        dx = x[ix(j)] - xi
        dy = y[ix(j)] - yi
        d2 = dx * dx + dy * dy
        nbr[ix(m)] = j
        if not small_k:
            nd2[ix(m)] = d2
        dxs[ix(off + m)] = dx
        dys[ix(off + m)] = dy
        near = d2 <= range2
        m += near
        b0, b1, b2 = _insert3(b0, b1, b2, d2 if near else np.inf)
    _store_knn(knn, min(kmax, KNN_IN_REGISTERS), b0, b1, b2)
    return m


@nb.njit(inline="always")
def knn_done(m, kmax):
    """Whether :func:`verlet_scan` of a robot with m neighbours left its kmax nearest in knn."""
    return kmax <= m and kmax <= KNN_IN_REGISTERS


@nb.njit
def knn_rest(x, y, i, m, kmax, knn, nd2):
    """The kmax nearest of robot i that :func:`verlet_scan` did not give: from all robots when
    fewer than kmax are within R_w, else from the squared distances it kept in nd2. Returns
    how many it filled. Out of line: it is rare (crowds beyond R_w, or k > 3)."""
    if m < kmax:
        return _knn_of_all(x, y, i, knn, kmax)
    return knn_of_neighbours(nd2, m, knn, kmax)


@nb.njit
def gather_verlet(x, y, i, lists, range2, kmax, work, dxs, dys, off):
    """:func:`gather` through the :class:`VerletLists` (same neighbours, offsets and kNN, same
    order): :func:`verlet_scan`, then :func:`knn_rest` where needed. dxs, dys need room for
    robot i's whole candidate list from off on (N - 1 at most). Returns (neighbours, kNN
    filled)."""
    knn, nd2 = work.knn, work.nd2
    m = verlet_scan(
        x, y, i, lists.cand, lists.start, range2, kmax, knn, work.nbr, nd2, dxs, dys, off, False
    )
    return m, (kmax if knn_done(m, kmax) else knn_rest(x, y, i, m, kmax, knn, nd2))


@nb.njit(inline="always")
def _knn_of_all(x, y, i, knn, kmax):
    """The kmax nearest of robot i among all robots (fewer than kmax within R_w)."""
    xi = x[i]
    yi = y[i]
    filled = 0
    for j in range(x.size):
        if j != i:
            dx = x[j] - xi
            dy = y[j] - yi
            filled = knn_insert(knn, filled, kmax, dx * dx + dy * dy)
    return filled


def neighbours_of(x: np.ndarray, y: np.ndarray, r_w: float, kmax: int, cells: bool = True):
    """Python view for tests: per robot, (sorted neighbour indices within R_w, kNN distances)."""
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    n = x.size
    work = scratch(n, kmax)
    ident = np.arange(n)
    if cells:
        grid = build_grid(x, y, r_w, 4 * n + 16, np.empty(n, np.int64), np.empty(n), np.empty(n))
    out = []
    dxs = np.empty(n)
    dys = np.empty(n)
    for i in range(n):
        if cells:
            m, f = gather(x, y, i, grid, r_w * r_w, kmax, work, dxs, dys, 0)
        else:
            m, f = gather_all(x, y, i, ident, r_w * r_w, kmax, work)
        out.append((work.nbr[:m].copy(), np.sqrt(work.knn[:f])))
    return out
