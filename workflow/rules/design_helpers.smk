# Settings, run counts and model options of the design study (design.smk), from config
# `design` and the design module's helpers.
import re

from flockpipe.design.study import model_settings, study_rows, study_settings
from flockpipe.registry import GROUND_TRUTH

DESIGN = config["design"]
DESIGN_OPT = DESIGN["optimiser"]
DESIGN_ROWS = study_rows(DESIGN["parameters"], config["controller"])
DESIGN_SETTINGS = study_settings(DESIGN["parameters"], config["controller"])
DESIGN_RUN_SETS = model_settings(
    DESIGN["parameters"], config["controller"], DESIGN["models"]
)
DESIGN_K = min(config["metrics"]["k"])
DESIGN_OPTIMISER = f"results/design/optimiser/{DESIGN_OPT['model']}.parquet"
DESIGN_CHECKS = [
    f"results/design/check/{GROUND_TRUTH}/{which}.parquet"
    for which in ("default", "optimum")
]


def design_runs(model):
    """Runs of a model at each setting: design.runs, or the repetitions of its stage."""
    return DESIGN["runs"] or REPS[MODELS[model].stage]


def design_options(model):
    """The config values a model's simulate takes besides the scenario (as its `all` rule);
    uM-R (lattice) solves d(N) from mmr.lattice.d0, as lattice_geometry does."""
    if MODELS[model].stage == "submicro":
        return {"physics": {k: config["submicro"][k] for k in SUBMICRO_PHYSICS}}
    if model == "mmr-lattice":
        return {"lattice_noise": MMR["lattice"]["noise"], "d0": MMR["lattice"]["d0"]}
    if MODELS[model].stage == "mmr":
        return {"lattice_noise": MMR["lattice"]["noise"]}
    return {}


# uM-R (GMM) places its neighbours from the GMM fitted at the study's N and trajectory (the
# part file of fit_gmm, made for any N).
DESIGN_TABLES = {
    "mmr-gmm": {
        "gmm": MMR_GMM_PART.format(traj=DESIGN["trajectory"], n=DESIGN["n_robots"])
    }
}


DESIGN_SCRIPT_PARAMS = dict(
    scenario=SCENARIO,
    seed=SEED,
    n=DESIGN["n_robots"],
    traj=DESIGN["trajectory"],
    k=DESIGN_K,
)
