"""Recorded uM-C transition probabilities (Table 1) from uM-A trajectories (Section 4.2).

The model and its calibration describe the same population: each robot's
N_ngb nearest neighbours (eq. 18). For every robot i, step k >= k_start and neighbour j among i's
N_ngb nearest at both k and k + 1, the zone of z_ij[k] and of z_ij[k+1] is looked up (R:
z < D - eps, F: D - eps <= z <= D + eps, A: beyond D + eps, not bounded by R_S);
p_X-Y = (neighbour-steps from X to Y) / (neighbour-steps starting in X). Pairs that enter or leave
the nearest set are not counted: the model's population is closed. The population's mean zone
counts (per robot and step) are recorded beside the probabilities, so that the chains' stationary
counts can be checked against them.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.geometry import n_neighbours
from flockpipe.io import register_schema
from flockpipe.scenario import MAIN_CASE

ZONES = ("R", "F", "A")
TRANSITIONS = ("R-F", "F-R", "F-A", "A-F")

register_schema(
    "transition_runs",
    {
        "traj": pa.string(),
        "n": pa.int32(),
        "n_ngb": pa.int32(),
        "run": pa.int32(),
        "source": pa.string(),
        "target": pa.string(),
        "count": pa.int64(),
        "total": pa.int64(),
    },
)
register_schema(
    "transitions",
    {
        "traj": pa.string(),
        "n": pa.int32(),
        "n_ngb": pa.int32(),
        "source": pa.string(),
        "target": pa.string(),
        "count": pa.int64(),
        "total": pa.int64(),
        "p": pa.float64(),
        "occupancy": pa.float64(),
        "speed": pa.float64(),
    },
)


@nb.njit(cache=True)
def zone_code(z, r_r, r_a):
    """0 for zone R (z < R_R), 1 for F (R_R <= z <= R_A), 2 for A (z > R_A) (Figure 6)."""
    if z < r_r:
        return 0
    if z <= r_a:
        return 1
    return 2


@nb.njit(cache=True)
def _nearest(z, n_ngb, member):
    """member[i, j] = True for the n_ngb robots j nearest to i, z (N, N); z[i, i] is ignored."""
    n = z.shape[0]
    member[:] = False
    row = np.empty(n)
    for i in range(n):
        row[:] = z[i]
        row[i] = np.inf
        order = np.argsort(row, kind="mergesort")  # stable: ties go to the lower index
        for r in range(n_ngb):
            member[i, order[r]] = True


@nb.njit(cache=True)
def _count_step(z0, z1, near0, near1, r_r, r_a, counts, occupancy):
    """Add one step's transitions to counts (3, 3) and the zone counts of each robot's N_ngb
    nearest at k to occupancy (3,); z0, z1 (N, N) distances at k and k + 1, near0, near1 the
    matching :func:`_nearest` sets."""
    n = z0.shape[0]
    for i in range(n):
        for j in range(n):
            if not near0[i, j]:
                continue
            a = zone_code(z0[i, j], r_r, r_a)
            occupancy[a] += 1
            if near1[i, j]:
                counts[a, zone_code(z1[i, j], r_r, r_a)] += 1


@nb.njit(cache=True)
def _distances(xy, out):
    """out[i, j] = |xy[j] - xy[i]|, xy (N, 2)."""
    n = xy.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = np.hypot(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1])


@nb.njit(cache=True)
def _count_run(xy, k_start, n_ngb, r_r, r_a, counts, occupancy):
    """:func:`_count_step` over steps k_start .. S-1 of one run, xy (S+1, N, 2); each step's
    distances and nearest sets are computed once and kept for the next step."""
    n = xy.shape[1]
    z0, z1 = np.empty((n, n)), np.empty((n, n))
    near0, near1 = np.empty((n, n), dtype=np.bool_), np.empty((n, n), dtype=np.bool_)
    _distances(xy[k_start], z0)
    _nearest(z0, n_ngb, near0)
    for k in range(k_start, xy.shape[0] - 1):
        _distances(xy[k + 1], z1)
        _nearest(z1, n_ngb, near1)
        _count_step(z0, z1, near0, near1, r_r, r_a, counts, occupancy)
        z0, z1 = z1, z0
        near0, near1 = near1, near0


def _check_population(n_robots: int, n_ngb: int) -> None:
    if not 1 <= n_ngb <= n_robots - 1:
        raise ValueError(f"N_ngb must be in [1, N - 1] = [1, {n_robots - 1}], got {n_ngb}")


def population_counts(
    distances: np.ndarray, n_ngb: int, D: float, eps: float, k_start: int
) -> tuple[np.ndarray, np.ndarray]:
    """(3 x 3 transition counts, 3 zone counts) of the N_ngb-nearest population.

    ``distances`` (S+1, N, N) in m, one matrix per step (the diagonal is ignored); counts[X, Y]
    are the neighbour-steps from zone X (row: R, F, A) at k to Y at k + 1, k >= k_start, of
    neighbours nearest at both steps; the zone counts sum each robot's N_ngb nearest at k per zone.
    """
    z = np.ascontiguousarray(distances, dtype=np.float64)
    if z.ndim != 3 or z.shape[1] != z.shape[2]:
        raise ValueError(f"distances must have shape (steps, N, N), got {z.shape}")
    _check_population(z.shape[1], n_ngb)
    counts = np.zeros((3, 3), dtype=np.int64)
    occupancy = np.zeros(3, dtype=np.int64)
    near = np.empty((z.shape[0], z.shape[1], z.shape[1]), dtype=np.bool_)
    for k in range(int(k_start), z.shape[0]):
        _nearest(z[k], int(n_ngb), near[k])
    for k in range(int(k_start), z.shape[0] - 1):
        _count_step(z[k], z[k + 1], near[k], near[k + 1], D - eps, D + eps, counts, occupancy)
    return counts, occupancy


def run_counts(
    poses: np.ndarray, n_ngb: int, D: float, eps: float, k_start: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`population_counts` of each uM-A run, poses (R, S+1, N, 3): transition counts
    (R, 3, 3) and zone counts (R, 3). Runs are independent, so a bootstrap over runs resamples
    these (Table 1's p are pooled counts over pooled exposures, :func:`probabilities`)."""
    xy = np.ascontiguousarray(np.asarray(poses, dtype=np.float64)[..., :2])
    _check_population(xy.shape[2], n_ngb)
    counts = np.zeros((xy.shape[0], 3, 3), dtype=np.int64)
    occupancy = np.zeros((xy.shape[0], 3), dtype=np.int64)
    for run in range(xy.shape[0]):
        _count_run(xy[run], int(k_start), int(n_ngb), D - eps, D + eps, counts[run], occupancy[run])
    return counts, occupancy


def transition_counts(
    poses: np.ndarray, n_ngb: int, D: float, eps: float, k_start: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`run_counts` of uM-A runs, poses (R, S+1, N, 3), summed over runs."""
    counts, occupancy = run_counts(poses, n_ngb, D, eps, k_start)
    return counts.sum(axis=0), occupancy.sum(axis=0)


def mean_occupancy(occupancy: np.ndarray, n_ngb: int) -> np.ndarray:
    """Mean number of a robot's N_ngb nearest in zones R, F, A: zone counts / robot-steps."""
    occupancy = np.asarray(occupancy, dtype=np.float64)
    total = occupancy.sum()
    if total == 0:
        return np.full(3, np.nan)
    return n_ngb * occupancy / total


def stationary_counts(p, n_ngb: int) -> np.ndarray:
    """Stationary mean zone counts (R, F, A) of the uM-C chains with p = (p_RF, p_FR, p_FA, p_AF).

    Each of the N_ngb neighbours moves on its own between R <-> F <-> A, so the counts' stationary
    mean is N_ngb times the stationary law of that chain: pi_R p_RF = pi_F p_FR and
    pi_A p_AF = pi_F p_FA (detailed balance of a birth-death chain). NaN when p_R-F or p_A-F is
    not positive (a zone never left, or never visited, has no such law).
    """
    p_rf, p_fr, p_fa, p_af = (float(v) for v in p)
    if not (p_rf > 0 and p_af > 0):
        return np.full(3, np.nan)
    weights = np.array([p_fr / p_rf, 1.0, p_fa / p_af])
    return n_ngb * weights / weights.sum()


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


def record_transitions(
    poses: np.ndarray,
    n_robots: int,
    D: float,
    eps: float,
    R_S: float,
    k_start: int,
    dt: float,
    traj: str = MAIN_CASE.traj,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(Table 1 column, its counts per run) of one N and trajectory, counted once.

    The Table 1 column has one row per (source, target) zone pair, counts and p. The population
    is each robot's N_ngb nearest (eq. 18 with R_w = R_S). ``occupancy`` is the population's
    mean count of neighbours in the source zone per robot and step (the three sum to N_ngb);
    ``speed`` (the same in every row) is the mean robot speed over k >= k_start, V of eq. 8.

    The counts per run have one row per run and zone pair: ``count`` neighbour-steps from
    source to target in that run, ``total`` neighbour-steps starting in source in that run (the
    ``transition_runs`` table). Summed over runs they are the column's ``count`` and ``total``.
    """
    n_ngb = n_neighbours(n_robots, D, R_S)
    per_run, per_run_occupancy = run_counts(poses, n_ngb, D, eps, k_start)
    counts, occupancy = per_run.sum(axis=0), per_run_occupancy.sum(axis=0)
    p = probabilities(counts)
    mean_counts = mean_occupancy(occupancy, n_ngb)
    speed = mean_speed(poses, dt, k_start)
    runs = [
        {
            "traj": traj,
            "n": n_robots,
            "n_ngb": n_ngb,
            "run": run,
            "source": a,
            "target": b,
            "count": int(per_run[run, i, j]),
            "total": int(per_run[run, i].sum()),
        }
        for run in range(per_run.shape[0])
        for i, a in enumerate(ZONES)
        for j, b in enumerate(ZONES)
    ]
    rows = [
        {
            "traj": traj,
            "n": n_robots,
            "n_ngb": n_ngb,
            "source": a,
            "target": b,
            "count": int(counts[i, j]),
            "total": int(counts[i].sum()),
            "p": float(p[i, j]),
            "occupancy": float(mean_counts[i]),
            "speed": speed,
        }
        for i, a in enumerate(ZONES)
        for j, b in enumerate(ZONES)
    ]
    return pd.DataFrame(rows), pd.DataFrame(runs)


def fit_transitions(*args, **kwargs) -> pd.DataFrame:
    """The Table 1 column of :func:`record_transitions` (same arguments), without the counts
    per run."""
    return record_transitions(*args, **kwargs)[0]


def recorded_probabilities(
    table: pd.DataFrame, n_robots: int, traj: str = MAIN_CASE.traj
) -> np.ndarray:
    """(p_R-F, p_F-R, p_F-A, p_A-F) at N = n_robots on trajectory ``traj``, from a Table 1."""
    sub = table[(table["n"] == n_robots) & (table["traj"] == traj)]
    if sub.empty:
        have = sorted(set(zip(table["traj"], table["n"].astype(int), strict=True)))
        raise ValueError(
            f"no recorded transition probabilities for N = {n_robots}, {traj}; table has {have}"
        )
    lookup = {(r.source, r.target): r.p for r in sub.itertuples()}
    return np.array([lookup[tuple(t.split("-"))] for t in TRANSITIONS], dtype=np.float64)


def population_occupancy(
    table: pd.DataFrame, n_robots: int, traj: str = MAIN_CASE.traj
) -> np.ndarray:
    """(N_R, N_F, N_A): the uM-A population's mean zone counts at N = n_robots on ``traj``,
    from a Table 1 (column ``occupancy``, the same in every row of a source zone)."""
    sub = table[(table["n"] == n_robots) & (table["traj"] == traj)]
    per_zone = sub.groupby("source")["occupancy"].first()
    return per_zone.reindex(list(ZONES)).to_numpy(dtype=np.float64)


def table1(table: pd.DataFrame, traj: str = MAIN_CASE.traj) -> pd.DataFrame:
    """Table 1 layout, columns N: rows p_R-F, p_F-R, p_F-A, p_A-F, their counts, V, N_ngb, and per
    zone the population's mean count in uM-A beside the chains' stationary mean count."""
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
        n_ngb = int(sub["n_ngb"].iloc[0])
        col["N_ngb"] = n_ngb
        stationary = stationary_counts([col[f"p_{t}"] for t in TRANSITIONS], n_ngb)
        population = population_occupancy(table, n, traj)
        for z, ours, chains in zip(ZONES, population, stationary, strict=True):
            col[f"N_{z} uM-A"] = ours
            col[f"N_{z} chains"] = chains
        out[f"N={n}"] = col
    return pd.DataFrame(out)
