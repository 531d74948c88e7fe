"""Why uM-R (GMM) overestimates uM-A's M_d at N = 40 and 100: one change at a time.

    python benchmarks/ablations/mmr_neighbourhood.py --variant VARIANT [--n 40 100] [--traj eight]
        [--runs 80] [--results results] [--tau 5]

Each variant changes ONE thing of the paper's uM-R (Section 5; ``flockpipe.models.relative``),
with the paper run's GMM table, motor gain, seed and number of runs:

- ``paper``: the library's uM-R itself (``relative.setup`` / ``relative.run``); must equal the
  paper run's metrics table (checked);
- ``kernel``: this script's kernel with every change off: must equal ``paper`` exactly (checked),
  so that the variants below differ from the paper's model only by their change;
- ``frozen``: the central robot does not move (K_u = 0): M_d of the neighbourhood as drawn;
- ``migration``: the central robot adds uM-A's migration term M = k_mig v_ref(t) +
  k_nav s(p_ref(t) - p) to its target, and its neighbourhood is carried along the reference
  (each neighbour translated by p_ref(t) - p_ref(0)); the robot and its neighbourhood are turned
  to the heading of v_ref(0), so the body frame of the GMM is the robot's at the start;
- ``moving``: every neighbour moves about its component's mean as an Ornstein-Uhlenbeck process
  whose stationary law is that component's Gaussian (the law it was drawn from), correlation time
  ``--tau`` seconds, instead of staying where it was drawn;
- ``k-min`` / ``k-max``: the GMM with K = N_ngb or K = N components of the same fit, instead of
  the K of the best silhouette;
- ``count``: the paper's GMM, drawing as many neighbours as uM-A robots have within R_w on
  average (rounded; measured on the uM-A trajectories, every 10th step >= k_start) instead of
  N_ngb of eq. 18;
- ``empirical``: no GMM: each run's neighbours are the real neighbours within R_w of one uM-A
  robot at one step (run, step >= k_start and robot drawn at random), in its body frame;
- ``empirical-frozen``: the same neighbourhoods, the central robot not moving (a check: its M_d
  is uM-A's up to the neighbours beyond R_w, which the real flock has and uM-R leaves out).

Prints one Markdown row per N: uM-A's M_d, the paper's uM-R, the variant, and the variant minus
the paper's uM-R, each with a 95 % percentile bootstrap interval over runs (ablation_common).
"""

from __future__ import annotations

import argparse
import math
from functools import partial
from pathlib import Path

import numba as nb
import numpy as np
import pandas as pd
from ablation_common import (
    difference_interval,
    fmt,
    interval,
    mean_neighbours,
    metrics_path,
    paper_md,
    paper_scenario,
    run_means,
)

from flockpipe.calibration.inputs import model_inputs
from flockpipe.calibration.neighbourhood import gmm_components
from flockpipe.control import controller_step, migration_vector, to_body_frame
from flockpipe.io import read_table, traj_array
from flockpipe.kinematics import diff_drive_step
from flockpipe.metrics import accumulate_knn, nearest_distances
from flockpipe.models import relative
from flockpipe.rng import generator, kernel_states, normal_pair
from flockpipe.scenario import MAIN_CASE, reference_state
from flockpipe.sensing import aggregated_reading

VARIANTS = (
    "paper",
    "kernel",
    "frozen",
    "migration",
    "moving",
    "k-min",
    "k-max",
    "empirical",
    "empirical-frozen",
    "count",
)
MODEL = "mmr-gmm"


@nb.njit(cache=True)
def _variant_run(nbx, nby, cx, cy, chols, ou_a, state, ou_state, n_steps, p, ks, md_out, mig):
    """One uM-R run with the ablations' changes: relative._run when ou_a = 1 and mig[0] = 0.

    nbx, nby (N_ngb,) the drawn neighbours [m]; cx, cy (N_ngb,) and chols (N_ngb, 2, 2) the
    means and Cholesky factors of their components (``moving``); ou_a = exp(-T / tau) (1: static
    neighbours); ``mig`` = (migrate, carry, k_mig, k_nav, traj code, amplitude, period, theta0,
    move): migrate adds M(t) to the target, carry translates the neighbours by p_ref(t) - p_ref(0),
    theta0 is the starting heading [rad], move = 0 freezes the central robot. md_out (S+1, K).
    """
    g = p.gains
    D, eps, range2, sig_r, sig_b = g.D, p.eps, p.range2, p.sig_r, p.sig_b
    z_min, k_u, k_w, axle = g.z_min, g.k_u, g.k_w, g.axle
    v_max, gain, dt = g.v_max, p.motor_gain, p.dt
    migrate, carry, k_mig, k_nav, code, amp, period, th0, move = mig
    n = nbx.size
    ox = nbx.copy()
    oy = nby.copy()
    x = 0.0
    y = 0.0
    th = th0
    d2 = np.empty(n)
    rx = np.empty(n)
    ry = np.empty(n)
    buf = np.empty(ks[-1])
    mc_dummy = np.zeros(ks.size)
    ref0 = reference_state(0.0, code, amp, period)
    keep = math.sqrt(max(0.0, 1.0 - ou_a * ou_a))
    for step in range(n_steps + 1):
        ref = reference_state(step * dt, code, amp, period)
        sx = ref[2] - ref0[2] if carry else 0.0
        sy = ref[3] - ref0[3] if carry else 0.0
        for j in range(n):
            dx = ox[j] + sx - x
            dy = oy[j] + sy - y
            d2[j] = dx * dx + dy * dy
        md_out[step, :] = 0.0
        mc_dummy[:] = 0.0
        nearest_distances(d2, -1, ks[-1], buf)
        accumulate_knn(buf, ks, D, eps, mc_dummy, md_out[step])
        if step == n_steps:
            break
        m = 0
        for j in range(n):
            if d2[j] <= range2:
                bx, by = to_body_frame(ox[j] + sx - x, oy[j] + sy - y, th)
                rx[m], ry[m] = aggregated_reading(bx, by, sig_r, sig_b, state)
                m += 1
        mx, my = migration_vector(x, y, ref, k_mig, k_nav) if migrate else (0.0, 0.0)
        vl, vr = controller_step(rx, ry, m, th, mx, my, D, z_min, k_u, k_w, axle, v_max)
        if move:
            x, y, th = diff_drive_step(x, y, th, gain * vl, gain * vr, axle, dt)
        if ou_a < 1.0:
            for j in range(n):
                a, b = normal_pair(ou_state)
                ex = chols[j, 0, 0] * a + chols[j, 0, 1] * b
                ey = chols[j, 1, 0] * a + chols[j, 1, 1] * b
                ox[j] = cx[j] + ou_a * (ox[j] - cx[j]) + keep * ex
                oy[j] = cy[j] + ou_a * (oy[j] - cy[j]) + keep * ey


def run_variant(scen, neighbours, comps, states, ou_states, ou_a, mig):
    """(runs, S+1, K) M_d of the kernel for neighbours (R, N_ngb, 2) and their components'
    (means (R, N_ngb, 2), Cholesky factors (R, N_ngb, 2, 2))."""
    params = relative.kernel_params(scen)
    ks = np.asarray(scen.ks, dtype=np.int64)
    md = np.empty((neighbours.shape[0], scen.n_steps + 1, ks.size))
    means, chols = comps
    for r in range(neighbours.shape[0]):
        _variant_run(
            np.ascontiguousarray(neighbours[r, :, 0]),
            np.ascontiguousarray(neighbours[r, :, 1]),
            np.ascontiguousarray(means[r, :, 0]),
            np.ascontiguousarray(means[r, :, 1]),
            np.ascontiguousarray(chols[r]),
            ou_a,
            states[r].copy(),
            ou_states[r].copy(),
            scen.n_steps,
            params,
            ks,
            md[r],
            mig,
        )
    return md


def gmm_draws(scen, n, mixture, runs, seed):
    """The paper's neighbourhoods (relative.run's streams) and each neighbour's component.

    Returns (neighbours (R, N_ngb, 2), means (R, N_ngb, 2), Cholesky factors (R, N_ngb, 2, 2)).
    The components are found again by replaying each run's generator: relative.draw_gmm_neighbours
    draws the components first (``rng.choice``), then the positions.
    """
    weights, means, covs = mixture
    chols = np.linalg.cholesky(covs)
    s = relative.setup(scen, n, "gmm", mixture=mixture)
    traj = scen.trajectory.kind
    nbrs, mu, ch = [], [], []
    for r in range(runs):
        nbrs.append(s.draw(generator(seed, "place", MODEL, n, traj, r)))
        rng = generator(seed, "place", MODEL, n, traj, r)
        comps = rng.choice(weights.size, size=s.metadata["n_ngb"], replace=False, p=weights)
        mu.append(means[comps])
        ch.append(chols[comps])
    return np.stack(nbrs), np.stack(mu), np.stack(ch)


def empirical_draws(results: Path, scen, n, runs, seed):
    """Real uM-A neighbourhoods: per run, the body-frame offsets of the neighbours within R_w of
    one robot at one step >= k_start of one uM-A run (drawn at random), padded with far-away
    points (beyond any sensing and metric: 1e6 m) to a common count."""
    traj = scen.trajectory.kind
    poses = traj_array(read_table(results / "sim" / "mma" / traj / f"N{n}.traj.parquet", "traj"))
    rng = generator(seed, "ablation-empirical", n, traj)
    rows = []
    for _ in range(runs):
        r = rng.integers(poses.shape[0])
        k = rng.integers(scen.k_start, poses.shape[1])
        i = rng.integers(n)
        x, y, th = poses[r, k, i]
        dx, dy = poses[r, k, :, 0] - x, poses[r, k, :, 1] - y
        c, s = math.cos(th), math.sin(th)
        off = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)
        off = np.delete(off, i, axis=0)
        rows.append(off[(off**2).sum(axis=1) <= scen.sensing.range**2])
    width = max(len(o) for o in rows)
    out = np.full((runs, width, 2), 1e6)
    for r, o in enumerate(rows):
        out[r, : len(o)] = o
    counts = np.array([len(o) for o in rows])
    return out, counts


def mixture_with_k(table: pd.DataFrame, n: int, traj: str, which: str):
    """The GMM of (N, traj) with K = N_ngb (``k-min``) or K = N (``k-max``) of the same fit."""
    sub = table[(table["n"] == n) & (table["traj"] == traj)]
    k = sub["n_components"].min() if which == "k-min" else sub["n_components"].max()
    sub = sub.assign(selected=sub["n_components"] == k)
    return gmm_components(sub, n, traj), int(k)


def variant_md(args, n: int) -> tuple[np.ndarray, str]:
    """Per-run M_d of the variant at N, and a note (K used, neighbour counts)."""
    scen, meta = paper_scenario(args.results, MODEL, args.traj, n)
    seed, runs = int(meta["seed"]), args.runs or int(meta["runs"])
    gmm = read_table(args.results / "calibration" / "gmm.parquet", "gmm")
    mixture = model_inputs(scen, n, gmm=gmm)["mixture"]
    note = f"K = {mixture[0].size}"
    if args.variant == "paper":
        res = relative.run(relative.setup(scen, n, "gmm", mixture=mixture), runs, seed)
        return run_means(res.md, scen.k_start), note
    if args.variant in ("k-min", "k-max"):
        mixture, k = mixture_with_k(gmm, n, args.traj, args.variant)
        res = relative.run(relative.setup(scen, n, "gmm", mixture=mixture), runs, seed)
        return run_means(res.md, scen.k_start), f"K = {k}"
    if args.variant == "count":
        s = relative.setup(scen, n, "gmm", mixture=mixture)
        m_mean = mean_neighbours(args.results, scen, n)
        m = int(round(m_mean))
        weights, means, covs = mixture
        draw = partial(
            relative.draw_gmm_neighbours,
            weights=weights,
            means=means,
            chols=np.linalg.cholesky(covs),
            n_ngb=m,
            min_distance=scen.robot.diameter,
        )
        s = s._replace(draw=draw, metadata={**s.metadata, "n_ngb": m})
        res = relative.run(s, runs, seed)
        return run_means(res.md, scen.k_start), f"{note}, {m} neighbours (uM-A: {m_mean:.2f})"
    traj = scen.trajectory
    states = kernel_states(seed, MODEL, n, traj.kind, n_runs=runs)
    ou_states = kernel_states(seed, "ablation-ou", MODEL, n, traj.kind, n_runs=runs)
    c = scen.controller
    th0 = 0.0
    migrate = args.variant == "migration"
    if migrate:
        v0 = reference_state(0.0, traj.code, traj.amplitude, traj.period)
        th0 = math.atan2(v0[1], v0[0])
    move = 0 if args.variant.endswith("frozen") else 1
    mig = (int(migrate), int(migrate), c.k_mig, c.k_nav, traj.code, traj.amplitude,
           traj.period, th0, move)  # fmt: skip
    if args.variant.startswith("empirical"):
        nbrs, counts = empirical_draws(args.results, scen, n, runs, seed)
        comps = (np.zeros_like(nbrs), np.zeros(nbrs.shape[:2] + (2, 2)))
        note = f"neighbours within R_w: {counts.mean():.1f} ({counts.min()}-{counts.max()})"
    else:
        nbrs, mu, ch = gmm_draws(scen, n, mixture, runs, seed)
        rot = np.array([[math.cos(th0), -math.sin(th0)], [math.sin(th0), math.cos(th0)]])
        nbrs, mu = nbrs @ rot.T, mu @ rot.T
        ch = np.einsum("ij,rnjk->rnik", rot, ch)
        comps = (mu, ch)
    ou_a = math.exp(-scen.dt / args.tau) if args.variant == "moving" else 1.0
    if args.variant == "moving":
        note += f", tau = {args.tau} s"
    md = run_variant(scen, nbrs, comps, states, ou_states, ou_a, mig)
    return run_means(md, scen.k_start), note


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--variant", choices=VARIANTS, required=True)
    ap.add_argument("--n", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--runs", type=int, default=None, help="default: the paper run's (80)")
    ap.add_argument("--tau", type=float, default=5.0, help="correlation time of 'moving' [s]")
    args = ap.parse_args()
    print("| variant | N | M_d uM-A | M_d uM-R (paper) | M_d variant | variant - paper | note |")
    print("|---|---|---|---|---|---|---|")
    for n in args.n:
        before = paper_md(args.results, MODEL, args.traj, n)
        after, note = variant_md(args, n)
        if args.variant in ("paper", "kernel") and args.runs is None:
            path = metrics_path(args.results, MODEL, args.traj, n)
            if not np.allclose(after, before, rtol=0, atol=1e-12):
                raise AssertionError(f"{args.variant} N={n} differs from {path}")
        reference = paper_md(args.results, "mma", args.traj, n)
        print(
            f"| {args.variant} | {n} | {fmt(interval(reference))} | {fmt(interval(before))} | "
            f"{fmt(interval(after))} | {fmt(difference_interval(after, before))} | {note} |"
        )


if __name__ == "__main__":
    main()
