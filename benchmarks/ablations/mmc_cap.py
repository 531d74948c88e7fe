"""Why uM-C (geometric) gives the same M_d at N = 40 and 100: its inputs, one change at a time.

    python benchmarks/ablations/mmc_cap.py [--n 40 100] [--n-ngb paper|uncapped|VALUE]
        [--speed paper|per-n] [--runs 40] [--results results] [--traj eight]

uM-C (geometric) at N takes three numbers (Section 4): N_ngb = min(23, N - 1) (eq. 18), the
probabilities of eq. 9 (P_T of eq. 8 at one measured speed V, times one fitted Gamma of Table 2)
and the initial fractions of eqs. 10-12. At N = 40 and 100 all three are the same, so the two
run sets are draws of one law on two random streams. Each option changes ONE input:

- ``--n-ngb uncapped``: N_ngb = N - 1 (every other robot a neighbour); ``--n-ngb measured``: the
  mean number of neighbours within R_w of a uM-A robot at that N (rounded; the paper run's uM-A
  trajectories, every 10th step >= k_start); or ``--n-ngb VALUE``: that N_ngb at every N; instead
  of eq. 18's min(23, N - 1);
- ``--speed per-n``: V of eq. 8 measured at that N (the mean over the perturbation runs of N,
  ``calibration/perturbation/N{n}.speed.parquet``), instead of Table 2's one V.

Prints, per N, uM-A's M_d, the paper's uM-C (geometric), the variant (same seed and streams:
``--n-ngb paper --speed paper`` must reproduce the paper run, which is checked), each with a 95 %
percentile bootstrap interval over runs, and the change of M_d from the first N to each N.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from ablation_common import (
    difference_interval,
    fmt,
    interval,
    mean_neighbours,
    paper_md,
    paper_scenario,
    run_means,
)

from flockpipe.analysis.markdown import markdown_table
from flockpipe.calibration.inputs import model_inputs
from flockpipe.io import read_table
from flockpipe.models import canonical
from flockpipe.scenario import MAIN_CASE

MODEL = "mmc-geometric"


def chains_setup(scen, n: int, options: dict, n_ngb: int | None) -> canonical.Setup:
    """canonical.setup of uM-C (geometric) at N, with N_ngb replaced by ``n_ngb`` if given (the
    same probabilities, initial fractions, streams and provenance otherwise)."""
    s = canonical.setup(scen, n, "geometric", **options)
    if n_ngb is None or n_ngb == s.metadata["n_ngb"]:
        return s
    table = canonical.shared_table(tuple(s.metadata["p"]), n_ngb)
    md_rows = canonical.md_table(table.counts, s.ks)
    return s._replace(table=table, md_rows=md_rows, metadata={**s.metadata, "n_ngb": n_ngb})


def perturbation_speed(results: Path, n: int) -> float:
    """V at N: the mean over the perturbation runs of N of each run's mean speed [m/s]."""
    table = read_table(results / "calibration" / "perturbation" / f"N{n}.speed.parquet", "speed")
    return float(table["speed"].mean())


def variant_md(args, n: int) -> tuple[np.ndarray, str]:
    """Per-run M_d of the variant at N and a note (N_ngb, V)."""
    scen, meta = paper_scenario(args.results, MODEL, args.traj, n)
    seed, runs = int(meta["seed"]), args.runs or int(meta["runs"])
    gamma = read_table(args.results / "calibration" / "gamma.parquet", "gamma")
    options = model_inputs(scen, n, gamma=gamma)
    if args.speed == "per-n":
        options["speed"] = perturbation_speed(args.results, n)
    if args.n_ngb == "paper":
        n_ngb = None
    elif args.n_ngb == "uncapped":
        n_ngb = n - 1
    elif args.n_ngb == "measured":
        n_ngb = int(round(mean_neighbours(args.results, scen, n)))
    else:
        n_ngb = int(args.n_ngb)
    s = chains_setup(scen, n, options, n_ngb)
    res = canonical.run(s, runs, seed)
    note = f"N_ngb = {s.metadata['n_ngb']}, V = {options['speed']:.4f} m/s"
    return run_means(res.md, scen.k_start), note


def change(values: np.ndarray, first: np.ndarray) -> str:
    """mean(values) - mean(first) with its interval; '-' for the first N itself."""
    return "-" if values is first else fmt(difference_interval(values, first))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--n-ngb", default="paper", help="paper, uncapped, measured or a number")
    ap.add_argument("--speed", choices=("paper", "per-n"), default="paper")
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--runs", type=int, default=None, help="default: the paper run's (40)")
    args = ap.parse_args()
    rows, first = [], {}
    for n in args.n:
        before = paper_md(args.results, MODEL, args.traj, n)
        after, note = variant_md(args, n)
        if args.n_ngb == "paper" and args.speed == "paper" and args.runs is None:
            np.testing.assert_allclose(after, before, rtol=0, atol=1e-12)
        reference = paper_md(args.results, "mma", args.traj, n)
        if not first:
            first = {"uM-A": reference, "paper": before, "variant": after}
        base = f"change from N = {args.n[0]}"
        rows.append(
            {
                "N": n,
                "M_d uM-A": fmt(interval(reference)),
                "M_d uM-C geometric (paper)": fmt(interval(before)),
                "M_d variant": fmt(interval(after)),
                f"uM-A {base}": change(reference, first["uM-A"]),
                f"paper {base}": change(before, first["paper"]),
                f"variant {base}": change(after, first["variant"]),
                "variant": note,
            }
        )
    print(markdown_table(pd.DataFrame(rows)))


if __name__ == "__main__":
    main()
