"""Synthetic per-run tables (eq. 5 means, the ``summary`` artifact) for the stats, plots and
summary tests: each model's M_c is 0.1 + shift and its M_d 0.6 + shift, plus Gaussian noise."""

import numpy as np
import pandas as pd

NO_MC = ("mmc-recorded", "mmc-geometric", "meanfield")  # models that only produce M_d


def per_run_table(
    shifts,
    ns=(4, 10),
    ks=(3,),
    sens_n=None,
    sens_ks=(3, 5, 19),
    n_runs=20,
    seed=0,
    sd=0.01,
    sd_of=None,
    traj="eight",
):
    """Rows model, traj, n, run, k, mc, md; N = sens_n gets every k of sens_ks."""
    rng = np.random.default_rng(seed)
    rows = []
    for model, shift in shifts.items():
        s = (sd_of or {}).get(model, sd)
        for n in ns:
            for k in sens_ks if n == sens_n else ks:
                for run in range(n_runs):
                    mc = np.nan if model in NO_MC else 0.1 + shift + rng.normal(0, s)
                    rows.append(
                        {
                            "model": model,
                            "traj": traj,
                            "n": n,
                            "run": run,
                            "k": k,
                            "mc": mc,
                            "md": 0.6 + shift + rng.normal(0, s),
                        }
                    )
    return pd.DataFrame(rows)
