"""Recorded uM-C transition probabilities (Table 1) from uM-A trajectories (Section 4.2).

For every ordered pair (robot i, neighbour j) and step k >= k_start, the zone of z_ij[k] and of
z_ij[k+1] is looked up (R: z < D - eps, F: D - eps <= z <= D + eps, A: D + eps < z <= R_S);
p_X-Y = (neighbour-steps from X to Y) / (neighbour-steps starting in X). Pairs outside R_S at k or
at k+1 are not counted: the model's population of neighbours is closed (SCENARIO.md, uM-C).
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.io import register_schema

ZONES = ("R", "F", "A")
TRANSITIONS = ("R-F", "F-R", "F-A", "A-F")
_INDEX = {z: i for i, z in enumerate(ZONES)}

register_schema(
    "transitions",
    {
        "traj": pa.string(),
        "n": pa.int32(),
        "source": pa.string(),
        "target": pa.string(),
        "count": pa.int64(),
        "total": pa.int64(),
        "p": pa.float64(),
        "speed": pa.float64(),
    },
)


@nb.njit(cache=True)
def zone_code(z, r_r, r_a, r_s):
    """0 for zone R, 1 for F, 2 for A, -1 beyond R_S (Figure 6)."""
    if z > r_s:
        return -1
    if z < r_r:
        return 0
    if z <= r_a:
        return 1
    return 2


@nb.njit(cache=True)
def _count_transitions(xy, k_start, r_r, r_a, r_s, counts):
    """Add the zone transitions of every pair of one run, xy of shape (S+1, N, 2), to counts."""
    n_t, n = xy.shape[0], xy.shape[1]
    for k in range(k_start, n_t - 1):
        for i in range(n):
            for j in range(i + 1, n):
                z0 = np.hypot(xy[k, j, 0] - xy[k, i, 0], xy[k, j, 1] - xy[k, i, 1])
                z1 = np.hypot(xy[k + 1, j, 0] - xy[k + 1, i, 0], xy[k + 1, j, 1] - xy[k + 1, i, 1])
                a = zone_code(z0, r_r, r_a, r_s)
                b = zone_code(z1, r_r, r_a, r_s)
                if a >= 0 and b >= 0:
                    counts[a, b] += 2  # the pair seen from i and from j: two neighbour-steps


def transition_counts(
    poses: np.ndarray, D: float, eps: float, R_S: float, k_start: int
) -> np.ndarray:
    """3 x 3 counts from zone X (row: R, F, A) to zone Y (column); poses (R, S+1, N, 3)."""
    counts = np.zeros((3, 3), dtype=np.int64)
    xy = np.ascontiguousarray(np.asarray(poses, dtype=np.float64)[..., :2])
    for run in range(xy.shape[0]):
        _count_transitions(xy[run], int(k_start), D - eps, D + eps, R_S, counts)
    return counts


def mean_speed(poses: np.ndarray, dt: float, k_start: int) -> float:
    """Mean robot speed |p[k+1] - p[k]| / T over runs, robots and steps k >= k_start (eq. 8's V)."""
    xy = np.asarray(poses, dtype=np.float64)[:, k_start:, :, :2]
    return float(np.hypot(*np.moveaxis(np.diff(xy, axis=1), -1, 0)).mean() / dt)


def probabilities(counts: np.ndarray) -> np.ndarray:
    """p_X-Y = counts[X, Y] / sum_Y counts[X, Y]; NaN for a zone never visited."""
    counts = np.asarray(counts, dtype=np.float64)
    totals = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(totals > 0, counts / np.where(totals > 0, totals, 1.0), np.nan)


def fit_transitions(
    poses: np.ndarray,
    n_robots: int,
    D: float,
    eps: float,
    R_S: float,
    k_start: int,
    dt: float,
    traj: str = "eight",
) -> pd.DataFrame:
    """Table 1 column of one N and trajectory: one row per (source, target) zone pair, counts, p.

    ``speed`` (the same in every row) is the mean robot speed over k >= k_start, V of eq. 8.
    """
    counts = transition_counts(poses, D, eps, R_S, k_start)
    p = probabilities(counts)
    speed = mean_speed(poses, dt, k_start)
    rows = [
        {
            "traj": traj,
            "n": n_robots,
            "source": a,
            "target": b,
            "count": int(counts[i, j]),
            "total": int(counts[i].sum()),
            "p": float(p[i, j]),
            "speed": speed,
        }
        for i, a in enumerate(ZONES)
        for j, b in enumerate(ZONES)
    ]
    return pd.DataFrame(rows)


def recorded_probabilities(table: pd.DataFrame, n_robots: int, traj: str = "eight") -> np.ndarray:
    """(p_R-F, p_F-R, p_F-A, p_A-F) at N = n_robots on trajectory ``traj``, from a Table 1."""
    sub = table[(table["n"] == n_robots) & (table["traj"] == traj)]
    if sub.empty:
        have = sorted(set(zip(table["traj"], table["n"].astype(int), strict=True)))
        raise ValueError(
            f"no recorded transition probabilities for N = {n_robots}, {traj}; table has {have}"
        )
    lookup = {(r.source, r.target): r.p for r in sub.itertuples()}
    return np.array([lookup[tuple(t.split("-"))] for t in TRANSITIONS], dtype=np.float64)


def table1(table: pd.DataFrame, traj: str = "eight") -> pd.DataFrame:
    """Table 1 layout: rows p_R-F, p_F-R, p_F-A, p_A-F (and their counts, and V), columns N."""
    out = {}
    for n, sub in table[table["traj"] == traj].groupby("n"):
        lookup = {(r.source, r.target): r for r in sub.itertuples()}
        col = {}
        for t in TRANSITIONS:
            col[f"p_{t}"] = lookup[tuple(t.split("-"))].p
        for t in TRANSITIONS:
            r = lookup[tuple(t.split("-"))]
            col[f"count_{t}"] = f"{r.count}/{r.total}"
        col["count_R-A+A-R"] = int(lookup[("R", "A")].count + lookup[("A", "R")].count)
        col["V [m/s]"] = sub["speed"].iloc[0]
        out[f"N={n}"] = col
    return pd.DataFrame(out)
