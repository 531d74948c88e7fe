"""Simulation speed-ups against wall-clock time (Table 3, Section 6), from repeated timings.

speed-up = simulated time / time of one run of one model at one N, on one thread; JIT compilation
is excluded by a short warm-up run before the timed ones. The time is the process's CPU time:
Snakemake 9.27 was seen to start a second job on the other core although measure_speedups asks
for every core, and CPU time (unlike wall time) is not inflated by it; wall time is kept too.
A run of k_max = 2400 steps of T = 50 ms simulates 120 s, the duration of a real-robot experiment.

Every timed run is kept: the speed-up of a model at N is the median over its repeats, beside
their range and count, and the cost saved by omitting the kinematics (Section 3.2) carries a
bootstrap interval over the repeats (:func:`kinematics_saving`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.analysis.uncertainty import bootstrap_interval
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
    "speedup_lo": pa.float64(),
    "speedup_hi": pa.float64(),
    "repeats": pa.int32(),
    "wall_repeats_s": pa.list_(pa.float64()),
    "cpu_repeats_s": pa.list_(pa.float64()),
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


class Timing(NamedTuple):
    """The timings of one model at one N: the warm-up run's wall seconds, and the wall and
    process-CPU seconds of every timed run, in the order they ran (shape (repeats,) each)."""

    warmup_s: float
    wall_s: tuple[float, ...]
    cpu_s: tuple[float, ...]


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
) -> Timing:
    """The :class:`Timing` of one run of a model: warm-up, then every timed run, fresh seeds.

    ``stages`` are the model's (setup, run) (:func:`flockpipe.models.loader.model_stages`).
    Only ``run`` is timed: the setup (``options`` checked, tables built) is made once before
    the clock starts, and no table is built from the run's arrays. The warm-up run has
    ``warmup_steps`` steps and compiles every numba kernel the timed runs need (same argument
    types). Runs are repeated at least ``repeat`` times and until they took ``min_time``
    seconds together (at most ``max_repeat``), so that millisecond runs are timed reliably;
    every run is kept, so that the spread of the repeats is known. The CPU time of the
    (one-threaded) process is what Table 3 uses: a job that Snakemake runs on the other core
    does not inflate it, while it can inflate wall time on an oversubscribed machine.
    """
    t0 = time.perf_counter()
    setup, run = stages
    run(setup(scenario.with_(n_steps=warmup_steps), n_robots, **options), 1, seed)
    warm = time.perf_counter() - t0
    prepared = setup(scenario, n_robots, **options)
    walls: list[float] = []
    cpus: list[float] = []
    while len(walls) < max(1, repeat) or (sum(walls) < min_time and len(walls) < max_repeat):
        wall, cpu = timed(run, prepared, 1, seed + 1 + len(walls))
        walls.append(wall)
        cpus.append(cpu)
    return Timing(warm, tuple(walls), tuple(cpus))


KINEMATICS_TIMING_COLUMNS: dict[str, pa.DataType] = {
    "model": pa.string(),
    "n": pa.int32(),
    "batch": pa.int32(),
    "order": pa.int32(),
    "runs": pa.int32(),
    "cpu_s": pa.float64(),
    "wall_s": pa.float64(),
}
register_schema("kinematics_timing", KINEMATICS_TIMING_COLUMNS)


def _batch(run: Callable, state, seeds: Sequence[int]) -> None:
    """One run of a prepared model per seed (results dropped)."""
    for s in seeds:
        run(state, 1, s)


def time_interleaved(
    calls: Mapping[str, tuple[tuple[Callable, Callable], Scenario, dict]],
    n_robots: int,
    seed: int,
    repeats: int,
    batch_s: float,
    warmup_steps: int = 5,
) -> pd.DataFrame:
    """Models timed in alternating batches at one N, so that a drift of the machine falls on
    every model alike (Section 3.2's cost saved by omitting the kinematics).

    ``calls[model]`` is (stages, scenario, options): the model's (setup, run), its scenario
    (the motor table applied where the model takes it) and the keywords of its setup
    (calibration inputs included), as :func:`time_one_run` takes them. Each model is
    warmed up (JIT) and set up once; one probe run of each sets the runs per batch, the same
    for every model: as many as fill ``batch_s`` CPU seconds for the slowest. Then
    ``repeats`` rounds, each one batch of every model on the same fresh seeds, the order of
    the models reversed every other round (A B, B A, ...) so that neither always runs first.
    Returns one row per batch (columns of :data:`KINEMATICS_TIMING_COLUMNS`: ``cpu_s`` and
    ``wall_s`` per run, ``order`` the batch's place in the whole sequence).
    """
    prepared = {}
    for model, ((setup, run), scenario, options) in calls.items():
        run(setup(scenario.with_(n_steps=warmup_steps), n_robots, **options), 1, seed)
        prepared[model] = (run, setup(scenario, n_robots, **options))
    probe = max(timed(run, state, 1, seed)[1] for run, state in prepared.values())
    runs = max(1, int(np.ceil(batch_s / max(probe, 1e-6))))
    models = list(prepared)
    rows = []
    for batch in range(int(repeats)):
        seeds = [seed + 1 + batch * runs + j for j in range(runs)]
        for model in models if batch % 2 == 0 else models[::-1]:
            run, state = prepared[model]
            wall, cpu = timed(_batch, run, state, seeds)
            rows.append((model, int(n_robots), batch, len(rows), runs, cpu / runs, wall / runs))
    table = pd.DataFrame(rows, columns=list(KINEMATICS_TIMING_COLUMNS))
    return table.astype({c: "int32" for c in ("n", "batch", "order", "runs")})


def speedup(wall_s: float, steps: int, dt: float) -> float:
    """Simulated time over wall-clock time: steps * T / wall (Table 3)."""
    return steps * dt / wall_s if wall_s > 0 else float("inf")


def speedup_row(model: str, n_robots: int, steps: int, dt: float, timing: Timing) -> dict:
    """One row of the speedups table from a model's :class:`Timing` at N over ``steps`` steps
    of ``dt`` seconds: medians of the wall and CPU seconds, the median speed-up over the
    repeats (``speedup``, from CPU time as Table 3's) with the least and the largest
    (``speedup_lo``, ``speedup_hi``), the repeats' count and every repeat's seconds."""
    cpus = np.asarray(timing.cpu_s, dtype=float)
    ups = np.array([speedup(c, steps, dt) for c in cpus])
    return {
        "model": model,
        "n": int(n_robots),
        "steps": int(steps),
        "warmup_s": float(timing.warmup_s),
        "wall_s": float(np.median(timing.wall_s)),
        "cpu_s": float(np.median(cpus)),
        "speedup": float(np.median(ups)),
        "speedup_lo": float(ups.min()),
        "speedup_hi": float(ups.max()),
        "repeats": len(cpus),
        "wall_repeats_s": [float(w) for w in timing.wall_s],
        "cpu_repeats_s": [float(c) for c in cpus],
        "paper_speedup": paper_speedup(model, n_robots),
    }


def paper_speedup(model: str, n_robots: int) -> float:
    """The paper's Table 3 entry (NaN where the paper has none, e.g. the mean-field model)."""
    return float(PAPER_SPEEDUPS.get(model, {}).get(int(n_robots), float("nan")))


def speedup_table(speedups: pd.DataFrame) -> pd.DataFrame:
    """Table 3 layout: one row per N, for each model its median speed-up, the least and the
    largest of its repeats (``<model> lo``, ``<model> hi``), their count (``<model> repeats``)
    and the paper's value (``<model> (paper)``)."""
    rows: list[dict[str, float | int]] = []
    for n, sub in speedups.groupby("n"):
        row = {"N": int(n)}
        for _, r in sub.iterrows():
            m = r["model"]
            row[m] = r["speedup"]
            row[f"{m} lo"], row[f"{m} hi"] = r["speedup_lo"], r["speedup_hi"]
            row[f"{m} repeats"] = int(r["repeats"])
            row[f"{m} (paper)"] = r["paper_speedup"]
        rows.append(row)
    if not rows:
        return pd.DataFrame({"N": pd.Series(dtype=int)})
    return pd.DataFrame(rows).sort_values("N").reset_index(drop=True)


def _number(v: float) -> str:
    """A speed-up to 4 significant digits, thousands separated from 10,000 on: '41,913', '8.5'."""
    if not np.isfinite(v):
        return "–" if np.isnan(v) else str(v)
    rounded = float(f"{v:.4g}")
    return f"{rounded:,.0f}" if abs(rounded) >= 1e4 else f"{v:.4g}"


def _spread_cell(row: pd.Series) -> str:
    """'x median (lo–hi, r runs; paper x theirs)' of one speedups row; a row without a spread
    (timed once) gives 'x median (paper x theirs)', and no paper part without the paper's value."""
    paper = row["paper_speedup"]
    parts = []
    if np.isfinite(row["speedup_lo"]) and np.isfinite(row["speedup_hi"]):
        runs = f", {int(row['repeats'])} runs" if np.isfinite(row.get("repeats", np.nan)) else ""
        parts.append(f"{_number(row['speedup_lo'])}–{_number(row['speedup_hi'])}{runs}")
    if np.isfinite(paper):
        parts.append(f"paper x {_number(paper)}")
    spread = f" ({'; '.join(parts)})" if parts else ""
    return f"x {_number(row['speedup'])}{spread}"


def spread_cells(speedups: pd.DataFrame) -> pd.DataFrame:
    """Table 3 as text cells: one row per N (column ``N``), one column per model (its name, in
    the table's order), each cell as :func:`_spread_cell` writes it; '–' where a model was not
    timed at that N."""
    models = list(dict.fromkeys(speedups["model"]))
    cells = speedups.assign(cell=speedups.apply(_spread_cell, axis=1), n=speedups["n"].astype(int))
    table = cells.pivot(index="n", columns="model", values="cell").reindex(columns=models)
    table = table.fillna("–").sort_index().reset_index().rename(columns={"n": "N"})
    table.columns.name = None
    return table


# --- Section 3.2: the cost saved by omitting the kinematics ----------------------------------

KINEMATICS_RESAMPLES = 9999  # bootstrap resamples of the saving's interval


def _saving(t_kin, t_nokin, axis=-1):
    """1 - median(t without kinematics) / median(t with), along ``axis`` (resamples first)."""
    return 1.0 - np.median(t_nokin, axis=axis) / np.median(t_kin, axis=axis)


def _mean_saving(*samples, axis=-1):
    """Mean over N of :func:`_saving`; ``samples`` are (t_kin, t_nokin) of each N in turn."""
    pairs = zip(samples[::2], samples[1::2], strict=True)
    return np.mean([_saving(a, b, axis=axis) for a, b in pairs], axis=0)


def _interval(samples: Sequence[np.ndarray], statistic, n_resamples, seed, confidence):
    """(point, lo, hi): ``statistic`` of ``samples`` and its percentile bootstrap interval,
    each sample resampled on its own (repeats are not paired); NaN bounds where a sample has
    fewer than two repeats (:func:`flockpipe.analysis.uncertainty.bootstrap_interval`)."""
    iv = bootstrap_interval(
        samples, statistic, seed=seed, resamples=n_resamples, confidence=confidence
    )
    return iv.point, iv.lo, iv.hi


def kinematics_saving(
    t_kin: Mapping[int, Sequence[float]],
    t_nokin: Mapping[int, Sequence[float]],
    n_resamples: int = KINEMATICS_RESAMPLES,
    seed: int = 0,
    confidence: float = 0.95,
) -> tuple[pd.DataFrame, tuple[float, float, float]]:
    """The cost saved by omitting the kinematics (Section 3.2: "~25% reduction of the
    computational cost"), 1 - t(no kin) / t(kin), from repeated timings.

    ``t_kin``, ``t_nokin``: for each N, the seconds of every timed run of uM-A with and
    without kinematics (shape (repeats,), counts may differ). t is the median over repeats.
    Returns the per-N table (columns n, saving, saving_lo, saving_hi, repeats_kin,
    repeats_nokin; only the N both have) and the mean saving over those N as (point, lo, hi).
    Each interval is the ``confidence`` percentile bootstrap interval over repeats, every
    sample resampled on its own, ``n_resamples`` resamples from ``default_rng(seed)``.
    """
    ns = sorted(set(t_kin) & set(t_nokin))
    samples = {n: (np.asarray(t_kin[n], float), np.asarray(t_nokin[n], float)) for n in ns}
    rows = []
    for n in ns:
        point, lo, hi = _interval(samples[n], _saving, n_resamples, seed, confidence)
        a, b = samples[n]
        rows.append((n, point, lo, hi, a.size, b.size))
    per_n = pd.DataFrame(
        rows, columns=["n", "saving", "saving_lo", "saving_hi", "repeats_kin", "repeats_nokin"]
    )
    if not ns:
        return per_n, (float("nan"),) * 3
    flat = [s for n in ns for s in samples[n]]
    return per_n, _interval(flat, _mean_saving, n_resamples, seed, confidence)


def kinematics_saving_interleaved(
    timing: pd.DataFrame, kin: str = "mma", nokin: str = "mma-nokin", **options
) -> tuple[pd.DataFrame, tuple[float, float, float]]:
    """:func:`kinematics_saving` from a ``kinematics_timing`` table (:func:`time_interleaved`):
    every batch's CPU seconds per run of models ``kin`` and ``nokin``; ``options`` go to it."""

    def batches(model: str) -> dict[int, np.ndarray]:
        rows = timing[timing["model"] == model].sort_values("batch")
        return {int(n): g["cpu_s"].to_numpy(float) for n, g in rows.groupby("n")}

    return kinematics_saving(batches(kin), batches(nokin), **options)


def kinematics_saving_of(
    speedups: pd.DataFrame, kin: str = "mma", nokin: str = "mma-nokin", **options
) -> tuple[pd.DataFrame, tuple[float, float, float]]:
    """:func:`kinematics_saving` from a speedups table's per-repeat CPU seconds
    (``cpu_repeats_s``) of models ``kin`` and ``nokin``; ``options`` go to it."""

    def repeats(model: str) -> dict[int, np.ndarray]:
        rows = speedups[speedups["model"] == model]
        pairs = zip(rows["n"], rows["cpu_repeats_s"], strict=True)
        return {int(n): np.asarray(t, float) for n, t in pairs}

    return kinematics_saving(repeats(kin), repeats(nokin), **options)
