"""Flocking metrics: M_c,k and M_d,k per step (eqs. 3, 4; eq. 14 for one robot) and means (eq. 5).

M_c,k is the signed mean of z - D over the k nearest neighbours, M_d,k the fraction of those k
within [D - eps, D + eps]; both use true distances. The flock versions average over robots.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pandas as pd

from flockpipe.neighbours import knn_insert
from flockpipe.trajectories import traj_array


@nb.njit
def nearest_distances(d2row, self_index, kmax, out):
    """Sorted distances of the kmax nearest entries of a row of squared distances (not self_index).

    Insertion into a sorted buffer of length kmax (:func:`knn_insert`): O(N kmax) worst case,
    O(N) typical. Returns the number filled (kmax unless the row has fewer others).
    """
    filled = 0
    for j in range(d2row.size):
        if j != self_index:
            filled = knn_insert(out, filled, kmax, d2row[j])
    for i in range(filled):
        out[i] = math.sqrt(out[i])
    return filled


@nb.njit
def accumulate_knn(sorted_z, ks, D, eps, mc, md):
    """Add one robot's M_c,k and M_d,k (eq. 14) for every k in ks to mc[:], md[:]."""
    ik = 0
    sum_z = 0.0
    n_ideal = 0
    for m in range(ks[-1]):
        z = sorted_z[m]
        sum_z += z
        if D - eps <= z <= D + eps:
            n_ideal += 1
        while ik < ks.size and ks[ik] == m + 1:
            mc[ik] += sum_z / ks[ik] - D
            md[ik] += n_ideal / ks[ik]
            ik += 1


@nb.njit
def flock_metrics(d2, ks, D, eps, buf, mc, md):
    """M_c,k and M_d,k of a flock (eqs. 3, 4) from its N x N squared-distance matrix.

    ``ks`` must be sorted ascending with ks[-1] <= N - 1; results are written to mc, md.
    """
    n = d2.shape[0]
    kmax = ks[-1]
    mc[:] = 0.0
    md[:] = 0.0
    for i in range(n):
        nearest_distances(d2[i], i, kmax, buf)
        accumulate_knn(buf, ks, D, eps, mc, md)
    for ik in range(ks.size):
        mc[ik] /= n
        md[ik] /= n


@nb.njit
def pairwise_d2(x, y, d2):
    """Squared pair distances of N points into d2 (N x N, diagonal set to +inf)."""
    n = x.size
    for i in range(n):
        d2[i, i] = np.inf
        for j in range(i + 1, n):
            dx = x[j] - x[i]
            dy = y[j] - y[i]
            v = dx * dx + dy * dy
            d2[i, j] = v
            d2[j, i] = v


def check_ks(ks, n_robots: int) -> np.ndarray:
    """Validated, sorted int64 array of metric neighbour counts k (1 <= k <= N - 1)."""
    arr = np.unique(np.asarray(ks, dtype=np.int64))
    if arr.size == 0:
        raise ValueError("metrics need at least one k")
    if arr[0] < 1 or arr[-1] > n_robots - 1:
        raise ValueError(
            f"metric k must satisfy 1 <= k <= N - 1 = {n_robots - 1}, got {sorted(arr.tolist())}"
        )
    return arr


def metrics_of_positions(xy: np.ndarray, ks, D: float, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """M_c,k and M_d,k (eqs. 3, 4) of one configuration of N robots, ``xy`` of shape (N, 2)."""
    xy = np.asarray(xy, dtype=float)
    karr = check_ks(ks, xy.shape[0])
    d2 = np.empty((xy.shape[0], xy.shape[0]))
    pairwise_d2(np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1]), d2)
    mc = np.zeros(karr.size)
    md = np.zeros(karr.size)
    flock_metrics(d2, karr, D, eps, np.empty(karr[-1]), mc, md)
    return mc, md


def central_metrics(offsets: np.ndarray, ks, D: float, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """M_c,k and M_d,k of one robot from its neighbours' offsets (eq. 14, uM-R)."""
    offsets = np.asarray(offsets, dtype=float)
    karr = check_ks(ks, offsets.shape[0] + 1)
    d2row = (offsets**2).sum(axis=1)
    buf = np.empty(karr[-1])
    nearest_distances(d2row, -1, karr[-1], buf)
    mc = np.zeros(karr.size)
    md = np.zeros(karr.size)
    accumulate_knn(buf, karr, D, eps, mc, md)
    return mc, md


def time_mean(metrics: pd.DataFrame, k_start: int) -> pd.DataFrame:
    """Per-run means over steps k_start .. k_max (eq. 5): columns run, k, mc, md."""
    kept = metrics[metrics["step"] >= k_start]
    cols = [c for c in ("mc", "md") if c in kept.columns]
    return kept.groupby(["run", "k"], as_index=False)[cols].mean()


def summary_over_runs(per_run: pd.DataFrame) -> pd.DataFrame:
    """Mean and standard deviation over runs of the eq. 5 means: one row per k."""
    cols = [c for c in ("mc", "md") if c in per_run.columns]
    agg = per_run.groupby("k")[cols].agg(["mean", "std"])
    agg.columns = [f"{a}_{b}" for a, b in agg.columns]
    agg["n_runs"] = per_run.groupby("k").size()
    if "split" in per_run.columns:  # runs whose flock broke apart (flock_split)
        agg["n_split"] = per_run.groupby("k")["split"].sum().astype(int)
    return agg.reset_index()


@nb.njit
def sensing_components(x, y, range2, parent):
    """Number of connected components of the sensing graph: robots i, j linked when z_ij <= R_w.

    A flock has broken apart when this exceeds 1: some robots can no longer sense, hence no longer
    be attracted by, the others. Union-find over all pairs; ``parent`` is scratch of length N.
    """
    n = x.size
    for i in range(n):
        parent[i] = i
    count = n
    for i in range(n):
        for j in range(i + 1, n):
            dx = x[j] - x[i]
            dy = y[j] - y[i]
            if dx * dx + dy * dy <= range2:
                a = i
                while parent[a] != a:
                    parent[a] = parent[parent[a]]
                    a = parent[a]
                b = j
                while parent[b] != b:
                    parent[b] = parent[parent[b]]
                    b = parent[b]
                if a != b:
                    parent[b] = a
                    count -= 1
    return count


@nb.njit
def _components_per_step(poses, range2, out):
    parent = np.empty(poses.shape[1], np.int64)
    for s in range(poses.shape[0]):
        out[s] = sensing_components(poses[s, :, 0], poses[s, :, 1], range2, parent)


def step_groups(traj: pd.DataFrame, sensing_range: float) -> pd.DataFrame:
    """Connected groups of the sensing graph (:func:`sensing_components`, robots linked within
    the sensing range) at every recorded step: columns run, step, components, one row per run
    and step, sorted by run and step."""
    poses = traj_array(traj)
    runs = np.sort(traj["run"].unique())
    steps = np.sort(traj["step"].unique())
    comp = np.empty(poses.shape[:2], np.int64)
    for r in range(runs.size):
        _components_per_step(np.ascontiguousarray(poses[r, :, :, :2]), sensing_range**2, comp[r])
    return pd.DataFrame(
        {
            "run": np.repeat(runs, steps.size),
            "step": np.tile(steps, runs.size),
            "components": comp.ravel(),
        }
    )


def flock_split(
    traj: pd.DataFrame, sensing_range: float, k_start: int = 0, groups: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Per run: is the flock one group? Columns run, components_start, components,
    split_fraction, split.

    ``components_start`` and ``components``: connected components of the sensing graph
    (:func:`step_groups`, robots linked within the sensing range) at the first and the
    last step (a random placement can start split); ``split_fraction``: fraction of steps
    >= k_start with more than one; ``split``: components > 1 at the last step. M_c,k and M_d,k
    stay defined for a split flock (they use the k nearest robots, wherever they are), so this
    flag is what tells a broken flock apart. ``groups``: :func:`step_groups` of ``traj``, when
    the caller has it already.
    """
    if groups is None:
        groups = step_groups(traj, sensing_range)
    rows = []
    for run, g in groups.groupby("run", sort=True):
        comp = g["components"].to_numpy()
        kept = comp[g["step"].to_numpy() >= k_start]
        rows.append(
            (
                int(run),
                int(comp[0]),
                int(comp[-1]),
                float(np.mean(kept > 1)) if kept.size else 0.0,
                bool(comp[-1] > 1),
            )
        )
    return pd.DataFrame(
        rows, columns=["run", "components_start", "components", "split_fraction", "split"]
    )


def one_robot_means(
    traj: pd.DataFrame, k: int, D: float, eps: float, k_start: int = 0
) -> pd.DataFrame:
    """Per run, eqs. 3-5 of one robot of the flock: columns run, mc_robot, md_robot.

    µM-R's metric (eq. 14) scores one central robot, so its per-run values vary as one robot's
    do; these are the same score for one robot of a spatial model with N robots, so that the
    spread over runs of µM-R can be compared with a like one (Section 6, "µM-R has the highest
    standard deviation"). Run r scores robot r mod N (a different robot each run, seed-free):
    per step, its ``k`` nearest robots' distances z give mean(z) - D (M_c, m) and the fraction
    within [D - eps, D + eps] (M_d), as :func:`accumulate_knn` scores one robot, then the mean
    over steps >= ``k_start`` (eq. 5).
    """
    poses = traj_array(traj)[..., :2]  # (runs, steps + 1, N, 2)
    steps = np.sort(traj["step"].unique())
    keep = steps >= k_start
    n = poses.shape[2]
    check_ks([k], n)
    rows = []
    for r, run in enumerate(np.sort(traj["run"].unique())):
        me = r % n
        others = np.delete(poses[r], me, axis=1)  # (steps + 1, N - 1, 2)
        z = np.sqrt(((others - poses[r, :, me : me + 1]) ** 2).sum(-1))
        nearest = np.partition(z, k - 1, axis=1)[:, :k][keep]
        rows.append(
            (
                int(run),
                float((nearest - D).mean()),
                float(((nearest >= D - eps) & (nearest <= D + eps)).mean()),
            )
        )
    return pd.DataFrame(rows, columns=["run", "mc_robot", "md_robot"])


def one_group_mean(metrics: pd.DataFrame, groups: pd.DataFrame, k_start: int) -> pd.DataFrame:
    """Eq. 5 over the one-group steps only: per run and k, the means of M_c,k and M_d,k over the
    steps >= k_start at which the flock is one connected group (``groups``: :func:`step_groups`).

    Columns run, k, mc_one_group, md_one_group (NaN where no such step), one_group_steps (how
    many steps the means average). Beside :func:`time_mean`'s means over every step, they tell
    whether the steps of a split flock move a run's eq. 5 means; both come from
    :func:`time_mean`, so a run that is one group at every step gets its all-step means exactly.
    """
    kept = metrics[metrics["step"] >= k_start]
    merged = kept.merge(groups[["run", "step", "components"]], on=["run", "step"], how="left")
    if merged["components"].isna().any():
        raise ValueError("the metrics have steps that the group counts do not cover")
    one = merged[merged["components"] == 1].drop(columns="components")
    cols = [c for c in ("mc", "md") if c in kept.columns]
    out = kept[["run", "k"]].drop_duplicates().sort_values(["run", "k"], ignore_index=True)
    means = time_mean(one, k_start).rename(columns={c: f"{c}_one_group" for c in cols})
    steps = one.groupby(["run", "k"]).size().rename("one_group_steps").reset_index()
    out = out.merge(means, on=["run", "k"], how="left").merge(steps, on=["run", "k"], how="left")
    out["one_group_steps"] = out["one_group_steps"].fillna(0).astype("int64")
    return out
