# Shared helpers: config checks, wildcard constraints, paths, target lists.
import os
import sys

from flockpipe.configcheck import check_config

check_config(config)

# Each job compiles numba kernels into its own cache directory: parallel jobs never race on
# one cache index (DESIGN.md, Snakemake pitfalls); a job's second run reuses its cache.
NUMBA_CACHE = ".numba_cache"

wildcard_constraints:
    n=r"\d+",
    traj="|".join(config["trajectory"]["kinds"]),


ALL_TARGETS = []

N_ROBOTS = lookup(dpath="experiment/n_robots", within=config)
TRAJS = lookup(dpath="trajectory/kinds", within=config)
REPS = lookup(dpath="experiment/repetitions", within=config)
SEED = config["seed"]


def metric_ks(n):
    """Metric k values recorded for a flock of n robots: metrics.k, plus the sensitivity ks at its N."""
    ks = set(config["metrics"]["k"])
    if int(n) == config["metrics"]["sensitivity"]["n_robots"]:
        ks |= set(config["metrics"]["sensitivity"]["k"])
    return sorted(ks)


def sim_metrics(model, traj, n):
    return f"results/sim/{model}/{traj}/N{n}.metrics.parquet"


def sim_traj(model, traj, n):
    return f"results/sim/{model}/{traj}/N{n}.traj.parquet"
