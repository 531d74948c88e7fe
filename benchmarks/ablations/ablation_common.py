"""What the ablation scripts of docs/why-models-miss.md share: the paper run's scenario and runs,
the eq. 5 means per run, and seeded bootstrap intervals over runs.

Every ablation reads the paper run's artifacts (``results/`` by default) and never changes the
defaults: the scenario of a model's run set is rebuilt from the provenance stored in its metrics
table and checked against that table's parameter hash.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import bootstrap

from flockpipe.io import read_metadata, read_table, traj_array
from flockpipe.metrics import time_mean
from flockpipe.scenario import MAIN_CASE, Scenario

N_RESAMPLES = 9999  # bootstrap resamples of every interval
CONFIDENCE = 0.95
BOOT_SEED = 20260126  # seed of every bootstrap's generator


def metrics_path(results: Path, model: str, traj: str, n: int) -> Path:
    """The metrics table of a model's run set at N on ``traj`` in a results folder."""
    return Path(results) / "sim" / model / traj / f"N{n}.metrics.parquet"


def paper_scenario(results: Path, model: str, traj: str, n: int) -> tuple[Scenario, dict]:
    """The scenario (motor gain included) a run set of the paper run was simulated with, and its
    provenance (seed, runs, ...): rebuilt from the flat parameters in its metadata, checked
    against its parameter hash."""
    meta = read_metadata(metrics_path(results, model, traj, n))
    params = dict(meta["params"])
    params["ks"] = tuple(params["ks"])
    changes = {key.split(".")[-1]: value for key, value in params.items()}
    scen = Scenario().with_(**changes)
    if scen.param_hash() != meta["param_hash"]:
        raise ValueError(f"could not rebuild the scenario of {model} N={n} {traj}")
    return scen, meta


def paper_md(results: Path, model: str, traj: str, n: int, k: int = MAIN_CASE.k) -> np.ndarray:
    """Per-run eq. 5 means of M_d,k of a paper run set (runs,), steps k >= its k_start."""
    path = metrics_path(results, model, traj, n)
    k_start = int(read_metadata(path)["params"]["k_start"])
    per_run = time_mean(pd.read_parquet(path, columns=["run", "step", "k", "md"]), k_start)
    return per_run.loc[per_run["k"] == k].sort_values("run")["md"].to_numpy(dtype=float)


def mean_neighbours(results: Path, scen, n: int) -> float:
    """Mean number of neighbours within R_w of a uM-A robot, over runs, robots and every 10th
    step >= k_start of the paper run's uM-A trajectories at N."""
    traj = scen.trajectory.kind
    poses = traj_array(read_table(results / "sim" / "mma" / traj / f"N{n}.traj.parquet", "traj"))
    counts = []
    for xy in poses[:, scen.k_start :: 10, :, :2]:  # one run at a time: (steps, N, 2)
        d2 = ((xy[:, :, None, :] - xy[:, None, :, :]) ** 2).sum(axis=-1)
        counts.append(((d2 <= scen.sensing.range**2).sum(axis=-1) - 1).mean())
    return float(np.mean(counts))


def run_means(md: np.ndarray, k_start: int, k_index: int = 0) -> np.ndarray:
    """Per-run eq. 5 means over steps >= k_start of M_d arrays (runs, steps + 1, K) -> (runs,)."""
    return np.asarray(md)[:, k_start:, k_index].mean(axis=1)


def interval(values: np.ndarray, seed: int = BOOT_SEED) -> tuple[float, float, float]:
    """(mean, low, high): the mean over runs and its percentile bootstrap interval."""
    values = np.asarray(values, dtype=float)
    if np.ptp(values) == 0:
        return float(values[0]), float(values[0]), float(values[0])
    res = bootstrap(
        (values,),
        np.mean,
        method="percentile",
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        rng=np.random.default_rng(seed),
    )
    ci = res.confidence_interval
    return float(values.mean()), float(ci.low), float(ci.high)


def difference_interval(
    after: np.ndarray, before: np.ndarray, seed: int = BOOT_SEED
) -> tuple[float, float, float]:
    """(mean(after) - mean(before), low, high): unpaired percentile bootstrap over both run sets."""
    res = bootstrap(
        (np.asarray(after, float), np.asarray(before, float)),
        lambda a, b, axis=-1: np.mean(a, axis=axis) - np.mean(b, axis=axis),
        method="percentile",
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        rng=np.random.default_rng(seed),
    )
    ci = res.confidence_interval
    return float(np.mean(after) - np.mean(before)), float(ci.low), float(ci.high)


def fmt(triple: tuple[float, float, float]) -> str:
    """'mean [low, high]' to three decimals."""
    m, lo, hi = triple
    return f"{m:.3f} [{lo:.3f}, {hi:.3f}]"
