"""What every model returns: its runs as arrays (:class:`Runs`), the artifact tables they become
(:class:`Result`), and the provenance both carry."""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from flockpipe.control import Gains, gains
from flockpipe.scenario import Scenario
from flockpipe.trajectories import traj_frame


class Params(NamedTuple):
    """The scenario's numbers that the uM-A and uM-R kernels read at every step
    (:func:`kernel_params`), SI units."""

    gains: Gains  # the controller's numbers (flockpipe.control.gains; uM-R has no migration)
    motor_gain: float  # displacement per commanded displacement (Section 3.2)
    dt: float  # control period T [s]
    range2: float  # squared sensing range R_w^2 [m^2]
    sig_r: float  # range noise sigma, a fraction of the range
    sig_b: float  # bearing noise sigma [rad]
    eps: float  # half-width of the zone D -+ eps of M_d,k (eq. 4) [m]


def kernel_params(scenario: Scenario) -> Params:
    """The scenario's numbers that the kernels read (controller, robot, sensor, metric)."""
    s, se = scenario, scenario.sensing
    return Params(
        gains(s), s.motor_gain, s.dt, se.range**2, se.range_noise, se.bearing_noise, s.eps
    )


@dataclass
class Result:
    """A run set as artifact tables: per-step metrics (run, step, t, k, mc, md), trajectories
    of spatial models (run, step, robot, x, y, theta), provenance metadata, and sub-uM's
    per-period calibration log (None for the other models)."""

    metrics: pd.DataFrame
    traj: pd.DataFrame | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    log: pd.DataFrame | None = None


class Runs(NamedTuple):
    """What every model's ``run(setup, n_runs, seed)`` returns: the run set as arrays.

    R runs of S steps, K values of k; ``mc`` is None for the models without positions
    (uM-C, mean field), ``poses`` is None when trajectories are not recorded, ``log`` is
    sub-uM's calibration log (R, S, columns) and None elsewhere.
    """

    mc: np.ndarray | None  # (R, S + 1, K) M_c,k per step (eq. 3)
    md: np.ndarray  # (R, S + 1, K) M_d,k per step (eq. 4)
    ks: np.ndarray  # (K,) the k of the metrics
    dt: float  # control period T [s]
    metadata: dict[str, Any]  # provenance (:func:`provenance`); nested values the setup's
    poses: np.ndarray | None = None  # (R, S + 1, N, 3) of (x [m], y [m], theta [rad])
    log: np.ndarray | None = None  # sub-uM only


def result(runs: Runs) -> Result:
    """The metrics and trajectory tables of a run set (the log is the caller's: its columns are
    sub-uM's)."""
    return Result(
        metrics=metrics_frame(runs.mc, runs.md, runs.ks, runs.dt),
        traj=None if runs.poses is None else traj_frame(runs.poses),
        metadata=detached(runs.metadata),
    )


def metrics_frame(mc: np.ndarray, md: np.ndarray, ks, dt: float) -> pd.DataFrame:
    """Long metrics table from arrays of shape (runs, steps + 1, len(ks)); mc may be None (uM-C)."""
    n_runs, n_t, n_k = md.shape
    run, step, kidx = np.meshgrid(np.arange(n_runs), np.arange(n_t), np.arange(n_k), indexing="ij")
    frame = pd.DataFrame(
        {
            "run": run.ravel().astype(np.int32),
            "step": step.ravel().astype(np.int32),
            "t": step.ravel() * dt,
            "k": np.asarray(ks, dtype=np.int16)[kidx.ravel()],
            "mc": np.full(md.size, np.nan) if mc is None else mc.ravel(),
            "md": md.ravel(),
        }
    )
    return frame


@functools.lru_cache(maxsize=32)
def _param_hash(scenario: Scenario) -> str:
    """Scenario.param_hash, once per (immutable, hashable) scenario: microsecond models call it."""
    return scenario.param_hash()


@functools.lru_cache(maxsize=32)
def _flat_params(scenario: Scenario) -> dict[str, Any]:
    """Scenario.flat_params, once per scenario (copied by the caller before use)."""
    return scenario.flat_params()


def provenance(
    model: str, scenario: Scenario, n_robots: int, seed: int, n_runs: int, **extra: Any
) -> dict[str, Any]:
    """Provenance metadata of every model's artifacts (docs/design.md, Reproducibility)."""
    return {
        "model": model,
        "n": n_robots,
        "traj": scenario.trajectory.kind,
        "seed": seed,
        "runs": n_runs,
        "param_hash": _param_hash(scenario),
        "params": dict(_flat_params(scenario)),
        **extra,
    }


def with_run_fields(metadata: dict[str, Any], **fields: Any) -> dict[str, Any]:
    """A run set's provenance: its setup's (seed and runs None) with this run set's ``fields``.

    A shallow copy: its lists and dicts (the parameters, the probabilities) are still the
    setup's, so that a microsecond run does not copy them; :func:`result` copies them before
    the metadata leaves the model.
    """
    return {**metadata, **fields}


def detached(metadata: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``metadata`` whose lists and dicts are copies too, so a caller's edit of one
    run set's metadata reaches neither the setup nor another run set of it."""
    return {k: v.copy() if isinstance(v, (list, dict)) else v for k, v in metadata.items()}
