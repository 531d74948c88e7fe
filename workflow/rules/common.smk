# Shared helpers: config checks, wildcard constraints, paths, target lists.
import os
import sys

from flockpipe.configcheck import check_config
from flockpipe.jobs import code_fingerprint

check_config(config)

# Code that every simulation depends on. Rules pass code_fingerprint(...) of the modules they
# run as a param: Snakemake's params rerun trigger then reruns a job when that code changes.
CODE_CORE = [
    "control.py",
    "kinematics.py",
    "sensing.py",
    "metrics.py",
    "rng.py",
    "scenario.py",
    "trig.py",
    "indexing.py",
    "models/base.py",
]


wildcard_constraints:
    n=r"\d+",
    traj="|".join(config["trajectory"]["kinds"]),


ALL_TARGETS = []

# The software environment of every rule (used with --use-conda; see workflow/envs/).
CONDA_ENV = "../envs/flockpipe.yaml"

N_ROBOTS = lookup(dpath="experiment/n_robots", within=config)
TRAJS = lookup(dpath="trajectory/kinds", within=config)
REPS = lookup(dpath="experiment/repetitions", within=config)
SEED = config["seed"]
# Models with trajectories (their summaries flag flocks that broke apart).
SPATIAL_MODELS = ["mma", "mma-nokin", "submicro", "submicro-kin"]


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


def motor_calibration(wildcards):
    """The uM-A rules read the sub-uM motor calibration when mma.calibrate is true."""
    if config["mma"]["calibrate"]:
        return "results/calibration/motor.parquet"
    return []
