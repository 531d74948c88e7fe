"""Does the migration term compress uM-A's flock? uM-A with one migration gain set to zero.

    python benchmarks/ablations/mma_migration.py [--n 40 100] [--set k_nav=0] [--traj eight]
        [--runs 20] [--results results]

uM-A (Section 3; ``flockpipe.models.absolute``) at the paper run's scenario, motor gain, seed
and runs, with ONE controller gain replaced (``--set k_nav=0``: no navigational feedback
s(p_ref - p_i), the term that pulls every robot towards the reference point; ``--set k_mig=0``:
no velocity feed-forward). ``--set`` left out reruns the paper's uM-A and checks that it equals
the paper run. Prints uM-A's M_d before and after, with 95 % percentile bootstrap intervals over
runs, and uM-R (GMM)'s M_d of the paper run beside them.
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
    metrics_path,
    paper_md,
    paper_scenario,
    run_means,
)

from flockpipe.analysis.markdown import markdown_table
from flockpipe.models import absolute
from flockpipe.scenario import MAIN_CASE


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[40, 100])
    ap.add_argument("--set", default=None, help="one controller gain, e.g. k_nav=0")
    ap.add_argument("--traj", default=MAIN_CASE.traj)
    ap.add_argument("--runs", type=int, default=None, help="default: the paper run's (20)")
    ap.add_argument("--results", type=Path, default=Path("results"))
    args = ap.parse_args()
    rows = []
    for n in args.n:
        scen, meta = paper_scenario(args.results, "mma", args.traj, n)
        change = "none"
        if args.set:
            name, value = args.set.split("=")
            scen = scen.with_(**{name: float(value)})
            change = args.set
        runs = args.runs or int(meta["runs"])
        res = absolute.run(absolute.setup(scen, n, record_traj=False), runs, int(meta["seed"]))
        after = run_means(res.md, scen.k_start)
        before = paper_md(args.results, "mma", args.traj, n)
        if args.set is None and args.runs is None:
            np.testing.assert_allclose(after, before, rtol=0, atol=1e-12)
        has_mmr = metrics_path(args.results, "mmr-gmm", args.traj, n).exists()
        mmr = fmt(interval(paper_md(args.results, "mmr-gmm", args.traj, n))) if has_mmr else "-"
        rows.append(
            {
                "N": n,
                "change": change,
                "M_d uM-A (paper)": fmt(interval(before)),
                "M_d uM-A (changed)": fmt(interval(after)),
                "changed - paper": fmt(difference_interval(after, before)),
                "M_d uM-R GMM (paper)": mmr,
            }
        )
    print(markdown_table(pd.DataFrame(rows)))


if __name__ == "__main__":
    main()
