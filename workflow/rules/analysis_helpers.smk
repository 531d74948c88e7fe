# Helpers of the analysis, figure and report rules, kept apart from the rules (snakemake
# --lint); included after the simulation rules, whose params the timed runs of Table 3 reuse.
from snakemake.iocontainers import Wildcards

ANALYSIS = config["analysis"]
SENS_N = config["metrics"]["sensitivity"]["n_robots"]
SENS_K = config["metrics"]["sensitivity"]["k"]
MAIN_TRAJ = "eight"
MAIN_K = min(config["metrics"]["k"])


def _resolved(value, wildcards):
    if callable(value):
        try:
            return value(wildcards)
        except (TypeError, KeyError, AttributeError):  # needs more than the wildcards
            return {}
    return value or {}


# Params of a simulation rule that hold keyword arguments of the model's simulate function.
OPTION_PARAMS = ("options", "physics")
# The rule that simulates the models of each stage (src/flockpipe/registry.py, STAGES).
SIMULATION_RULES = {
    "submicro": "simulate_submicro",
    "mma": "simulate_mma",
    "mmc": "simulate_mmc",
    "mmr": "simulate_mmr",
}


def sim_call(model, n):
    """Options the simulation rule of `model` passes to simulate at N = n, read from that
    rule's params OPTION_PARAMS (as simulate_model.py reads them), so a timed run in
    measure_speedups is configured as the simulation jobs are; its calibration tables and
    motor table come as the same named inputs (model_tables, model_motor)."""
    rule_ = getattr(rules, SIMULATION_RULES[MODELS[model].stage])
    wc = Wildcards(fromdict={"model": model, "traj": MAIN_TRAJ, "n": str(n)})
    params = dict(rule_.params.items())
    options = {}
    for name in OPTION_PARAMS:
        options.update(_resolved(params.get(name), wc))
    return options


SPEEDUP_CALLS = {m: {n: sim_call(m, n) for n in N_ROBOTS} for m in MODELS}
# uM-A with and without kinematics (Section 3.2), timed against each other in rule kinematics_cost.
KINEMATICS_PAIR = RULE_MODELS["kinematics_cost"]


def pair_inputs(wildcards):
    """The calibration tables and the motor table of the models of rule kinematics_cost, as
    model_tables and model_motor give them to each model's own jobs."""
    out = {}
    for m in KINEMATICS_PAIR:
        wc = Wildcards(fromdict={"model": m})
        out |= model_tables(wc)
        motor = model_motor(wc)
        if motor:
            out["calibration"] = motor
    return out


def paper_number(fig):
    """'04a_submicro_mc' -> '4A': the figure's number in the paper."""
    return fig.split("_")[0].lstrip("0").upper()
