"""Beyond the paper: uM-C (recorded) with C classes of robots by their place in the flock.

    python benchmarks/ablations/mmc_classes.py [--n 40 100] [--classes 1 2 4] [--runs 40]
        [--results results] [--traj eight]

uM-C (Section 4) gives every robot one law: the recorded probabilities of Table 1, counted over
all robots. benchmarks/ablations/mmc_independence.py measures that most of uM-C's M_d error at
N = 40 and 100 is heterogeneity: robots near the flock's centroid have more neighbours in zone R
than robots at its edge. This variant records Table 1 per class (the rank of robot i's distance
to the centroid at step k, cut into C classes of equal size; a transition of a neighbour of i
from k to k + 1 is counted in i's class at k, on the same N_ngb-nearest population as
``flockpipe.calibration.transitions``), then runs one uM-C (recorded) per class with the library's
model (``flockpipe.models.canonical``, N chains each, its own random streams) and averages their
M_d with the classes' equal weights. C = 1 is the paper's uM-C, recounted here (its
probabilities must equal Table 1's: checked).

Prints per N and C: the per-class probabilities' range, uM-A's M_d, the paper's uM-C (recorded)
and the variant, with 95 % percentile bootstrap intervals over runs, and the variant's error.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from ablation_common import difference_interval, fmt, interval, paper_md, paper_scenario, run_means

from flockpipe.analysis.markdown import markdown_table
from flockpipe.calibration.inputs import recorded_chain_probabilities
from flockpipe.calibration.transitions import probabilities
from flockpipe.geometry import n_neighbours
from flockpipe.io import read_table, traj_array
from flockpipe.models import canonical
from flockpipe.scenario import MAIN_CASE

MODEL = "mmc-recorded"


def class_counts(xy: np.ndarray, n_ngb: int, r_r: float, r_a: float, classes) -> list:
    """Transition counts (C, 3, 3) per C in ``classes`` of one run's positions xy (S, N, 2) [m],
    steps 0 .. S-2.

    counts[c, X, Y]: neighbour-steps of robots of class c at k (centroid-distance rank) whose
    neighbour j, among their N_ngb nearest at k and at k + 1, went from zone X to zone Y.
    """
    n_t, n, _ = xy.shape
    counts = [np.zeros((c, 3, 3), dtype=np.int64) for c in classes]
    rows = np.arange(n)[:, None]

    def state(k):
        d = np.sqrt(((xy[k, :, None, :] - xy[k, None, :, :]) ** 2).sum(axis=-1))
        np.fill_diagonal(d, np.inf)
        near = np.zeros((n, n), dtype=bool)
        near[rows, np.argpartition(d, n_ngb - 1, axis=1)[:, :n_ngb]] = True
        zone = np.where(d < r_r, 0, np.where(d <= r_a, 1, 2))
        centre = np.linalg.norm(xy[k] - xy[k].mean(axis=0), axis=1)
        rank = np.argsort(np.argsort(centre, kind="stable"), kind="stable")
        return near, zone, rank

    near0, zone0, cls0 = state(0)
    for k in range(n_t - 1):
        near1, zone1, cls1 = state(k + 1)
        i, j = np.nonzero(near0 & near1)
        for c, out in zip(classes, counts, strict=True):
            np.add.at(out, (np.minimum(cls0[i] * c // n, c - 1), zone0[i, j], zone1[i, j]), 1)
        near0, zone0, cls0 = near1, zone1, cls1
    return counts


def class_probabilities(results: Path, scen, n: int, traj: str, classes) -> list:
    """Per C in ``classes``: (C, 4) recorded (p_R-F, p_F-R, p_F-A, p_A-F) per class from uM-A's
    trajectories at N (one pass over them)."""
    poses = traj_array(read_table(results / "sim" / "mma" / traj / f"N{n}.traj.parquet", "traj"))
    D, eps = scen.controller.D, scen.eps
    n_ngb = n_neighbours(n, D, scen.sensing.range)
    totals = [np.zeros((c, 3, 3), dtype=np.int64) for c in classes]
    for r in range(poses.shape[0]):
        run = class_counts(poses[r, scen.k_start :, :, :2], n_ngb, D - eps, D + eps, classes)
        totals = [t + c for t, c in zip(totals, run, strict=True)]
    out = []
    for total in totals:
        m = np.array([probabilities(c) for c in total])  # (C, 3, 3) p_X-Y
        p = np.stack([m[:, 0, 1], m[:, 1, 0], m[:, 1, 2], m[:, 2, 1]], axis=1)
        out.append(np.where(np.isnan(p), canonical.UNVISITED_P, p))
    return out


def variant_md(args, n: int, n_classes: int, p: np.ndarray) -> np.ndarray:
    """Per-run M_d (runs,) of the mixture of C = n_classes uM-C at N with probabilities p (C, 4)."""
    scen, meta = paper_scenario(args.results, MODEL, args.traj, n)
    seed, runs = int(meta["seed"]), args.runs or int(meta["runs"])
    if n_classes == 1:
        table = read_table(args.results / "calibration" / "transitions.parquet", "transitions")
        np.testing.assert_allclose(p[0], recorded_chain_probabilities(table, n, args.traj))
    md = np.zeros(runs)
    for c in range(n_classes):
        s = canonical.setup(scen, n, "recorded", p=p[c])
        model = MODEL if n_classes == 1 else f"{MODEL}-class{c}of{n_classes}"
        s = s._replace(metadata={**s.metadata, "model": model})
        md += run_means(canonical.run(s, runs, seed).md, scen.k_start) / n_classes
    return md


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--classes", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--runs", type=int, default=None, help="default: the paper run's (40)")
    ap.add_argument("--results", type=Path, default=Path("results"))
    args = ap.parse_args()
    rows = []
    for n in args.n:
        reference = paper_md(args.results, "mma", args.traj, n)
        before = paper_md(args.results, MODEL, args.traj, n)
        scen, _ = paper_scenario(args.results, MODEL, args.traj, n)
        probs = class_probabilities(args.results, scen, n, args.traj, args.classes)
        for c, p in zip(args.classes, probs, strict=True):
            after = variant_md(args, n, c, p)
            rows.append(
                {
                    "N": n,
                    "C": c,
                    "p_R-F range": f"{p[:, 0].min():.3f}-{p[:, 0].max():.3f}",
                    "p_F-R range": f"{p[:, 1].min():.3f}-{p[:, 1].max():.3f}",
                    "M_d uM-A": fmt(interval(reference)),
                    "M_d uM-C (paper)": fmt(interval(before)),
                    "M_d variant": fmt(interval(after)),
                    "error (paper)": fmt(difference_interval(before, reference)),
                    "error (variant)": fmt(difference_interval(after, reference)),
                }
            )
    print(markdown_table(pd.DataFrame(rows)))


if __name__ == "__main__":
    main()
