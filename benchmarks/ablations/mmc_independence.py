"""What the independence part of uM-C (recorded)'s M_d error is made of, measured in uM-A.

    python benchmarks/ablations/mmc_independence.py [--n 40 100] [--classes 1 2 4 8]
        [--results results] [--traj eight] [--k 3]

benchmarks/mmc_population.py splits uM-C (recorded)'s M_d error into transient, population and
independence; the last (about -0.09 at N = 100) is E[M_d,k] of N_ngb neighbours each
independently in R, F, A with uM-A's mean zone fractions, minus uM-A's M_d. uM-C gives every
robot the same law. This script asks how much of that part is heterogeneity between robots
(a robot in the flock's compressed core has more neighbours in R than one at its edge) and how
much is dependence between the neighbours of one robot at one step.

From the uM-A trajectories of the paper run, for every run, step k >= k_start and robot: its
N_ngb nearest neighbours' zone counts (N_R, N_F, N_A), its M_d,k = min(N_F, max(0, k - N_R)) / k
(``canonical.md_from_counts``; their mean is uM-A's M_d), and its class: the rank of its distance
to the flock's centroid at that step, cut into C classes of equal size (C = 1: one class, the
paper's uM-C). Per run and C:

    E_C = sum_c w_c E_multinomial[M_d,k | N_ngb, fractions of class c],

the M_d of a uM-C whose chains keep uM-A's zone fractions in each class and are independent
within it. E_1 - M_d is mmc_population.py's independence part (there pooled over runs);
E_1 - E_C is what C classes of robots recover (heterogeneity), E_C - M_d what is left
(dependence within a class). Beside them, per run:

- ``Var N_R / binomial``: the variance of N_R over robot-steps over the binomial variance
  N_ngb f_R (1 - f_R) that independent neighbours with the same mean would have (below 1: uM-A's
  zone R holds its count more tightly than independent draws: few robots fit in it);
- ``E_R``: E[M_d,k] with uM-A's own law of N_R and, given N_R, the other neighbours each in F
  independently (uM-A's share of F among F and A): E_1 - E_R is what the law of N_R alone
  accounts for, E_R - M_d what the dependence of N_F on the rest leaves.

Printed with 95 % percentile bootstrap intervals over runs.
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
from ablation_common import fmt, interval, paper_md, paper_scenario
from scipy.stats import binom

from flockpipe.analysis.markdown import markdown_table
from flockpipe.geometry import n_neighbours
from flockpipe.io import read_table, traj_array
from flockpipe.scenario import MAIN_CASE

_POP = Path(__file__).resolve().parents[1] / "mmc_population.py"
_spec = importlib.util.spec_from_file_location("mmc_population", _POP)
mmc_population = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mmc_population)


def robot_steps(xy: np.ndarray, n_ngb: int, r_r: float, r_a: float):
    """Zone counts of each robot's N_ngb nearest and each robot's centroid-distance rank.

    xy (S, N, 2) one run's positions [m]. Returns counts (S, N, 3) int of (N_R, N_F, N_A) and
    rank (S, N) in [0, 1): the robot's rank of distance to the step's centroid over N (0: central).
    """
    n_t, n, _ = xy.shape
    counts = np.empty((n_t, n, 3), dtype=np.int64)
    rank = np.empty((n_t, n))
    for k in range(n_t):
        d = np.sqrt(((xy[k, :, None, :] - xy[k, None, :, :]) ** 2).sum(axis=-1))
        np.fill_diagonal(d, np.inf)
        near = np.partition(d, n_ngb - 1, axis=1)[:, :n_ngb]
        counts[k, :, 0] = (near < r_r).sum(axis=1)
        counts[k, :, 2] = (near > r_a).sum(axis=1)
        counts[k, :, 1] = n_ngb - counts[k, :, 0] - counts[k, :, 2]
        centre = np.linalg.norm(xy[k] - xy[k].mean(axis=0), axis=1)
        rank[k] = np.argsort(np.argsort(centre, kind="stable"), kind="stable") / n
    return counts, rank


def md_of(counts: np.ndarray, k: int) -> np.ndarray:
    """M_d,k of zone counts (..., 3): min(N_F, max(0, k - N_R)) / k."""
    return np.minimum(counts[..., 1], np.maximum(0, k - counts[..., 0])) / k


def class_expectation(counts, rank, n_classes: int, n_ngb: int, k: int) -> float:
    """E_C: the class-weighted E[M_d,k] of independent neighbours with each class's fractions."""
    cls = np.minimum((rank * n_classes).astype(int), n_classes - 1)
    total = 0.0
    for c in range(n_classes):
        sel = counts[cls == c]
        if sel.size:
            fractions = sel.sum(axis=0) / sel.sum()
            total += sel.shape[0] / cls.size * mmc_population.expected_md(fractions, n_ngb, k)
    return total


def r_law_expectation(counts: np.ndarray, n_ngb: int, k: int) -> float:
    """E_R: E[M_d,k] with uM-A's own law of N_R, each of the other N_ngb - N_R neighbours
    independently in F with uM-A's share of F among F and A (N_F | N_R binomial)."""
    n_r = counts[..., 0].ravel()
    p_r = np.bincount(n_r, minlength=n_ngb + 1) / n_r.size
    q = counts[..., 1].sum() / (counts[..., 1].sum() + counts[..., 2].sum())
    total = 0.0
    for r in np.flatnonzero(p_r):
        f = np.arange(n_ngb - r + 1)
        total += p_r[r] * np.sum(binom.pmf(f, n_ngb - r, q) * np.minimum(f, max(0, k - r)) / k)
    return float(total)


def run_table(args, n: int) -> dict:
    """One row: uM-A's M_d, then E_C - M_d per C, per-run bootstrap intervals."""
    scen, _ = paper_scenario(args.results, "mma", args.traj, n)
    D, eps = scen.controller.D, scen.eps
    n_ngb = n_neighbours(n, D, scen.sensing.range)
    path = args.results / "sim" / "mma" / args.traj / f"N{n}.traj.parquet"
    poses = traj_array(read_table(path, "traj"))
    md_runs, parts = [], {c: [] for c in args.classes}
    disp, r_law = [], []
    for r in range(poses.shape[0]):
        counts, rank = robot_steps(poses[r, scen.k_start :, :, :2], n_ngb, D - eps, D + eps)
        md_runs.append(md_of(counts, args.k).mean())
        for c in args.classes:
            parts[c].append(class_expectation(counts, rank, c, n_ngb, args.k))
        r_law.append(r_law_expectation(counts, n_ngb, args.k))
        f_r = counts[..., 0].mean() / n_ngb
        disp.append(counts[..., 0].var() / (n_ngb * f_r * (1 - f_r)))
    md_runs = np.array(md_runs)
    paper = paper_md(args.results, "mma", args.traj, n, args.k)
    row = {"N": n, "N_ngb": n_ngb, "M_d uM-A (counts)": fmt(interval(md_runs))}
    row["M_d uM-A (metrics)"] = fmt(interval(paper))
    row["Var N_R / binomial"] = fmt(interval(np.array(disp)))
    for c in args.classes:
        row[f"E_{c} - M_d"] = fmt(interval(np.array(parts[c]) - md_runs))
    row["E_R - M_d"] = fmt(interval(np.array(r_law) - md_runs))
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--classes", type=int, nargs="+", default=[1, 2, 4, 8])
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--k", type=int, default=3)
    ap.add_argument("--results", type=Path, default=Path("results"))
    args = ap.parse_args()
    print(markdown_table(pd.DataFrame([run_table(args, n) for n in args.n])))


if __name__ == "__main__":
    main()
