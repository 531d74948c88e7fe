"""Compile every model's numba kernels once into the on-disk cache.

The workflow runs ``python -m flockpipe.warm`` when a call starts jobs that run kernels
(the Snakefile's ``onstart``), so that parallel jobs read the cache instead of each compiling
the same kernels. It is not a rule: no job depends on it, so it can never decide whether a
job reruns. Numba writes its cache atomically (temporary file, then rename), so a job that
starts on a cold cache compiles for itself and stays correct.
"""

from __future__ import annotations

import sys

from flockpipe.models.loader import model_function
from flockpipe.registry import MODELS
from flockpipe.scenario import Scenario

# Options that let each model run without calibration artifacts (only to compile its kernels).
WARM_OPTIONS: dict[str, dict] = {
    "mmc-recorded": {"p": [0.1, 0.1, 0.1, 0.1]},
    "mmc-geometric": {"p": [0.1, 0.1, 0.1, 0.1]},
    "meanfield": {"p": [0.1, 0.1, 0.1, 0.1]},
}
# Models whose kernels need an artifact even to compile; they compile in their first job.
NOT_WARMED = ("mmr-gmm",)


def warm_kernels(names: list[str]) -> None:
    """Compile the numba kernels of the named models (two steps of N = 4, one run each)."""
    scen = Scenario().with_(n_steps=2)
    for name in names:
        if name in NOT_WARMED:
            continue
        model_function(name)(scen, 4, 1, 0, record_traj=False, **WARM_OPTIONS.get(name, {}))
        print(f"warm: {name}", file=sys.stderr)


if __name__ == "__main__":
    warm_kernels(sys.argv[1:] or list(MODELS))
