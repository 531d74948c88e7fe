"""A model's functions by name, imported on demand from the registry's record.

Kept apart from :mod:`flockpipe.registry` (plain records, imported by anyone) because importing
this module is what makes a script depend on the model it runs by name: the provenance
fingerprint (:mod:`flockpipe.provenance`) adds the job's model module to a script's closure
exactly when the script reaches this module.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import partial
from types import ModuleType
from typing import Any, NamedTuple

from flockpipe.registry import model


class Stages(NamedTuple):
    """A model's two stages: ``setup(scenario, n_robots, **options) -> Setup`` (checks, tables,
    compiled state; the record's fixed options bound) and ``run(setup, n_runs, seed) ->
    flockpipe.models.base.Runs`` (the simulation itself, the part Table 3 times)."""

    setup: Callable[..., Any]
    run: Callable[..., Any]


def _module(name: str) -> ModuleType:
    module_name = model(name).target.split(":")[0]
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            raise NotImplementedError(
                f"model {name!r} is not implemented yet ({module_name})"
            ) from exc
        raise


def model_function(name: str) -> Callable[..., Any]:
    """The simulate function of model ``name`` with its fixed options bound: called as
    ``simulate(scenario, n_robots, n_runs, seed, **options) -> Result``."""
    record = model(name)
    return partial(getattr(_module(name), record.target.split(":")[1]), **record.options)


def model_stages(name: str) -> Stages:
    """The setup and run of model ``name`` (its module's ``setup`` and ``run``), the setup with
    the record's fixed options bound, as :func:`model_function` binds them."""
    module = _module(name)
    return Stages(partial(module.setup, **model(name).options), module.run)
