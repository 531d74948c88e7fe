"""What every model returns, and the conversion of its arrays into the artifact tables."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from flockpipe.scenario import Scenario

LAZY_FIELDS = ("metrics", "traj")


@dataclass
class Result:
    """Per-step metrics (run, step, t, k, mc, md), trajectories of spatial models, metadata.

    ``metrics`` and ``traj`` may be given as zero-argument callables (e.g.
    ``functools.partial(metrics_frame, mc, md, ks, dt)``): the table is built on first access, so
    a caller that only times the simulation (``flockpipe bench``) does not time the DataFrame.
    """

    metrics: pd.DataFrame | Callable[[], pd.DataFrame]
    traj: pd.DataFrame | Callable[[], pd.DataFrame] | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    def __getattribute__(self, name: str) -> Any:
        value = object.__getattribute__(self, name)
        if name in LAZY_FIELDS and callable(value):
            value = value()
            object.__setattr__(self, name, value)
        return value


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


def traj_frame(poses: np.ndarray) -> pd.DataFrame:
    """Long trajectory table from an array of shape (runs, steps + 1, N, 3) of (x, y, theta);
    :func:`flockpipe.io.traj_array` is its inverse."""
    n_runs, n_t, n_rob, _ = poses.shape
    run, step, rob = np.meshgrid(np.arange(n_runs), np.arange(n_t), np.arange(n_rob), indexing="ij")
    flat = poses.reshape(-1, 3)
    return pd.DataFrame(
        {
            "run": run.ravel().astype(np.int32),
            "step": step.ravel().astype(np.int32),
            "robot": rob.ravel().astype(np.int32),
            "x": flat[:, 0].astype(np.float32),
            "y": flat[:, 1].astype(np.float32),
            "theta": flat[:, 2].astype(np.float32),
        }
    )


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
