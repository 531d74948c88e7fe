"""The averaged neighbourhood of uM-R (Section 5.2): neighbour PDFs, GMMs and the lattice d(N).

* :func:`neighbour_pdf`: binned density of the neighbours' positions in each robot's body frame
  (x forward), pooled over robots, runs and steps k >= k_start of uM-A trajectories (Figure 9).
* :func:`fit_gmm`: Gaussian mixtures with K = N_ngb .. N components fitted to a seeded subsample
  of those positions; the K with the best silhouette score (Rousseeuw 1987) is kept (Figure 10).
* :func:`lattice_spacing`: the spacing d of the ideal hexagonal flock, the fixed point of eq. 21
  and eq. 18 with D replaced by d, found with Nelder-Mead (Section 5.2.2).

Every function is pure: arrays and DataFrames in, small DataFrames out (docs/design.md).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.geometry import n_neighbours
from flockpipe.io import register_schema

PDF_COLUMNS = {
    "traj": pa.string(),
    "n": pa.int32(),
    "x": pa.float64(),
    "y": pa.float64(),
    "count": pa.int64(),
    "density": pa.float64(),
}
GMM_COLUMNS = {
    "traj": pa.string(),
    "n": pa.int32(),
    "n_ngb": pa.int32(),
    "n_components": pa.int32(),
    "component": pa.int32(),
    "weight": pa.float64(),
    "mean_x": pa.float64(),
    "mean_y": pa.float64(),
    "cov_xx": pa.float64(),
    "cov_xy": pa.float64(),
    "cov_yy": pa.float64(),
    "silhouette": pa.float64(),
    "selected": pa.bool_(),
}
LATTICE_COLUMNS = {
    "n": pa.int32(),
    "n_ngb": pa.int32(),
    "d": pa.float64(),
    "residual": pa.float64(),
}
register_schema("pdf", PDF_COLUMNS)
register_schema("gmm", GMM_COLUMNS)
register_schema("lattice", LATTICE_COLUMNS)


# --- neighbour positions in the body frame -------------------------------------------------------


@nb.njit(cache=True)
def _scan(poses, k_start, radius2, x0, width, hist, picks, out):
    """Visit every (run, step >= k_start, robot i, neighbour j within radius) in a fixed order.

    Bins the body-frame offset of j seen from i into ``hist`` (square bins of ``width`` from x0 on
    both axes) and copies the offsets whose visit index is in the sorted array ``picks`` into
    ``out``. Returns the number of offsets visited.
    """
    n_runs, n_t, n_rob, _ = poses.shape
    nb_x, nb_y = hist.shape
    count = 0
    p = 0
    for r in range(n_runs):
        for s in range(k_start, n_t):
            for i in range(n_rob):
                xi = poses[r, s, i, 0]
                yi = poses[r, s, i, 1]
                c = math.cos(poses[r, s, i, 2])
                sn = math.sin(poses[r, s, i, 2])
                for j in range(n_rob):
                    if j == i:
                        continue
                    dx = poses[r, s, j, 0] - xi
                    dy = poses[r, s, j, 1] - yi
                    if dx * dx + dy * dy > radius2:
                        continue
                    bx = c * dx + sn * dy
                    by = -sn * dx + c * dy
                    ix = int(math.floor((bx - x0) / width))
                    iy = int(math.floor((by - x0) / width))
                    if 0 <= ix < nb_x and 0 <= iy < nb_y:
                        hist[ix, iy] += 1
                    while p < picks.size and picks[p] == count:
                        out[p, 0] = bx
                        out[p, 1] = by
                        p += 1
                    count += 1
    return count


def _prepare(poses: np.ndarray) -> np.ndarray:
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    if poses.ndim != 4 or poses.shape[-1] != 3:
        raise ValueError(f"poses must have shape (runs, steps + 1, N, 3), got {poses.shape}")
    return poses


def neighbour_offsets(
    poses: np.ndarray, k_start: int, radius: float, size: int, rng: np.random.Generator
) -> np.ndarray:
    """A uniform random subsample (without replacement) of ``size`` body-frame neighbour offsets.

    The pool is every neighbour within ``radius`` (R_w) of every robot, run and step k >= k_start
    of ``poses`` (runs, steps + 1, N, 3); it is scanned twice instead of being held in memory
    (N = 100: about 10^8 offsets). Returns an array (min(size, pool), 2), x forward.
    """
    poses = _prepare(poses)
    hist = np.zeros((1, 1), dtype=np.int64)
    none = np.zeros(0, dtype=np.int64)
    total = _scan(poses, k_start, radius**2, 0.0, 1.0, hist, none, np.empty((0, 2)))
    picks = np.sort(rng.choice(total, size=min(size, total), replace=False)).astype(np.int64)
    out = np.empty((picks.size, 2))
    _scan(poses, k_start, radius**2, 0.0, 1.0, hist, picks, out)
    return out


def neighbour_pdf(poses: np.ndarray, k_start: int, radius: float, bin_width: float) -> pd.DataFrame:
    """Binned PDF of neighbour positions in the body frame (Section 5.2.1, Figure 9).

    Square bins of ``bin_width`` over [-radius, radius]^2; ``density`` integrates to 1 over the
    plane (count / (total * bin area)). Columns x, y (bin centres), count, density.
    """
    poses = _prepare(poses)
    n_bins = int(math.ceil(2.0 * radius / bin_width))
    x0 = -0.5 * n_bins * bin_width
    hist = np.zeros((n_bins, n_bins), dtype=np.int64)
    total = _scan(
        poses, k_start, radius**2, x0, bin_width, hist, np.zeros(0, np.int64), np.empty((0, 2))
    )
    centres = x0 + (np.arange(n_bins) + 0.5) * bin_width
    gx, gy = np.meshgrid(centres, centres, indexing="ij")
    density = hist / (max(total, 1) * bin_width**2)
    return pd.DataFrame(
        {"x": gx.ravel(), "y": gy.ravel(), "count": hist.ravel(), "density": density.ravel()}
    )


# --- Gaussian mixtures ---------------------------------------------------------------------------


def fit_gmm(
    points: np.ndarray,
    k_min: int,
    k_max: int,
    n_init: int = 4,
    max_iter: int = 100,
    silhouette_sample: int = 5000,
    seed: int = 0,
) -> pd.DataFrame:
    """GMMs with K = k_min .. k_max components, one row per (K, component) (Section 5.2.1).

    scikit-learn ``GaussianMixture`` (full covariances, k-means initialisation, ``n_init``
    initialisations of at most ``max_iter`` EM iterations), scored by the silhouette score of its
    hard labels on a seeded sample of ``silhouette_sample`` points; ``selected`` marks the K with
    the best score. In the paper K runs from N_ngb (eq. 18) to N.
    """
    from sklearn.metrics import silhouette_score
    from sklearn.mixture import GaussianMixture

    points = np.asarray(points, dtype=float)
    if not 1 <= k_min <= k_max:
        raise ValueError(f"need 1 <= k_min <= k_max, got {k_min}, {k_max}")
    if points.shape[0] <= k_max:
        raise ValueError(f"{points.shape[0]} points cannot be fitted with up to {k_max} components")
    rng = np.random.default_rng(seed)
    sil_idx = rng.choice(
        points.shape[0], size=min(silhouette_sample, points.shape[0]), replace=False
    )
    sil_points = points[sil_idx]
    frames = []
    for k in range(k_min, k_max + 1):
        gmm = GaussianMixture(
            n_components=k,
            covariance_type="full",
            init_params="kmeans",
            n_init=n_init,
            max_iter=max_iter,
            random_state=int(rng.integers(2**31 - 1)),
        )
        gmm.fit(points)
        labels = gmm.predict(sil_points)
        score = silhouette_score(sil_points, labels) if np.unique(labels).size > 1 else -1.0
        cov = gmm.covariances_
        frames.append(
            pd.DataFrame(
                {
                    "n_components": k,
                    "component": np.arange(k),
                    "weight": gmm.weights_,
                    "mean_x": gmm.means_[:, 0],
                    "mean_y": gmm.means_[:, 1],
                    "cov_xx": cov[:, 0, 0],
                    "cov_xy": cov[:, 0, 1],
                    "cov_yy": cov[:, 1, 1],
                    "silhouette": float(score),
                }
            )
        )
    table = pd.concat(frames, ignore_index=True)
    best = table.loc[table["silhouette"].idxmax(), "n_components"]
    table["selected"] = table["n_components"] == best
    return table


def gmm_components(table: pd.DataFrame, n_robots: int, traj: str):
    """The kept GMM of N, traj: weights (K,), means (K, 2), covariances (K, 2, 2)."""
    sel = table[(table["n"] == n_robots) & (table["traj"] == traj) & table["selected"]]
    if sel.empty:
        raise ValueError(f"the GMM table has no selected mixture for N = {n_robots}, traj {traj!r}")
    sel = sel.sort_values("component")
    weights = sel["weight"].to_numpy(dtype=float)
    means = sel[["mean_x", "mean_y"]].to_numpy(dtype=float)
    covs = np.empty((len(sel), 2, 2))
    covs[:, 0, 0] = sel["cov_xx"].to_numpy()
    covs[:, 0, 1] = covs[:, 1, 0] = sel["cov_xy"].to_numpy()
    covs[:, 1, 1] = sel["cov_yy"].to_numpy()
    return weights / weights.sum(), means, covs


# --- the ideal lattice (eqs. 19-21) --------------------------------------------------------------


def edge_spacing(n_ngb: int, D: float) -> float:
    """d of eq. 21: the spacing at which a robot at the flock's edge with N_ngb neighbours balances
    attraction N_ngb / pi against the repulsion of its three first-order neighbours (eq. 20).
    Undefined without a neighbour (N_ngb = 0): a ValueError."""
    if n_ngb < 1:
        raise ValueError(f"eq. 21 needs at least one neighbour, got N_ngb = {n_ngb}")
    repulsion = 1.0 + math.cos(math.pi / 3.0) + math.cos(-math.pi / 3.0)
    return (D**7 * repulsion / (n_ngb / math.pi)) ** (1.0 / 7.0)


def lattice_spacing(n_robots: int, D: float, R_w: float, d0: float) -> tuple[float, int, float]:
    """Fixed point d = eq. 21 with N_ngb = eq. 18 evaluated at spacing d (Section 5.2.2).

    Nelder-Mead (SciPy) from ``d0`` on (d - d_21(N_ngb(d)))^2. N_ngb(d) is a step function, so a
    fixed point need not exist; the residual d - d_21(N_ngb(d)) is returned with (d, N_ngb).
    Spacings with no neighbour within R_w (d > 2 R_w / sqrt(3)) are outside the search (the
    objective is infinite there), as are d <= 0.
    """
    from scipy.optimize import minimize

    def residual(d: float) -> float:
        return d - edge_spacing(n_neighbours(n_robots, d, R_w), D)

    def objective(v) -> float:
        d = float(v[0])
        return residual(d) ** 2 if d > 0 and n_neighbours(n_robots, d, R_w) > 0 else np.inf

    if not np.isfinite(objective([d0])):
        raise ValueError(
            f"lattice spacing: the start d0 = {d0} m leaves no neighbour within R_w = {R_w} m"
            " (or is not positive); start from a spacing with neighbours"
        )
    res = minimize(
        objective,
        x0=[d0],
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-14},
    )
    d = float(res.x[0])
    return d, n_neighbours(n_robots, d, R_w), residual(d)


def lattice_table(ns, D: float, R_w: float, d0: float) -> pd.DataFrame:
    """d(N) and N_ngb(N) of the lattice neighbourhood per N (columns n, n_ngb, d, residual)."""
    rows = [(int(n), *lattice_spacing(int(n), D, R_w, d0)) for n in ns]
    frame = pd.DataFrame(rows, columns=["n", "d", "n_ngb", "residual"])
    return frame[["n", "n_ngb", "d", "residual"]]
