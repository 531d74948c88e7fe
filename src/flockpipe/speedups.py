"""Simulation speed-ups against wall-clock time (Table 3, Section 6).

speed-up = simulated time / time of one run of one model at one N, on one thread; JIT compilation
is excluded by a short warm-up run before the timed one. The time is the process's CPU time:
Snakemake 9.27 was seen to start a second job on the other core although measure_speedups asks
for every core, and CPU time (unlike wall time) is not inflated by it; wall time is kept too.
A run of k_max = 2400 steps of T = 50 ms simulates 120 s, the duration of a real-robot experiment.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import pandas as pd
import pyarrow as pa

from flockpipe.io import register_schema
from flockpipe.registry import paper_speedups
from flockpipe.scenario import Scenario

# Table 3 of the paper (paper_numbers.TABLE3) per registry model: speed-ups per N (Intel
# i9-11900, one thread; sub-uM in Webots).
PAPER_SPEEDUPS: dict[str, dict[int, float]] = paper_speedups()

SPEEDUP_COLUMNS: dict[str, pa.DataType] = {
    "model": pa.string(),
    "n": pa.int32(),
    "steps": pa.int32(),
    "warmup_s": pa.float64(),
    "wall_s": pa.float64(),
    "cpu_s": pa.float64(),
    "speedup": pa.float64(),
    "paper_speedup": pa.float64(),
}
register_schema("speedups", SPEEDUP_COLUMNS)


def timed(fn: Callable, *args, **kwargs) -> tuple[float, float]:
    """(wall seconds, CPU seconds of this process) of one call of ``fn``; the CPU clock (a
    system call) is read outside the wall-clock window."""
    c0 = time.process_time()
    w0 = time.perf_counter()
    fn(*args, **kwargs)
    wall = time.perf_counter() - w0
    return wall, time.process_time() - c0


def time_one_run(
    stages: tuple[Callable, Callable],
    scenario: Scenario,
    n_robots: int,
    seed: int,
    repeat: int = 1,
    min_time: float = 0.0,
    warmup_steps: int = 5,
    max_repeat: int = 100,
    **options,
) -> tuple[float, float, float]:
    """(warm-up s, best wall s, best process-CPU s) of one run of a model, fresh seed each run.

    ``stages`` are the model's (setup, run) (:func:`flockpipe.models.loader.model_stages`).
    Only ``run`` is timed: the setup (``options`` checked, tables built) is made once before
    the clock starts, and no table is built from the run's arrays. The warm-up run has
    ``warmup_steps`` steps and compiles every numba kernel the timed runs need (same argument
    types). Runs are repeated at least ``repeat`` times and until they took ``min_time``
    seconds together (at most ``max_repeat``), so that millisecond runs are timed reliably;
    the fastest, least disturbed run is reported. The CPU time of the (one-threaded) process
    is what Table 3 uses: a job that Snakemake runs on the other core does not inflate it,
    while it can inflate wall time on an oversubscribed machine.
    """
    t0 = time.perf_counter()
    setup, run = stages
    run(setup(scenario.with_(n_steps=warmup_steps), n_robots, **options), 1, seed)
    warm = time.perf_counter() - t0
    prepared = setup(scenario, n_robots, **options)
    best, best_cpu, total, rep = float("inf"), float("inf"), 0.0, 0
    while rep < max(1, repeat) or (total < min_time and rep < max_repeat):
        wall, cpu = timed(run, prepared, 1, seed + 1 + rep)
        best, best_cpu = min(best, wall), min(best_cpu, cpu)
        total, rep = total + wall, rep + 1
    return warm, best, best_cpu


def speedup(wall_s: float, steps: int, dt: float) -> float:
    """Simulated time over wall-clock time: steps * T / wall (Table 3)."""
    return steps * dt / wall_s if wall_s > 0 else float("inf")


def paper_speedup(model: str, n_robots: int) -> float:
    """The paper's Table 3 entry (NaN where the paper has none, e.g. the mean-field model)."""
    return float(PAPER_SPEEDUPS.get(model, {}).get(int(n_robots), float("nan")))


def speedup_table(speedups: pd.DataFrame) -> pd.DataFrame:
    """Table 3 layout: one row per N, for each model its speed-up and the paper's beside it."""
    rows: list[dict[str, float | int]] = []
    for n, sub in speedups.groupby("n"):
        row = {"N": int(n)}
        for _, r in sub.iterrows():
            row[r["model"]] = r["speedup"]
            row[f"{r['model']} (paper)"] = r["paper_speedup"]
        rows.append(row)
    if not rows:
        return pd.DataFrame({"N": pd.Series(dtype=int)})
    return pd.DataFrame(rows).sort_values("N").reset_index(drop=True)
