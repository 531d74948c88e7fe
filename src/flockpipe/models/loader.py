"""A model's simulate function by name, imported on demand from the registry's record.

Kept apart from :mod:`flockpipe.registry` (plain records, imported by anyone) because importing
this module is what makes a script depend on the model it runs by name: the provenance
fingerprint (:mod:`flockpipe.provenance`) adds the job's model module to a script's closure
exactly when the script reaches this module.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import partial
from typing import Any

from flockpipe.registry import model


def model_function(name: str) -> Callable[..., Any]:
    """The simulate function of model ``name`` with its fixed options bound: called as
    ``simulate(scenario, n_robots, n_runs, seed, **options) -> Result``."""
    record = model(name)
    module_name, func_name = record.target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            raise NotImplementedError(
                f"model {name!r} is not implemented yet ({module_name})"
            ) from exc
        raise
    return partial(getattr(module, func_name), **record.options)
