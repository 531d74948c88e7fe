"""Every model the CLI and the workflow can run, by name.

Each entry maps a model name to ``"module:function"``; the function has the common entry shape
``simulate(scenario, n_robots, n_runs, seed, **options) -> Result``. Modules import lazily so a
model's dependencies (MuJoCo, scikit-learn) load only when it runs.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import partial

from flockpipe.models.base import Result

MODELS: dict[str, tuple[str, dict]] = {
    "mma": ("flockpipe.models.absolute:simulate", {"kinematics": True}),
    "mma-nokin": ("flockpipe.models.absolute:simulate", {"kinematics": False}),
    "submicro": ("flockpipe.models.submicro:simulate", {"mode": "full"}),
    "submicro-kin": ("flockpipe.models.submicro:simulate", {"mode": "kin"}),
    "mmc-recorded": ("flockpipe.models.canonical:simulate", {"source": "recorded"}),
    "mmc-geometric": ("flockpipe.models.canonical:simulate", {"source": "geometric"}),
    "meanfield": ("flockpipe.models.meanfield:simulate", {}),
    "mmr-gmm": ("flockpipe.models.relative:simulate", {"neighbourhood": "gmm"}),
    "mmr-lattice": ("flockpipe.models.relative:simulate", {"neighbourhood": "lattice"}),
}

SPATIAL = {"mma", "mma-nokin", "submicro", "submicro-kin"}


def model_module(name: str) -> str:
    """The module that defines model ``name``, e.g. ``"flockpipe.models.absolute"``."""
    if name not in MODELS:
        raise KeyError(f"unknown model {name!r}; choose from {sorted(MODELS)}")
    return MODELS[name][0].split(":")[0]


def model_function(name: str) -> Callable[..., Result]:
    """The simulate function of model ``name`` with its fixed options bound."""
    module_name = model_module(name)
    target, fixed = MODELS[name]
    func_name = target.split(":")[1]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            raise NotImplementedError(
                f"model {name!r} is not implemented yet ({module_name})"
            ) from exc
        raise
    return partial(getattr(module, func_name), **fixed)
