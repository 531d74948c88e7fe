"""Section 3.2's kinematics test: effect size, its interval and the power of 20 runs, per N.

    python benchmarks/ablations/kinematics_power.py [--results results] [--resamples 2000]
        [--power-draws 2000] [--seed 2023] [--alpha 0.05]

Reads the run's per-run eq. 5 means (``summary/mma.runs.parquet``, ``summary/mma-nokin``),
figure eight, k = 3, metric M_c, and prints per N:

- the difference of the means over runs, without minus with kinematics [m], with its 95 %
  percentile bootstrap interval (the two sets resampled independently, as the U test treats
  them; scipy.stats.bootstrap, ``--resamples``, seeded);
- the common-language effect size A = U / (n_1 n_2) (the probability that a run without
  kinematics has the larger M_c) with its interval, and the paper's |A - 1/2| read back from its
  printed p-value (normal approximation of U without ties, n_1 = n_2 = 20; "< 0.001" is a bound);
- our two-sided Mann-Whitney p-value beside the paper's;
- the power at 20 runs each: the fraction of ``--power-draws`` pairs of 20 runs drawn with
  replacement from ours whose U test rejects at ``--alpha`` (a bootstrap power at the observed
  effect), and the fraction whose verdict is the paper's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from calibration_common import interval, with_interval
from scipy.stats import mannwhitneyu, norm

from flockpipe.analysis.markdown import markdown_table
from flockpipe.io import read_table
from flockpipe.scenario import MAIN_CASE

PAPER_P = {4: 0.001, 10: 0.026, 20: 0.116, 40: 0.001, 100: 0.001}  # Section 3.2
PAPER_BOUND = {4: True, 10: False, 20: False, 40: True, 100: True}  # True: printed "< 0.001"
PAPER_RUNS = 20


def paper_effect(p: float, runs: int = PAPER_RUNS) -> float:
    """|A - 1/2| of a two-sided U test of two samples of ``runs`` without ties with p-value p."""
    z = norm.isf(p / 2.0)
    return float(z * np.sqrt((2 * runs + 1) / (12.0 * runs * runs)))


def common_language(a: np.ndarray, b: np.ndarray) -> float:
    """A = U_a / (n_a n_b): P(a run of ``a`` > a run of ``b``), ties counting one half."""
    return float(mannwhitneyu(a, b, alternative="two-sided").statistic / (a.size * b.size))


def power(a, b, runs, alpha, draws, seed, paper_p, bound) -> tuple[float, float]:
    """(fraction rejecting at alpha, fraction with the paper's verdict) over ``draws`` pairs of
    ``runs`` runs drawn with replacement from a and b."""
    rng = np.random.default_rng(seed)
    p = np.array(
        [
            mannwhitneyu(rng.choice(a, runs), rng.choice(b, runs), alternative="two-sided").pvalue
            for _ in range(draws)
        ]
    )
    paper_rejects = bound or paper_p < alpha
    return float(np.mean(p < alpha)), float(np.mean((p < alpha) == paper_rejects))


def per_run_mc(table: pd.DataFrame, traj: str, n: int, k: int) -> np.ndarray:
    """Eq. 5 means of M_c,k of every run at (traj, N), in run order."""
    sub = table[(table["traj"] == traj) & (table["n"] == n) & (table["k"] == k)]
    return sub.sort_values("run")["mc"].to_numpy(dtype=np.float64)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--resamples", type=int, default=2000)
    ap.add_argument("--power-draws", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=2023)
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--k", type=int, default=3)
    a = ap.parse_args()
    runs = {
        m: read_table(a.results / "summary" / f"{m}.runs.parquet", "summary")
        for m in ("mma", "mma-nokin")
    }
    rows = []
    for n in sorted(PAPER_P):
        kin, nokin = (per_run_mc(runs[m], a.traj, n, a.k) for m in ("mma", "mma-nokin"))
        if kin.size == 0:
            continue
        diff = nokin.mean() - kin.mean()
        d_lo, d_hi = interval(
            (nokin, kin), lambda x, y: x.mean() - y.mean(), a.resamples, a.seed, paired=False
        )
        cl = common_language(nokin, kin)
        c_lo, c_hi = interval((nokin, kin), common_language, a.resamples, a.seed, paired=False)
        p_ours = float(mannwhitneyu(nokin, kin, alternative="two-sided").pvalue)
        rej, same = power(
            nokin, kin, PAPER_RUNS, a.alpha, a.power_draws, a.seed, PAPER_P[n], PAPER_BOUND[n]
        )
        bound = ">" if PAPER_BOUND[n] else ""
        rows.append(
            {
                "N": n,
                "runs": f"{kin.size}, {nokin.size}",
                "M_c nokin - kin [m]": with_interval(diff, float(d_lo), float(d_hi)),
                "A = P(nokin > kin)": with_interval(cl, float(c_lo), float(c_hi)),
                "|A - 1/2| ours": abs(cl - 0.5),
                "|A - 1/2| paper": f"{bound}{paper_effect(PAPER_P[n]):.3g}",
                "p ours": p_ours,
                "p paper": f"{'< ' if PAPER_BOUND[n] else ''}{PAPER_P[n]}",
                "power at 20 runs": rej,
                "P(paper's verdict)": same,
            }
        )
    print(markdown_table(pd.DataFrame(rows)))


if __name__ == "__main__":
    main()
