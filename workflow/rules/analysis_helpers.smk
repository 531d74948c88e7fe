# Helpers of the analysis, figure and report rules, kept apart from the rules
# (snakemake --lint). Only models whose simulation rules exist take part: a model without them
# is simply left out (and the summary says "not available").
from snakemake.iocontainers import Wildcards

from flockpipe.registry import MODELS


def producer(path):
    """The rule that writes `path`, or None when no rule does (its model has not landed yet)."""
    return next((r for r in workflow.rules if r.is_producer(path)), None)


def model_available(model):
    """A model takes part when rules produce its metrics at every N and trajectory."""
    return all(producer(sim_metrics(model, t, n)) for t in TRAJS for n in N_ROBOTS)


AVAILABLE_MODELS = [m for m in MODELS if model_available(m)]
ANALYSIS = config["analysis"]
SENS_N = config["metrics"]["sensitivity"]["n_robots"]
SENS_K = config["metrics"]["sensitivity"]["k"]
MAIN_TRAJ = "eight"
MAIN_K = min(config["metrics"]["k"])


def run_summaries(models=None):
    """Per-run eq. 5 means (rule summarise_runs) of the given, or every available, model."""
    return [f"results/summary/{m}.runs.parquet" for m in (models or AVAILABLE_MODELS)]


def _resolved(value, wildcards):
    if callable(value):
        try:
            return value(wildcards)
        except (TypeError, KeyError, AttributeError):  # needs more than the wildcards
            return {}
    return value or {}


# Params of a simulation rule that hold keyword arguments of the model's simulate function.
OPTION_PARAMS = ("options", "physics")


def sim_call(model, n):
    """Options and calibration inputs the simulation rule of `model` passes to simulate at N = n.

    Read from that rule's params OPTION_PARAMS and `calibration_inputs` (as simulate_model.py
    does), so a timed run in measure_speedups is configured as the simulation jobs are.
    """
    rule_ = producer(sim_metrics(model, MAIN_TRAJ, n))
    wc = Wildcards(fromdict={"model": model, "traj": MAIN_TRAJ, "n": str(n)})
    params = dict(rule_.params.items()) if rule_ else {}
    options = {}
    for name in OPTION_PARAMS:
        options.update(_resolved(params.get(name), wc))
    inputs = dict(_resolved(params.get("calibration_inputs"), wc))
    return {"options": options, "inputs": inputs}


SPEEDUP_CALLS = {m: {n: sim_call(m, n) for n in N_ROBOTS} for m in AVAILABLE_MODELS}


def paper_number(fig):
    """'04a_submicro_mc' -> '4A': the figure's number in the paper."""
    return fig.split("_")[0].lstrip("0").upper()


def figure_models(fig):
    """Models drawn in a figure: the ones it cannot do without, plus every other available one."""
    _, models, _, required = MODEL_FIGURES[fig]
    return [m for m in models if m in required or m in AVAILABLE_MODELS]


def figure_ready(models):
    return all(m in AVAILABLE_MODELS for m in models)


def figure_paths(stem):
    return [f"{FIGDIR}/{stem}.png", f"{FIGDIR}/{stem}.svg"]
