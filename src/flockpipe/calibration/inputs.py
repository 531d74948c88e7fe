"""The numbers a model takes, read from its calibration artifacts, and the call of the model.

:func:`model_call` is the one way from a model's name, a scenario and its tables to the call of
the model: the workflow's scripts, the CLI and the benchmarks all go through it. Models take
numbers: uM-C and the mean field their transition probabilities ``p`` (or Gamma and
the speed V), uM-R its mixture arrays or its lattice spacing. This module is where the workflow's
scripts, the CLI and the benchmarks turn calibration tables (a Parquet path or a DataFrame) into
those numbers, so that no model reads a file:

=============  =========================================  =======================================
table          model keyword it gives                     from
=============  =========================================  =======================================
transitions    ``p``: (p_R-F, p_F-R, p_F-A, p_A-F)        Table 1 at N and the trajectory (4.2.1)
gamma          ``gamma`` (4,) and ``speed`` V [m/s]       Table 2 (4.2.2)
gmm            ``mixture``: weights (K,), means (K, 2),   the kept GMM at N and the trajectory
               covariances (K, 2, 2) [m, m^2]             (5.2.1)
lattice        ``spacing``: (d [m], N_ngb)                the lattice table's row of N (5.2.2)
=============  =========================================  =======================================

and uM-A and uM-R a scenario whose motor coefficient and aggregated sensor sigmas come from the
motor table (Section 3.2, :mod:`flockpipe.calibration.motor`). Which tables a model reads, and
whether it takes the motor table, its registry record says (:class:`flockpipe.registry.Model`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from flockpipe.calibration.motor import calibrated_scenario
from flockpipe.calibration.neighbourhood import gmm_components, lattice_spacing
from flockpipe.calibration.sysid import gamma_and_speed
from flockpipe.calibration.transitions import recorded_probabilities
from flockpipe.io import read_checked, read_table
from flockpipe.models.base import Result
from flockpipe.models.canonical import UNVISITED_P, check_probabilities
from flockpipe.models.loader import Stages, model_function, model_stages
from flockpipe.registry import MOTOR_MODELS, model
from flockpipe.scenario import Scenario

TABLE_KEYWORDS = {"transitions": "p", "gamma": "gamma", "gmm": "mixture", "lattice": "spacing"}
"""Each calibration table, by the name that names it, and the model keyword it gives."""
TABLES = tuple(TABLE_KEYWORDS)

Table = pd.DataFrame | str | os.PathLike


def _read(table: Table, kind: str) -> pd.DataFrame:
    return table if isinstance(table, pd.DataFrame) else read_table(table, kind)


def recorded_chain_probabilities(table: Table, n_robots: int, traj: str) -> np.ndarray:
    """(p_R-F, p_F-R, p_F-A, p_A-F) of the chains at N = n_robots on ``traj`` from Table 1,
    checked; a zone uM-A never visited after k_start gets outflow UNVISITED_P."""
    rec = recorded_probabilities(_read(table, "transitions"), n_robots, traj)
    return check_probabilities(np.where(np.isnan(rec), UNVISITED_P, rec))


def lattice_row(table: Table, n_robots: int) -> tuple[float, int]:
    """(d [m], N_ngb) of the lattice table's row for N = n_robots."""
    tab = _read(table, "lattice")
    row = tab[tab["n"] == n_robots]
    if row.empty:
        raise ValueError(f"the lattice table has no row for N = {n_robots}")
    return float(row["d"].iloc[0]), int(row["n_ngb"].iloc[0])


def solved_spacing(scenario: Scenario, n_robots: int, d0: float = 0.5) -> tuple[float, int]:
    """(d [m], N_ngb) of the lattice for N solved here from ``d0`` (eqs. 18-21), for a uM-R run
    without a lattice table."""
    d, n_ngb, _ = lattice_spacing(n_robots, scenario.controller.D, scenario.sensing.range, d0)
    return d, n_ngb


def model_inputs(scenario: Scenario, n_robots: int, **tables: Table | None) -> dict[str, Any]:
    """Keyword arguments of a model's ``simulate`` from its calibration tables, e.g.
    ``model_inputs(scen, 20, transitions="results/calibration/transitions.parquet")`` =
    ``{"p": array([...])}``. ``tables`` are named as in :data:`TABLES`; None is left out. The
    trajectory of the tables' rows is the scenario's."""
    unknown = sorted(set(tables) - set(TABLES))
    if unknown:
        raise ValueError(f"unknown calibration table {', '.join(unknown)}; choose from {TABLES}")
    traj = scenario.trajectory.kind
    out: dict[str, Any] = {}
    if tables.get("transitions") is not None:
        out["p"] = recorded_chain_probabilities(tables["transitions"], n_robots, traj)
    if tables.get("gamma") is not None:
        gamma, speed = gamma_and_speed(_read(tables["gamma"], "gamma"))
        out.update(gamma=gamma, speed=speed)
    if tables.get("gmm") is not None:
        out["mixture"] = gmm_components(_read(tables["gmm"], "gmm"), n_robots, traj)
    if tables.get("lattice") is not None:
        out["spacing"] = lattice_row(tables["lattice"], n_robots)
    return out


def split_inputs(options: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(model options, calibration tables) of a mapping that holds both, e.g. the options of a
    command line (``--option transitions=PATH --option init=area``). A table is a path or a
    DataFrame under a name of :data:`TABLES`; ``gamma=[four numbers]`` stays a model option."""

    def is_table(key: str, value: Any) -> bool:
        return key in TABLES and isinstance(value, (str, os.PathLike, pd.DataFrame))

    tables = {k: v for k, v in options.items() if is_table(k, v)}
    return {k: v for k, v in options.items() if k not in tables}, tables


def simulate_kwargs(
    model: str, scenario: Scenario, n_robots: int, options: dict[str, Any], tables: dict[str, Any]
) -> dict[str, Any]:
    """Keyword arguments of ``model``'s ``simulate`` at N = n_robots: the calibration ``tables``
    read into numbers (:func:`model_inputs`), and the model ``options``, which win over a
    table's number (``speed=V`` over the gamma table's V). ``mmr-lattice`` without a lattice
    table or a spacing gets d(N) solved from ``options["d0"]`` (default 0.5 m; d0 is no option
    of the model and is not passed on)."""
    options = dict(options)
    d0 = options.pop("d0", None) if model == "mmr-lattice" else None
    numbers = model_inputs(scenario, n_robots, **tables)
    if model == "mmr-lattice" and "spacing" not in {**options, **numbers}:
        numbers["spacing"] = solved_spacing(scenario, n_robots, 0.5 if d0 is None else float(d0))
    return {**numbers, **options}


class ModelCall(NamedTuple):
    """A model ready to be called at one N: what :func:`model_call` made of its name, a
    scenario and its tables."""

    model: str
    """Registry name, e.g. ``"mmc-recorded"``."""
    scenario: Scenario
    """The scenario, with the motor table applied where one was given."""
    n_robots: int
    """N, the flock size the tables' numbers were read for."""
    kwargs: dict[str, Any]
    """Keyword arguments of the model's ``setup`` and ``simulate``: the tables' numbers and
    the options (:func:`simulate_kwargs`)."""
    metadata: dict[str, Any]
    """What the artifact records of the call: ``motor_calibration`` (the motor table's path)
    when one was applied."""

    @property
    def stages(self) -> Stages:
        """The model's setup and run (:func:`flockpipe.models.loader.model_stages`), for a
        call that times the run alone (Table 3)."""
        return model_stages(self.model)

    def simulate(self, n_runs: int, seed: int, **extra: Any) -> Result:
        """``n_runs`` runs from ``seed``: the model's ``simulate`` with :attr:`kwargs` and
        ``extra`` (``record_traj``, sub-uM's ``processes`` or ``progress``)."""
        sim = model_function(self.model)
        return sim(self.scenario, self.n_robots, n_runs, seed, **self.kwargs, **extra)


def model_call(
    name: str,
    scenario: Scenario,
    n_robots: int,
    *,
    options: Mapping[str, Any] | None = None,
    tables: Mapping[str, Table] | None = None,
    motor: Table | None = None,
    consumer: str | os.PathLike = "flockpipe",
) -> ModelCall:
    """The call of model ``name`` at N = ``n_robots``: its scenario and keyword arguments.

    ``motor``, the motor table (a path or a DataFrame), sets the scenario's motor coefficient
    and sensor sigmas (:func:`flockpipe.calibration.motor.calibrated_scenario`); ``tables``
    (named as in :data:`TABLES`, paths or DataFrames) are read into the numbers the model
    takes (:func:`simulate_kwargs`, with ``options``, the model's other keyword arguments).
    A model is given only what its registry record says it reads (``Model.tables``,
    ``Model.motor``): anything else is a ValueError. A table's path is refused, with an error
    that names ``consumer`` (the artifact or command being made), when the table was made
    with other parameters than ``scenario``'s (:func:`flockpipe.io.read_checked`).
    """
    record = model(name)
    tables = dict(tables or {})
    foreign = [t for t in tables if t not in record.tables]
    if foreign:
        reads = f"; it reads {', '.join(record.tables)}" if record.tables else ""
        raise ValueError(f"model {name!r} takes no {', '.join(foreign)} table{reads}")
    metadata: dict[str, Any] = {}
    if motor is not None:
        if not record.motor:
            raise ValueError(
                f"model {name!r} takes no motor table; {', '.join(MOTOR_MODELS)} take one"
            )
        scenario = calibrated_scenario(scenario, motor, str(consumer))
        if not isinstance(motor, pd.DataFrame):
            metadata["motor_calibration"] = str(motor)
    read = {  # each table read once, checked against the parameters of this call
        t: read_checked(v, t, scenario.flat_params(), consumer)[0]
        if isinstance(v, (str, os.PathLike))
        else v
        for t, v in tables.items()
    }
    kwargs = simulate_kwargs(name, scenario, n_robots, dict(options or {}), read)
    return ModelCall(name, scenario, n_robots, kwargs, metadata)


def job_tables(inputs: Any) -> dict[str, str]:
    """The calibration tables among a workflow job's named inputs (``snakemake.input``),
    {table name: path}: the inputs named as in :data:`TABLES`."""
    return {t: str(inputs.get(t)) for t in TABLES if inputs.get(t)}
