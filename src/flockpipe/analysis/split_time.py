"""Split time: how long a flock is split after k_start, and whether its split steps move eq. 5.

A run counts as one group in the cohesion table when it is one connected group (robots linked
within the sensing range) at the last step, yet a flock can be split during many of the steps
that eq. 5 averages. This table takes, per spatial model and N at one trajectory and metric k,
from the per-run summaries (``summary`` tables with the columns of
:func:`flockpipe.metrics.flock_split` and :func:`flockpipe.metrics.one_group_mean`):

- the mean over runs of ``split_fraction`` (the fraction of steps >= k_start at which the flock
  is in more than one group), with a percentile bootstrap interval over runs;
- the mean over runs of the eq. 5 means of M_c,k and M_d,k over every step >= k_start (the
  numbers the comparisons use) and over the one-group steps only;
- the difference one-group minus all-step, paired by run (the mean over the runs that have a
  one-group step of each run's difference), with a percentile bootstrap interval over runs.

When the interval of a difference holds 0, the split steps move that mean by less than the
spread over runs can resolve, so no verdict built on it rests on the splits.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.stats import bootstrap

from flockpipe.analysis.markdown import markdown_table
from flockpipe.analysis.metric_names import METRICS
from flockpipe.io import register_schema
from flockpipe.rng import seed_sequence

# Resamples of every bootstrap interval, its confidence level and the default seed of its rng.
N_RESAMPLES = 9999
CONFIDENCE = 0.95
SEED = 0

SPLIT_TIME_COLUMNS: dict[str, pa.DataType] = {
    "model": pa.string(),
    "traj": pa.string(),
    "n": pa.int32(),
    "k": pa.int16(),
    "runs": pa.int32(),
    "split_fraction_mean": pa.float64(),
    "split_fraction_low": pa.float64(),
    "split_fraction_high": pa.float64(),
    "runs_one_group": pa.int32(),
    **{
        f"{m}_{what}": pa.float64()
        for m in METRICS
        for what in ("all", "one_group", "diff", "diff_low", "diff_high")
    },
}
register_schema("split_time", SPLIT_TIME_COLUMNS)


def mean_interval(values, seed: int = SEED, stream: tuple = ()) -> tuple[float, float]:
    """Percentile bootstrap interval (CONFIDENCE, N_RESAMPLES resamples) of the mean of
    ``values`` (1-D; NaNs dropped); (nan, nan) below two values. The resamples draw from
    ``np.random.default_rng`` of the stream ``("split_time", *stream)`` of ``seed``
    (flockpipe.rng.seed_sequence), so each interval has its own stream of the root seed.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        return float("nan"), float("nan")
    res = bootstrap(
        (x,),
        np.mean,
        n_resamples=N_RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        rng=np.random.default_rng(seed_sequence(seed, "split_time", *stream)),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def _cell(g: pd.DataFrame, seed: int, model: str, n: int) -> dict:
    """One row of the table from the per-run rows of one model and N."""
    fraction = g["split_fraction"].to_numpy(dtype=float)
    row = {
        "runs": int(g["run"].nunique()),
        "split_fraction_mean": float(np.mean(fraction)),
    }
    row["split_fraction_low"], row["split_fraction_high"] = mean_interval(
        fraction, seed, (model, n, "split_fraction")
    )
    row["runs_one_group"] = int(np.isfinite(g["md_one_group"].to_numpy(dtype=float)).sum())
    for m in METRICS:
        every = g[m].to_numpy(dtype=float)
        one = g[f"{m}_one_group"].to_numpy(dtype=float)
        one_group = np.isfinite(one)  # the runs with a one-group step
        paired = (one - every)[one_group]
        row[f"{m}_all"] = float(np.mean(every))
        row[f"{m}_one_group"] = float(np.mean(one[one_group])) if one_group.any() else np.nan
        row[f"{m}_diff"] = float(np.mean(paired)) if paired.size else np.nan
        row[f"{m}_diff_low"], row[f"{m}_diff_high"] = mean_interval(paired, seed, (model, n, m))
    return row


def split_table(runs: pd.DataFrame, traj: str, k: int, seed: int = SEED) -> pd.DataFrame:
    """The split-time table of per-run summaries ``runs`` at trajectory ``traj`` and metric k:
    one row per model and N (columns SPLIT_TIME_COLUMNS), sorted by model and N.

    ``runs`` needs the columns model, traj, n, run, k, mc, md, split_fraction, mc_one_group and
    md_one_group (the spatial models' summaries). Every interval draws from its own stream of
    ``seed`` (:func:`mean_interval`), so each cell is reproducible on its own.
    """
    needed = ["split_fraction", *(f"{m}_one_group" for m in METRICS)]
    missing = [c for c in needed if c not in runs.columns]
    if missing:
        raise KeyError(f"split_table needs the spatial models' per-run columns, missing {missing}")
    rows = runs[(runs["traj"] == traj) & (runs["k"] == k)]
    out = [
        {"model": model, "traj": traj, "n": int(n), "k": int(k), **_cell(g, seed, model, int(n))}
        for (model, n), g in rows.groupby(["model", "n"], sort=True)
    ]
    table = pd.DataFrame(out, columns=list(SPLIT_TIME_COLUMNS))
    ints = {c: "int32" for c, t in SPLIT_TIME_COLUMNS.items() if t == pa.int32()}
    return table.astype({**ints, "k": "int16"})


def differing(table: pd.DataFrame) -> list[tuple[str, int, str]]:
    """(model, N, metric) of every row and metric whose one-group mean differs from its
    all-step mean beyond the bootstrap interval: the interval of the difference excludes 0."""
    out = []
    for row in table.itertuples(index=False):
        for m in METRICS:
            low, high = getattr(row, f"{m}_diff_low"), getattr(row, f"{m}_diff_high")
            if np.isfinite(low) and np.isfinite(high) and (low > 0 or high < 0):
                out.append((row.model, int(row.n), m))
    return out


def split_markdown(table: pd.DataFrame) -> str:
    """The "Split time" section of the summary (Markdown): the table and one sentence saying
    whether the one-group means differ from the all-step means beyond their interval."""
    if table.empty:
        return "## Split time\n\nNo spatial model's runs at this trajectory and k.\n"
    pct = f"{100 * CONFIDENCE:.0f} %"
    head = (
        f"Per spatial model and N ({table['traj'].iloc[0]}, k = {int(table['k'].iloc[0])}): "
        "the mean fraction of steps >= k_start at which the flock is split (robots linked "
        f"within the sensing range form more than one group), with its {pct} percentile "
        f"bootstrap interval over runs ({N_RESAMPLES} resamples); the eq. 5 means of M_c and "
        "M_d over every step (`_all`, the numbers the comparisons use) and over the one-group "
        "steps only (`_one_group`, over the `runs_one_group` runs that have one), and their "
        "difference paired by run with its interval.\n"
    )
    found = differing(table)
    cells = int(sum(np.isfinite(table[f"{m}_diff_low"]).sum() for m in METRICS))
    if cells == 0:
        verdict = (
            "No model and N has two runs with a one-group step after k_start, so no difference "
            "has an interval and the table cannot tell whether the splits move the eq. 5 means."
        )
    elif found:
        listed = ", ".join(f"{model} N = {n} {m}" for model, n, m in found)
        indexed = table.set_index(["model", "n"])
        model, n, m = max(found, key=lambda c: abs(indexed.loc[c[:2], f"{c[2]}_diff"]))
        row = indexed.loc[(model, n)]
        largest = _with_interval(*row[[f"{m}_diff", f"{m}_diff_low", f"{m}_diff_high"]])
        verdict = (
            f"The one-group means differ from the all-step means beyond their {pct} interval "
            f"in {len(found)} of the {cells} model, N and metric cells with an interval "
            f"({listed}; the largest difference, {m} of {model} at N = {n}, is {largest}): "
            "there the steps of a split flock move the eq. 5 means, and a verdict on those "
            "means can rest on the splits where the difference is large against its tolerance."
        )
    else:
        verdict = (
            f"In none of the {cells} model, N and metric cells with an interval do the "
            f"one-group means differ from the all-step means beyond their {pct} interval: the "
            "steps of a split flock move no eq. 5 mean by more than the spread over runs "
            "resolves, so no verdict rests on the splits."
        )
    return f"## Split time\n\n{head}\n{markdown_table(_view(table))}\n{verdict}\n"


def _g(v: float) -> str:
    """A number to 3 significant digits, NaN as a dash."""
    return f"{v:.3g}" if np.isfinite(v) else "–"


def _with_interval(mean: float, low: float, high: float) -> str:
    """'0.251 [0.21, 0.29]'; the bare mean where the interval is undefined."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return _g(mean)
    return f"{_g(mean)} [{_g(low)}, {_g(high)}]"


def _view(table: pd.DataFrame) -> pd.DataFrame:
    """The table as the summary prints it: each mean beside its interval."""
    view = pd.DataFrame(
        {
            "model": table["model"],
            "N": table["n"],
            "runs": table["runs"],
            "split fraction": [
                _with_interval(*v)
                for v in table[
                    ["split_fraction_mean", "split_fraction_low", "split_fraction_high"]
                ].to_numpy()
            ],
            "runs one group": table["runs_one_group"],
        }
    )
    for m in METRICS:
        view[f"{m} all"] = table[f"{m}_all"].map(_g)
        view[f"{m} one group"] = table[f"{m}_one_group"].map(_g)
        view[f"{m} diff"] = [
            _with_interval(*v)
            for v in table[[f"{m}_diff", f"{m}_diff_low", f"{m}_diff_high"]].to_numpy()
        ]
    return view
