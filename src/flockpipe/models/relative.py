"""uM-R, the relative microscopic model (Section 5): one robot among an averaged neighbourhood.

A central robot starts at the origin with heading 0 and runs the shared controller (no migration,
differential-drive kinematics, aggregated sensor) among N_ngb neighbours that stay where they
were placed. Its metric is eq. 14: M_c,k and M_d,k of its own k nearest neighbours. The
neighbourhood is drawn per run either from the GMM fitted to uM-A positions (Section 5.2.1:
N_ngb components without replacement by weight, one position from each) or from the hexagonal
lattice of edge d(N) plus Gaussian noise (Section 5.2.2). Runs are batched in one numba kernel.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from flockpipe.control import controller_step, to_body_frame
from flockpipe.geometry import n_neighbours
from flockpipe.kinematics import diff_drive_step
from flockpipe.metrics import accumulate_knn, check_ks, nearest_distances
from flockpipe.models.base import (
    Result,
    Runs,
    kernel_params,
    provenance,
    result,
    with_run_fields,
)
from flockpipe.registry import names_by_option
from flockpipe.rng import generator, kernel_states
from flockpipe.scenario import Scenario
from flockpipe.sensing import aggregated_reading

MODEL_NAMES = names_by_option(__name__, "neighbourhood")  # {"gmm": "mmr-gmm", ...}
MAX_PLACEMENT_TRIES = 10_000


# --- the kernel ----------------------------------------------------------------------------------


@nb.njit(cache=True)
def _run(nbx, nby, state, n_steps, p, ks, mc_out, md_out, pose_out, record):
    """One run: the central robot senses, controls and moves; the neighbours stay put (eq. 14).

    nbx, nby (N_ngb,): the neighbours' positions [m], common frame, the central robot starting
    at the origin with heading 0; ``state`` the run's xoshiro256** state (4,), advanced in
    place; ``p`` the :class:`Params`; ``ks`` the k of the metrics (K,), ascending; mc_out,
    md_out (S+1, K) get M_c,k and M_d,k of every step; with ``record`` pose_out (S+1, 1, 3)
    gets the central robot's (x [m], y [m], theta [rad]).
    """
    g = p.gains
    D, eps, range2, sig_r, sig_b = g.D, p.eps, p.range2, p.sig_r, p.sig_b
    z_min, k_u, k_w, axle = g.z_min, g.k_u, g.k_w, g.axle
    v_max, gain, dt = g.v_max, p.motor_gain, p.dt
    n = nbx.size
    x = 0.0
    y = 0.0
    th = 0.0
    d2 = np.empty(n)
    rx = np.empty(n)
    ry = np.empty(n)
    buf = np.empty(ks[-1] if ks.size else 1)
    for step in range(n_steps + 1):
        for j in range(n):
            dx = nbx[j] - x
            dy = nby[j] - y
            d2[j] = dx * dx + dy * dy
        if ks.size:
            mc_out[step, :] = 0.0
            md_out[step, :] = 0.0
            nearest_distances(d2, -1, ks[-1], buf)
            accumulate_knn(buf, ks, D, eps, mc_out[step], md_out[step])
        if record:
            pose_out[step, 0, 0] = x
            pose_out[step, 0, 1] = y
            pose_out[step, 0, 2] = th
        if step == n_steps:
            break
        m = 0
        for j in range(n):
            if d2[j] <= range2:
                bx, by = to_body_frame(nbx[j] - x, nby[j] - y, th)
                rx[m], ry[m] = aggregated_reading(bx, by, sig_r, sig_b, state)
                m += 1
        vl, vr = controller_step(rx, ry, m, th, 0.0, 0.0, D, z_min, k_u, k_w, axle, v_max)
        x, y, th = diff_drive_step(x, y, th, gain * vl, gain * vr, axle, dt)


@nb.njit(cache=True)
def _run_batch(nbx, nby, states, n_steps, p, ks, mc, md, poses, record):
    """Every run in one compiled loop (a run costs milliseconds: threads would not pay off)."""
    for r in range(nbx.shape[0]):
        _run(nbx[r], nby[r], states[r], n_steps, p, ks, mc[r], md[r], poses[r], record)


def run_arrays(
    scenario: Scenario,
    neighbours: np.ndarray,
    states: np.ndarray,
    *,
    record_traj: bool = False,
    ks=None,
):
    """Run the kernel for given neighbour positions (R, N_ngb, 2) and RNG states (R, 4).

    Returns (mc, md, poses): (R, S+1, K) metrics of eq. 14 and, when recorded, the central
    robot's poses (R, S+1, 1, 3), else None.
    """
    nbrs = np.asarray(neighbours, dtype=np.float64)
    n_runs, n_ngb, _ = nbrs.shape
    steps = scenario.n_steps
    karr = check_ks(scenario.ks if ks is None else ks, n_ngb + 1)
    mc = np.empty((n_runs, steps + 1, karr.size))
    md = np.empty_like(mc)
    poses = np.zeros((n_runs, steps + 1 if record_traj else 1, 1, 3))
    nbx = np.ascontiguousarray(nbrs[:, :, 0])
    nby = np.ascontiguousarray(nbrs[:, :, 1])
    params = kernel_params(scenario)
    _run_batch(nbx, nby, states.copy(), steps, params, karr, mc, md, poses, record_traj)
    return mc, md, (poses if record_traj else None)


# --- the averaged neighbourhood ------------------------------------------------------------------


def draw_separated(
    rng: np.random.Generator, centres: np.ndarray, chols: np.ndarray, min_distance: float
) -> np.ndarray:
    """Positions ``centres[i] + chols[i] @ n``, n ~ N(0, I), where no two robots (the central one
    at the origin included) are closer than ``min_distance``: no two at one place.

    All are drawn at once; then, in order, a neighbour too close to the origin or to an earlier
    one is redrawn from its own Gaussian until it is clear (rejection, as uM-A's placement).
    """
    n = centres.shape[0]
    out = centres + np.einsum("nij,nj->ni", chols, rng.standard_normal((n, 2)))
    min2 = min_distance**2
    pts = np.vstack([np.zeros((1, 2)), out])
    d2 = np.sum((pts[:, None, :] - pts[None, :, :]) ** 2, axis=-1)
    np.fill_diagonal(d2, np.inf)
    close = np.flatnonzero((d2[1:] < min2).any(axis=1))
    for i in range(close[0] if close.size else n, n):  # from the first neighbour too close on
        p = out[i]
        for _ in range(MAX_PLACEMENT_TRIES):
            if p @ p >= min2 and (i == 0 or np.min(np.sum((out[:i] - p) ** 2, axis=1)) >= min2):
                break
            p = centres[i] + chols[i] @ rng.standard_normal(2)
        else:
            raise RuntimeError(f"could not place neighbour {i} of {n} at >= {min_distance} m")
        out[i] = p
    return out


def draw_gmm_neighbours(
    rng: np.random.Generator,
    weights: np.ndarray,
    means: np.ndarray,
    chols: np.ndarray,
    n_ngb: int,
    min_distance: float,
) -> np.ndarray:
    """N_ngb neighbours from a GMM (Section 5.2.1): components drawn without replacement with
    probabilities proportional to their weights, one position drawn from each.

    ``chols`` are the Cholesky factors of the components' covariances (K, 2, 2).
    """
    if weights.size < n_ngb:
        raise ValueError(f"a GMM of {weights.size} components cannot place {n_ngb} neighbours")
    comps = rng.choice(weights.size, size=n_ngb, replace=False, p=weights)
    return draw_separated(rng, means[comps], chols[comps], min_distance)


def lattice_sites(d: float, n_sites: int, rng: np.random.Generator) -> np.ndarray:
    """The n_sites sites nearest to the origin of a hexagonal lattice of edge d through it.

    The lattice is turned by a uniform random angle and ties on the last shell are broken at
    random, so no direction relative to the robot's heading is preferred.
    """
    rings = int(math.ceil(math.sqrt(n_sites / 3.0))) + 2
    i, j = np.meshgrid(np.arange(-rings, rings + 1), np.arange(-rings, rings + 1), indexing="ij")
    pts = np.stack([d * (i + 0.5 * j), d * (math.sqrt(3.0) / 2.0) * j], axis=-1).reshape(-1, 2)
    r = np.round(np.hypot(pts[:, 0], pts[:, 1]) / d, 9)
    order = np.lexsort((rng.random(r.size), r))
    sites = pts[order[1 : n_sites + 1]]  # order[0] is the origin, the central robot's own site
    a = rng.uniform(-math.pi, math.pi)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return sites @ rot.T


def draw_lattice_neighbours(
    rng: np.random.Generator, d: float, n_ngb: int, noise: float, min_distance: float
) -> np.ndarray:
    """N_ngb neighbours on the hexagonal lattice of edge d, displaced by N(0, noise^2) (5.2.2)."""
    sites = lattice_sites(d, n_ngb, rng)
    return draw_separated(
        rng, sites, np.broadcast_to(noise * np.eye(2), (n_ngb, 2, 2)), min_distance
    )


# --- the model -----------------------------------------------------------------------------------


class Setup(NamedTuple):
    """What the runs of a uM-R run set share (:func:`setup`)."""

    scenario: Scenario
    n_robots: int
    draw: Callable[[np.random.Generator], np.ndarray]  # one run's neighbours (N_ngb, 2) [m]
    record_traj: bool
    ks: np.ndarray  # (K,) checked k, at most N_ngb + 1
    metadata: dict[str, Any]  # provenance, seed and runs still None


def setup(
    scenario: Scenario,
    n_robots: int,
    neighbourhood: str = "gmm",
    mixture: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    spacing: tuple[float, int] | None = None,
    lattice_noise: float = 0.2,
    record_traj: bool = False,
    ks=None,
) -> Setup:
    """The averaged neighbourhood of a flock of N, its checked k and provenance (:func:`run`).

    ``mixture``: the GMM of the neighbours' body-frame positions at N, (weights (K,), means
    (K, 2) [m], covariances (K, 2, 2) [m^2]), needed for ``neighbourhood="gmm"``. ``spacing``:
    (d [m], N_ngb) of the lattice (eqs. 18-21), needed for ``"lattice"``; its sites are displaced
    by N(0, ``lattice_noise``^2) [m]. :func:`flockpipe.calibration.inputs.model_inputs` reads
    both from their calibration tables.
    """
    if neighbourhood not in MODEL_NAMES:
        raise ValueError(
            f"unknown neighbourhood {neighbourhood!r}; choose from {sorted(MODEL_NAMES)}"
        )
    model = MODEL_NAMES[neighbourhood]
    min_distance = scenario.robot.diameter
    meta = provenance(model, scenario, n_robots, None, None, motor_gain=scenario.motor_gain)
    if neighbourhood == "gmm":
        if mixture is None:
            raise ValueError(
                "mmr-gmm needs its mixture=(weights, means, covariances) "
                "(or --option gmm=PATH.parquet on the command line)"
            )
        weights, means, covs = (np.asarray(a, dtype=np.float64) for a in mixture)
        n_ngb = n_neighbours(n_robots, scenario.controller.D, scenario.sensing.range)
        chols = np.linalg.cholesky(covs)
        draw = partial(
            draw_gmm_neighbours,
            weights=weights,
            means=means,
            chols=chols,
            n_ngb=n_ngb,
            min_distance=min_distance,
        )
        meta["n_components"] = int(weights.size)
    else:
        if spacing is None:
            raise ValueError(
                "mmr-lattice needs its spacing=(d, N_ngb) "
                "(or --option lattice=PATH.parquet on the command line)"
            )
        d, n_ngb = float(spacing[0]), int(spacing[1])
        draw = partial(
            draw_lattice_neighbours,
            d=d,
            n_ngb=n_ngb,
            noise=lattice_noise,
            min_distance=min_distance,
        )
        meta.update(d=d, lattice_noise=lattice_noise)
    meta["n_ngb"] = n_ngb
    karr = check_ks(scenario.ks if ks is None else ks, n_ngb + 1)
    return Setup(scenario, n_robots, draw, record_traj, karr, meta)


def run(s: Setup, n_runs: int, seed: int) -> Runs:
    """uM-R: ``n_runs`` runs of the central robot among its averaged neighbourhood.

    Run r draws its neighbours and its noise from the streams (model, N, traj, r) of ``seed``.
    """
    model, n, traj = s.metadata["model"], s.n_robots, s.scenario.trajectory.kind
    neighbours = np.stack(
        [s.draw(generator(seed, "place", model, n, traj, r)) for r in range(n_runs)]
    )
    states = kernel_states(seed, model, n, traj, n_runs=n_runs)
    mc, md, poses = run_arrays(s.scenario, neighbours, states, record_traj=s.record_traj, ks=s.ks)
    meta = with_run_fields(s.metadata, seed=seed, runs=n_runs)
    return Runs(mc, md, s.ks, s.scenario.dt, meta, poses)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, **options: Any) -> Result:
    """uM-R's run set as tables: :func:`run` of :func:`setup` (whose keywords ``options`` are)."""
    return result(run(setup(scenario, n_robots, **options), n_runs, seed))
