"""The one list of models: every model the CLI and the workflow can run, with what is known of it.

Each :class:`Model` record names a model as it appears on disk (``results/sim/<name>/``), the
label of its figures and tables, the function that simulates it and the options that select
it, the workflow stage that runs it, the model it is compared against, whether it has
trajectories, its column of the paper's Table 3 (whose numbers are in
:mod:`flockpipe.paper_numbers`), the calibration tables it reads and whether it takes the
motor table. Every other list of models (the workflow's per-stage lists, targets, wildcard
constraints and calibration inputs, the figure labels, the reference of each comparison, Table
3's paper column, the CLI's models, each module's name of its variants) derives from
:data:`MODELS`; :func:`flockpipe.calibration.inputs.model_call` turns a record, a scenario and
the tables into the call of the model.

The simulate functions have the common shape ``simulate(scenario, n_robots, n_runs, seed,
**options) -> Result``; :func:`flockpipe.models.loader.model_function` imports one by name, so
a model's dependencies (MuJoCo, scikit-learn) load only when it runs. This module imports
nothing of the models (only the paper's numbers): any module may read the records.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, NamedTuple

from flockpipe.paper_numbers import TABLE3

STAGES = ("submicro", "mma", "mmc", "mmr")
"""Workflow stages, each a rule file of ``workflow/rules/`` that simulates its models."""

UNCALIBRATED = "-uncal"
"""Suffix of uM-A run without its motor calibration (``results/sim/mma-uncal/``)."""


class Model(NamedTuple):
    """One model of the hierarchy."""

    name: str
    """Name on disk and on the command line, e.g. ``"mma-nokin"``."""
    label: str
    """Label in figures and tables, e.g. ``"µM-A (no kin)"``."""
    target: str
    """``"module:function"`` that simulates it; the module also defines the model's two stages,
    ``setup`` and ``run`` (:func:`flockpipe.models.loader.model_stages`)."""
    options: Mapping[str, Any]
    """Keyword options of ``target`` that select this variant, e.g. ``{"kinematics": False}``."""
    stage: str
    """Workflow stage (:data:`STAGES`) whose rules simulate it."""
    reference: str | None
    """The model it is calibrated against and compared with (Figs. 4, 5, 7-14); None for the
    ground truth."""
    spatial: bool
    """Whether it simulates robots in a common frame (it has trajectories, and cohesion): the
    levels sub-uM and uM-A."""
    level: int
    """Level of abstraction: 0 sub-uM, 1 uM-A, 2 uM-R, 3 uM-C, 4 mean field."""
    main: bool
    """The variant the paper's model-comparison figures (14, 15) show for its level."""
    colour: int
    """Its colour in figures, an index into matplotlib's ``tab10`` palette."""
    table3: str | None
    """Its column of the paper's Table 3 (a key of ``paper_numbers.TABLE3.values``), None
    where Table 3 has none: the paper's uM-R is the GMM variant, its uM-C the recorded one."""
    tables: tuple[str, ...]
    """The calibration tables it reads, by the names of
    :data:`flockpipe.calibration.inputs.TABLES`, e.g. ``("transitions",)`` (Table 1); its
    workflow rule takes them as inputs of those names."""
    motor: bool
    """Whether it takes the motor table (Section 3.2): its scenario's motor coefficient and
    aggregated sensor sigmas are those fitted from sub-uM (uM-A, and uM-R's central robot)."""

    @property
    def paper_speedup(self) -> Mapping[int, float] | None:
        """Speed-up per N in the paper's Table 3 (Intel i9-11900, one thread; sub-uM in Webots),
        None where Table 3 has no column for it."""
        return None if self.table3 is None else TABLE3.values[self.table3]

    @property
    def module(self) -> str:
        """The module that defines the model, e.g. ``"flockpipe.models.absolute"``."""
        return self.target.split(":")[0]


def _model(
    name, label, target, options, stage, reference, level, main, colour, table3=None, *,
    tables=(), motor=False,
):  # fmt: skip
    return Model(
        name=name,
        label=label,
        target=target,
        options=MappingProxyType(dict(options)),
        stage=stage,
        reference=reference,
        spatial=level <= 1,
        level=level,
        main=main,
        colour=colour,
        table3=table3,
        tables=tuple(tables),
        motor=motor,
    )


_ABS, _SUB = "flockpipe.models.absolute:simulate", "flockpipe.models.submicro:simulate"
_CAN, _REL = "flockpipe.models.canonical:simulate", "flockpipe.models.relative:simulate"

# fmt: off
MODELS: Mapping[str, Model] = MappingProxyType({m.name: m for m in (
    # name, label, simulate, options, stage, reference, level, main, colour, Table 3 column;
    # the calibration tables it reads, whether it takes the motor table
    _model("mma", "µM-A", _ABS, {"kinematics": True}, "mma", "submicro", 1, True, 2, "µM-A",
           motor=True),
    _model("mma-nokin", "µM-A (no kin)", _ABS, {"kinematics": False}, "mma", "submicro", 1,
           False, 3, motor=True),
    _model("submicro", "sub-µM", _SUB, {"mode": "full"}, "submicro", None, 0, True, 0,
           "Sub-µM"),
    _model("submicro-kin", "sub-µM (kin)", _SUB, {"mode": "kin"}, "submicro", "submicro", 0,
           False, 1, "Sub-µM (kin)"),
    _model("mmc-recorded", "µM-C (recorded)", _CAN, {"source": "recorded"}, "mmc", "mma", 3,
           True, 7, "µM-C", tables=["transitions"]),
    _model("mmc-geometric", "µM-C (geometric)", _CAN, {"source": "geometric"}, "mmc", "mma", 3,
           False, 8, tables=["gamma"]),
    _model("meanfield", "mean field", "flockpipe.models.meanfield:simulate", {}, "mmc", "mma",
           4, True, 9, tables=["transitions"]),
    _model("mmr-gmm", "µM-R (GMM)", _REL, {"neighbourhood": "gmm"}, "mmr", "mma", 2, True, 5,
           "µM-R", tables=["gmm"], motor=True),
    _model("mmr-lattice", "µM-R (lattice)", _REL, {"neighbourhood": "lattice"}, "mmr", "mma", 2,
           False, 6, tables=["lattice"], motor=True),
)})
# fmt: on

SPATIAL = frozenset(m.name for m in MODELS.values() if m.spatial)
"""Models with trajectories."""

GROUND_TRUTH: str = next(m.name for m in MODELS.values() if m.reference is None)
"""The model every other is measured against: sub-uM (full physics), the one without a
reference."""

MOTOR_MODELS: tuple[str, ...] = tuple(m.name for m in MODELS.values() if m.motor)
"""The models that take the motor table, in registry order."""


def model(name: str) -> Model:
    """The record of model ``name``; KeyError naming the known models if there is none."""
    if name not in MODELS:
        raise KeyError(f"unknown model {name!r}; choose from {sorted(MODELS)}")
    return MODELS[name]


def stage_models(stage: str) -> list[str]:
    """Names of the models that workflow stage ``stage`` simulates, in registry order."""
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}; choose from {STAGES}")
    return [m.name for m in MODELS.values() if m.stage == stage]


def names_by_option(module: str, option: str) -> dict[Any, str]:
    """{value of ``option``: model name} of the models that ``module`` defines, e.g.
    ``names_by_option("flockpipe.models.absolute", "kinematics")`` = ``{True: "mma", False:
    "mma-nokin"}``: how a module names the variant its options select (its provenance and
    the key of its random streams). Where two records share a value, the first keeps it, so a
    variant added later never renames the runs of an existing model."""
    names: dict[Any, str] = {}
    for m in MODELS.values():
        if m.module == module and option in m.options:
            names.setdefault(m.options[option], m.name)
    return names


def main_models() -> list[str]:
    """One model per level, the variant the paper's comparison figures show, from the richest
    level to the cheapest: sub-uM, uM-A, uM-R (GMM), uM-C (recorded), mean field."""
    return [m.name for m in sorted(MODELS.values(), key=lambda m: m.level) if m.main]


def label(name: str) -> str:
    """The figure and table label of model ``name`` (a name not in the registry is its own);
    uM-A run without its calibration (``mma-uncal``) is labelled "(uncalibrated)"."""
    if name in MODELS:
        return MODELS[name].label
    base = name.removesuffix(UNCALIBRATED)
    if base != name and base in MODELS:
        return f"{MODELS[base].label} (uncalibrated)"
    return name


def references() -> dict[str, str]:
    """{model: the model it is compared with}, for every model that has a reference, in the
    order of the stages (:data:`STAGES`) that simulate them."""
    ordered = sorted(MODELS.values(), key=lambda m: STAGES.index(m.stage))
    return {m.name: m.reference for m in ordered if m.reference is not None}


def paper_speedups() -> dict[str, dict[int, float]]:
    """Table 3 of the paper (``paper_numbers.TABLE3``): {model: {N: speed-up}} for the models
    it has a column of."""
    return {m.name: dict(m.paper_speedup) for m in MODELS.values() if m.paper_speedup is not None}


def model_module(name: str) -> str:
    """The module that defines model ``name``, e.g. ``"flockpipe.models.absolute"``."""
    return model(name).module
