"""Compile every model's numba kernels once into the on-disk cache.

The workflow runs ``python -m flockpipe.warm`` when a call starts jobs that run kernels
(the Snakefile's ``onstart``), so that parallel jobs read the cache instead of each compiling
the same kernels. It is not a rule: no job depends on it, so it can never decide whether a
job reruns. Numba writes its cache atomically (temporary file, then rename), so a job that
starts on a cold cache compiles for itself and stays correct.
"""

from __future__ import annotations

import sys

import numpy as np

from flockpipe.models.loader import model_function
from flockpipe.registry import MODELS
from flockpipe.scenario import Scenario

_RING = np.array([[1.0, 0.0], [-0.5, 0.75**0.5], [-0.5, -(0.75**0.5)]])
# Numbers that stand in for each model's calibration (only to compile its kernels): the
# kernels' argument types are those of real runs.
WARM_OPTIONS: dict[str, dict] = {
    "mmc-recorded": {"p": [0.1, 0.1, 0.1, 0.1]},
    "mmc-geometric": {"p": [0.1, 0.1, 0.1, 0.1]},
    "meanfield": {"p": [0.1, 0.1, 0.1, 0.1]},
    "mmr-gmm": {  # three neighbours at D = 0.6 m, 120 degrees apart
        "mixture": (np.full(3, 1 / 3), 0.6 * _RING, np.broadcast_to(0.01 * np.eye(2), (3, 2, 2)))
    },
    "mmr-lattice": {"spacing": (0.6, 3)},
}


def warm_kernels(names: list[str]) -> None:
    """Compile the numba kernels of the named models (two steps of N = 4, one run each)."""
    scen = Scenario().with_(n_steps=2)
    for name in names:
        model_function(name)(scen, 4, 1, 0, record_traj=False, **WARM_OPTIONS.get(name, {}))
        print(f"warm: {name}", file=sys.stderr)


if __name__ == "__main__":
    warm_kernels(sys.argv[1:] or list(MODELS))
