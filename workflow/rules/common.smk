# Shared helpers, first included: config checks, wildcard constraints, the model lists (from
# the one registry, src/flockpipe/registry.py), paths, and final_outputs(), every target of `all`.
import os
import re
import subprocess
import sys

from flockpipe.configcheck import check_config
from flockpipe.provenance import code_fingerprint
from flockpipe.registry import (
    MODELS,
    SPATIAL,
    main_models,
    model_module,
    names_by_option,
    stage_models,
)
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
    "design_run": None,
    "design_optimise": None,
    "design_check": None,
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


# Rules without a `model` wildcard that run registry models by name: rule -> those models.
RULE_MODELS = {"kinematics_cost": ("mma", "mma-nokin")}


def add_code_fingerprints(rules):
    """Add a `code` param to each of the rules that run a script, the fingerprint of the
    library modules its script imports, transitively (flockpipe.provenance). Scripts that run
    a registry model by name depend on that model's module too, through the `model` wildcard
    or RULE_MODELS.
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
            named = [model_module(m) for m in RULE_MODELS.get(rule_.name, ())]
            rule_.set_params(code=code_fingerprint(script, named))


wildcard_constraints:
    n=r"\d+",
    traj="|".join(config["trajectory"]["kinds"]),


# The software environment of every rule (used with --use-conda; see workflow/envs/).
CONDA_ENV = "../envs/flockpipe.yaml"

N_ROBOTS = lookup(dpath="experiment/n_robots", within=config)
TRAJS = lookup(dpath="trajectory/kinds", within=config)
REPS = lookup(dpath="experiment/repetitions", within=config)
MMC_N = lookup(dpath="mmc/n_robots", within=config)
MMC_SIM_N = sorted(set(MMC_N) | set(N_ROBOTS))

# Model lists, each derived from the registry.
# Models with trajectories (their summaries flag flocks that broke apart).
SPATIAL_MODELS = [m for m in MODELS if m in SPATIAL]
SUBMICRO_MODELS = names_by_option("flockpipe.models.submicro", "mode")
SUBMICRO = [SUBMICRO_MODELS[m] for m in config["submicro"]["modes"]]
MMA_MODELS = stage_models("mma")
MMC_MODELS = stage_models("mmc")
MMR_MODELS = stage_models("mmr")
# One model per level, richest first (Figures 14 and 15).
PAPER_MODELS = main_models()

# Figures named figNN[a|b]_what so that they sort in the paper's order.
FIGDIR = "results/figures"
# fig -> metric, models, x axis (n or k)
MODEL_FIGURES = {
    "04a_submicro_mc": ("mc", ["submicro", "submicro-kin", "mma"], "n"),
    "04b_submicro_md": ("md", ["submicro", "submicro-kin", "mma"], "n"),
    "14a_models_mc": ("mc", PAPER_MODELS, "n"),
    "14b_models_md": ("md", PAPER_MODELS, "n"),
    "15a_sensitivity_mc": ("mc", PAPER_MODELS, "k"),
    "15b_sensitivity_md": ("md", PAPER_MODELS, "k"),
}
SNAPSHOT_FIGURES = {"02": "submicro", "03": "mma"}
# fig -> metric, models (Figures 11A/B: GMM neighbourhood; 13: lattice neighbourhood)
MMR_FIGURES = {
    "11a_mmr_gmm_mc": ("mc", ["mma", "mmr-gmm"]),
    "11b_mmr_gmm_md": ("md", ["mma", "mmr-gmm"]),
    "13_mmr_lattice_mc": ("mc", ["mma", "mmr-lattice"]),
}
# The comparison tables of rule compare_paper (workflow/rules/paper.smk), each a Parquet
# artifact and a CSV, and the Markdown of all of them.
PAPER_COMPARISONS = ("table1", "trends", "claims", "table2", "pvalues", "table3")
PAPER_STATS = "results/stats/paper_{}.parquet"
PAPER_TABLES = "results/tables/paper_{}.csv"
PAPER_MD = "results/tables/paper_comparison.md"
MMR_GMM = "results/calibration/gmm.parquet"
MMR_LATTICE = "results/calibration/lattice.parquet"


def metric_ks(n):
    """Metric k values recorded for a flock of n robots: metrics.k, plus the sensitivity ks at its N."""
    ks = set(config["metrics"]["k"])
    if int(n) == config["metrics"]["sensitivity"]["n_robots"]:
        ks |= set(config["metrics"]["sensitivity"]["k"])
    return sorted(ks)


# The artifacts of a simulation job, every stage's rule writing the same patterns.
SIM_METRICS = "results/sim/{model}/{traj}/N{n}.metrics.parquet"
SIM_TRAJ = "results/sim/{model}/{traj}/N{n}.traj.parquet"


def sim_metrics(model, traj, n):
    return SIM_METRICS.format(model=model, traj=traj, n=n)


def sim_traj(model, traj, n):
    return SIM_TRAJ.format(model=model, traj=traj, n=n)


def one_of(names):
    """A wildcard constraint that matches exactly the given names."""
    return "|".join(map(re.escape, names))


def motor_calibration(wildcards):
    """The sub-uM motor calibration when mma.calibrate is true: read by the perturbation runs
    and, through model_motor, by the jobs of the models that take it."""
    if config["mma"]["calibrate"]:
        return rules.calibrate_motor.output[0]
    return []


def model_motor(wildcards):
    """The motor calibration, for a job whose model (wildcard `model`) takes it (registry)."""
    return motor_calibration(wildcards) if MODELS[wildcards.model].motor else []


def calibration_tables():
    """{table name (flockpipe.calibration.inputs.TABLES): its path, an output of its rule}."""
    return {
        "transitions": rules.extract_transitions.output.table,
        "gamma": rules.fit_gamma.output.gamma,
        "gmm": rules.gmm_table.output[0],
        "lattice": rules.lattice_geometry.output[0],
    }


def model_tables(wildcards):
    """The calibration tables the registry record of a job's model reads, by table name: the
    named inputs its script passes to the model (flockpipe.calibration.inputs.job_tables).
    """
    paths = calibration_tables()
    return {t: paths[t] for t in MODELS[wildcards.model].tables}


def figure_paths(stem):
    return [f"{FIGDIR}/{stem}.png", f"{FIGDIR}/{stem}.svg"]


def run_summaries(models=None):
    """Per-run eq. 5 means (rule summarise_runs) of the given, or every, model."""
    return [f"results/summary/{m}.runs.parquet" for m in (models or MODELS)]


def final_outputs():
    """Every target of `all`, stage by stage: the simulations and per-run summaries, the
    calibrations and tables, the statistics, every figure and results/summary.md."""

    def sims(models, ns=N_ROBOTS):
        return [sim_metrics(m, t, n) for m in models for t in TRAJS for n in ns]

    mmr_figures = ["fig09a_pdf_static", "fig09b_pdf_eight", "fig10_gmm_eight"]
    mmr_figures += [f"fig{f}" for f in MMR_FIGURES]
    snapshots = [f"fig{num}_{m}" for num, m in SNAPSHOT_FIGURES.items()]
    return [
        # sub-uM and its motor calibration (Sections 2, 3.2)
        *sims(SUBMICRO),
        rules.calibrate_motor.output[0],
        # uM-A (Section 3)
        *sims(MMA_MODELS),
        *run_summaries(MMA_MODELS),
        rules.calibration_effect.output[0],
        # uM-C and the mean field (Section 4)
        rules.extract_transitions.output.csv,
        rules.fit_gamma.output.csv,
        rules.fit_gamma.output.eval,
        rules.figure_mmc.output.csv,
        *sims(MMC_MODELS, MMC_SIM_N),
        # uM-R (Section 5)
        *sims(MMR_MODELS),
        *run_summaries(MMR_MODELS),
        MMR_GMM,
        MMR_LATTICE,
        rules.neighbour_pdfs.output[0],
        *(p for stem in mmr_figures for p in figure_paths(stem)),
        # statistics, cohesion, sensitivity, Table 3 (Sections 3.2, 6)
        rules.model_statistics.output.errors,
        rules.cohesion.output.table,
        rules.split_time.output.table,
        rules.split_time.output.csv,
        # the cost-accuracy map (Section 6)
        rules.cost_accuracy.output.table,
        rules.cost_accuracy.output.csv,
        *figure_paths("cost_accuracy"),
        rules.model_statistics.output.kinematics_csv,
        rules.model_statistics.output.sensitivity_csv,
        rules.table3.output.md,
        # the paper's numbers beside ours (Tables 1-3, Section 3.2 p-values)
        *(PAPER_STATS.format(t) for t in PAPER_COMPARISONS),
        *(PAPER_TABLES.format(t) for t in PAPER_COMPARISONS),
        PAPER_MD,
        # figures 1-6, 14, 15
        *figure_paths("fig01_potential"),
        *(
            p
            for s in snapshots
            for p in [*figure_paths(f"{s}_snapshot"), f"{FIGDIR}/{s}_animation.gif"]
        ),
        *(p for fig in MODEL_FIGURES for p in figure_paths(f"fig{fig}")),
        *figure_paths("fig05_kinematics_mc"),
        *figure_paths("fig06_mmc_zones"),
        rules.summary.output[0],
    ]
