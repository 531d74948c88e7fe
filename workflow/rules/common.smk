# Shared helpers: config checks, wildcard constraints, paths, target lists.
import os
import subprocess
import sys

from flockpipe.configcheck import check_config
from flockpipe.provenance import code_fingerprint
from flockpipe.registry import MODELS, model_module
from flockpipe.scenario import scenario_config

check_config(config)

# What every job that builds a Scenario receives as its `scenario` param (the config sections
# Scenario.from_config reads), and the seed of every stochastic job: as params, so that a change
# of either reruns the jobs that read it.
SCENARIO = scenario_config(config)
SEED = config["seed"]

# Rules whose jobs run numba kernels, and the model each runs (None: its `model` wildcard).
# When a call will run any of them, onstart compiles those models' kernels once first
# (flockpipe.warm), so parallel jobs read the cache instead of compiling the same kernels.
KERNEL_RULES = {
    "simulate_submicro": None,
    "simulate_mma": None,
    "simulate_mma_uncalibrated": None,
    "perturbation_mma": "mma",
    "simulate_mmc": None,
    "simulate_mmr": None,
    "measure_speedups": None,
    "simulate_scale": "mma",
}


def warm_kernels():
    """Compile the kernels of the models that this call's pending jobs run."""
    models = {
        KERNEL_RULES[job.rule.name] or job.wildcards.model
        for job in workflow.dag.needrun_jobs()
        if job.rule.name in KERNEL_RULES
    }
    if not models:
        return
    os.makedirs("logs/warm_kernels", exist_ok=True)
    with open("logs/warm_kernels/warm.log", "w") as log:
        subprocess.run(
            [sys.executable, "-m", "flockpipe.warm", *sorted(models)],
            stdout=log,
            stderr=log,
            check=True,
        )


def script_path(rule):
    return os.path.join(
        workflow.basedir, "workflow", "scripts", os.path.basename(rule.script)
    )


def lazy(wildcards):
    """The module of the registry model a job runs (its `model` wildcard, "-uncal" aside)."""
    model = wildcards.model.removesuffix("-uncal")
    return [model_module(model)] if model in MODELS else []


def add_code_fingerprints(rules):
    """Add a `code` param to each of the rules that run a script, the fingerprint of the
    library modules its script imports, transitively (flockpipe.provenance). Scripts that run
    a registry model by name depend on that model's module too, through the `model` wildcard.
    """
    for rule_ in rules:
        if not rule_.script:
            continue
        script = script_path(rule_)
        if "model" in rule_.wildcard_names:
            rule_.set_params(
                code=lambda wc, script=script: code_fingerprint(script, lazy(wc))
            )
        else:
            rule_.set_params(code=code_fingerprint(script))


wildcard_constraints:
    n=r"\d+",
    traj="|".join(config["trajectory"]["kinds"]),


ALL_TARGETS = []

# The software environment of every rule (used with --use-conda; see workflow/envs/).
CONDA_ENV = "../envs/flockpipe.yaml"

N_ROBOTS = lookup(dpath="experiment/n_robots", within=config)
TRAJS = lookup(dpath="trajectory/kinds", within=config)
REPS = lookup(dpath="experiment/repetitions", within=config)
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
