"""uM-C (recorded) against uM-A on M_d, per N, with the error split into its measured causes.

    python benchmarks/mmc_population.py [--results results] [--traj eight] [--k 3]

Reads what ``snakemake all`` wrote: Table 1 (``calibration/transitions.parquet``: the recorded
probabilities, N_ngb and the uM-A population's mean zone counts) and the metrics of uM-A and
uM-C (recorded). Prints a Markdown table, one row per N:

- the population's mean counts N_R, N_F, N_A in uM-A beside the chains' stationary ones, and the
  largest relative difference of the three;
- M_d (eq. 5 mean over k >= k_start and runs) of uM-A and of uM-C, and their difference;
- that difference split in three parts that add up to it exactly:
  * ``transient``: uM-C's simulated mean minus the expectation of M_d over the chains'
    stationary law (each of the N_ngb neighbours independent, so the counts are multinomial):
    the start of eqs. 10-12 not yet forgotten at k_start, and sampling noise;
  * ``population``: that expectation minus the same with the uM-A population's mean zone
    fractions: the chains' stationary counts differing from the population they were recorded on;
  * ``independence``: the latter minus uM-A's M_d: uM-A's neighbours are not independent (a robot
    whose nearest neighbour is close tends to have its second close too), which moves the mean
    of the non-linear M_d,k = min(N_F, max(0, k - N_R)) / k at equal mean counts.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import multinomial

from flockpipe.analysis.markdown import markdown_table
from flockpipe.calibration.transitions import (
    ZONES,
    population_occupancy,
    recorded_probabilities,
    stationary_counts,
)
from flockpipe.models.canonical import UNVISITED_P, md_from_counts
from flockpipe.scenario import MAIN_CASE


def expected_md(fractions: np.ndarray, n_ngb: int, k: int) -> float:
    """E[M_d,k] of N_ngb neighbours, each independently in zone R, F, A with ``fractions``."""
    r, f = np.meshgrid(np.arange(n_ngb + 1), np.arange(n_ngb + 1), indexing="ij")
    ok = r + f <= n_ngb
    r, f = r[ok], f[ok]
    counts = np.stack([r, f, n_ngb - r - f], axis=1)
    pmf = multinomial.pmf(counts, n_ngb, fractions / fractions.sum())
    md = np.array([md_from_counts(float(a), float(b), k) for a, b in zip(r, f, strict=True)])
    return float(np.sum(pmf * md))


def md_mean(path: Path, k: int, k_start: int) -> float:
    """Eq. 5 mean of M_d,k over steps k >= k_start, then over runs."""
    m = pd.read_parquet(path, columns=["run", "step", "k", "md"])
    m = m[(m["k"] == k) & (m["step"] >= k_start)]
    return float(m.groupby("run")["md"].mean().mean())


def population_row(table: pd.DataFrame, results: Path, traj: str, n: int, k: int, k_start: int):
    """One row of the printed table for flock size ``n``."""
    sub = table[(table["traj"] == traj) & (table["n"] == n)]
    n_ngb = int(sub["n_ngb"].iloc[0])
    population = population_occupancy(table, n, traj)
    # the chains' probabilities, as uM-C (recorded) takes them: a zone never visited gets
    # outflow UNVISITED_P
    p = np.nan_to_num(recorded_probabilities(table, n, traj), nan=UNVISITED_P)
    chains = stationary_counts(p, n_ngb)
    md_a = md_mean(results / "sim" / "mma" / traj / f"N{n}.metrics.parquet", k, k_start)
    md_c = md_mean(results / "sim" / "mmc-recorded" / traj / f"N{n}.metrics.parquet", k, k_start)
    e_chain = expected_md(chains, n_ngb, k)
    e_pop = expected_md(population, n_ngb, k)
    row = {"N": n, "N_ngb": n_ngb}
    for z, a, c in zip(ZONES, population, chains, strict=True):
        row[f"N_{z} uM-A"], row[f"N_{z} chains"] = a, c
    gap = np.abs(chains - population)
    row["max rel. diff"] = float(np.max(np.where(gap > 0, gap / np.maximum(population, 1e-300), 0)))
    row |= {"M_d uM-A": md_a, "M_d uM-C": md_c, "error": md_c - md_a}
    row |= {
        "transient": md_c - e_chain,
        "population": e_chain - e_pop,
        "independence": e_pop - md_a,
    }
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--k", type=int, default=3, help="M_d's k (default 3)")
    ap.add_argument("--k-start", type=int, default=400, help="first step of eq. 5's mean")
    args = ap.parse_args()
    table = pd.read_parquet(args.results / "calibration" / "transitions.parquet")
    ns = sorted(int(n) for n in table.loc[table["traj"] == args.traj, "n"].unique())
    have = [
        n for n in ns
        if (args.results / "sim" / "mmc-recorded" / args.traj / f"N{n}.metrics.parquet").exists()
    ]  # fmt: skip
    rows = [population_row(table, args.results, args.traj, n, args.k, args.k_start) for n in have]
    print(markdown_table(pd.DataFrame(rows)))


if __name__ == "__main__":
    main()
