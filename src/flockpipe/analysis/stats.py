"""Statistics: Mann-Whitney U tests and every model's error against its reference model.

Section 3.2 tests uM-A with against without kinematics on the per-run means of M_c (eq. 5) with a
Mann-Whitney U test over 20 runs each; Sections 3-6 compare each model with the next more
accurate one (uM-A against sub-uM, uM-C and uM-R against uM-A). Inputs are per-run tables
(columns model, traj, n, run, k, mc, md: the ``summary`` artifacts); outputs are small tables.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.stats import mannwhitneyu

from flockpipe.analysis.metric_names import METRICS
from flockpipe.io import register_schema
from flockpipe.registry import references
from flockpipe.scenario import MAIN_CASE

# Each model and the model it is calibrated against / compared with in the paper (Figs. 4, 5, 7-14).
REFERENCES: dict[str, str] = references()

COMPARISON_COLUMNS: dict[str, pa.DataType] = {
    "model": pa.string(),
    "reference": pa.string(),
    "traj": pa.string(),
    "n": pa.int32(),
    "k": pa.int16(),
    "metric": pa.string(),
    "n_model": pa.int32(),
    "n_ref": pa.int32(),
    "mean_model": pa.float64(),
    "std_model": pa.float64(),
    "mean_ref": pa.float64(),
    "std_ref": pa.float64(),
    "error": pa.float64(),
    "abs_error": pa.float64(),
    "rel_error": pa.float64(),
    "u": pa.float64(),
    "p": pa.float64(),
}
register_schema("comparison", COMPARISON_COLUMNS)


COHESION_COLUMNS = {
    "model": pa.string(),
    "traj": pa.string(),
    "n": pa.int32(),
    "runs": pa.int32(),
    "one_group_start": pa.int32(),
    "one_group": pa.int32(),
    "groups_mean": pa.float64(),
    "groups_max": pa.int32(),
    "split_fraction_mean": pa.float64(),
}
register_schema("cohesion", COHESION_COLUMNS)


def cohesion_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Is each flock one flock? Per model, trajectory and N, from per-run summaries with
    :func:`flockpipe.metrics.flock_split`'s columns (one row per run and k; the smallest k is
    used): the number of runs, the runs that are one group (robots linked within the sensing
    range) at the first and at the last step, the mean and largest number of groups at the last
    step, and the mean fraction of steps k >= k_start the flock was split."""
    first_k = runs[runs["k"] == runs.groupby(["model", "traj", "n"])["k"].transform("min")]
    g = first_k.groupby(["model", "traj", "n"], sort=True)
    out = pd.DataFrame(
        {
            "runs": g["run"].nunique(),
            "one_group_start": g["components_start"].agg(lambda c: int((c == 1).sum())),
            "one_group": g["components"].agg(lambda c: int((c == 1).sum())),
            "groups_mean": g["components"].mean(),
            "groups_max": g["components"].max(),
            "split_fraction_mean": g["split_fraction"].mean(),
        }
    ).reset_index()
    ints = {c: "int32" for c, t in COHESION_COLUMNS.items() if t == pa.int32()}
    return out[list(COHESION_COLUMNS)].astype(ints)


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Two-sided Mann-Whitney U test of samples a and b (NaNs dropped): (U of a, p-value).

    Returns (nan, nan) when a sample is empty; p = 1 when every value of both samples is equal
    (no evidence of a shift), where SciPy's normal approximation is undefined.
    """
    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    x = x[np.isfinite(x)]
    y = y[np.isfinite(y)]
    if x.size == 0 or y.size == 0:
        return float("nan"), float("nan")
    if np.all(x == x[0]) and np.all(y == x[0]):
        return float(x.size * y.size) / 2.0, 1.0
    res = mannwhitneyu(x, y, alternative="two-sided")
    return float(res.statistic), float(res.pvalue)


def compare(
    per_run: pd.DataFrame,
    model: str,
    reference: str,
    metrics: Iterable[str] = tuple(METRICS),
) -> pd.DataFrame:
    """Error of ``model`` against ``reference`` per trajectory, N, k and metric, with its U test.

    ``error`` is the difference of the means over runs (model - reference), ``rel_error`` that
    difference over |mean of the reference|; ``p`` the two-sided Mann-Whitney p-value of the two
    sets of per-run means. A metric the model does not produce (M_c of uM-C: all NaN) is skipped.
    """
    a_all = per_run[per_run["model"] == model]
    b_all = per_run[per_run["model"] == reference]
    rows = []
    keys = ["traj", "n", "k"]
    b_groups = dict(tuple(b_all.groupby(keys)))
    for key, a in a_all.groupby(keys):
        b = b_groups.get(key)
        if b is None:
            continue
        for metric in metrics:
            xa = a[metric].to_numpy(dtype=float)
            xb = b[metric].to_numpy(dtype=float)
            xa = xa[np.isfinite(xa)]
            xb = xb[np.isfinite(xb)]
            if xa.size == 0 or xb.size == 0:
                continue
            u, p = mann_whitney(xa, xb)
            mean_a, mean_b = float(xa.mean()), float(xb.mean())
            err = mean_a - mean_b
            rows.append(
                {
                    "model": model,
                    "reference": reference,
                    "traj": key[0],
                    "n": int(key[1]),
                    "k": int(key[2]),
                    "metric": metric,
                    "n_model": xa.size,
                    "n_ref": xb.size,
                    "mean_model": mean_a,
                    "std_model": float(xa.std(ddof=1)) if xa.size > 1 else float("nan"),
                    "mean_ref": mean_b,
                    "std_ref": float(xb.std(ddof=1)) if xb.size > 1 else float("nan"),
                    "error": err,
                    "abs_error": abs(err),
                    "rel_error": err / abs(mean_b) if mean_b != 0 else float("nan"),
                    "u": u,
                    "p": p,
                }
            )
    return pd.DataFrame(rows, columns=list(COMPARISON_COLUMNS))


def model_errors(per_run: pd.DataFrame, references: Mapping[str, str] = REFERENCES) -> pd.DataFrame:
    """Each present model against its present reference (Sections 3-6), per group and metric."""
    present = set(per_run["model"].unique())
    frames = [
        compare(per_run, m, r) for m, r in references.items() if m in present and r in present
    ]
    frames = [f for f in frames if not f.empty]
    if not frames:
        return pd.DataFrame(columns=list(COMPARISON_COLUMNS))
    return pd.concat(frames, ignore_index=True)


def kinematics_test(
    per_run: pd.DataFrame, traj: str = MAIN_CASE.traj, k: int = MAIN_CASE.k
) -> pd.DataFrame:
    """Section 3.2: uM-A with (``mma``) against without kinematics (``mma-nokin``), per N.

    ``error`` is nokin - kin; the paper reports the p-values of M_c (M_d is included as well).
    """
    sub = per_run[(per_run["traj"] == traj) & (per_run["k"] == k)]
    return compare(sub, "mma-nokin", "mma")


def sensitivity(
    errors: pd.DataFrame, n_robots: int, ks: Sequence[int], traj: str = MAIN_CASE.traj
) -> pd.DataFrame:
    """Section 6: the model errors at one N for each k of the sensitivity analysis (Fig. 15)."""
    keep = (errors["n"] == n_robots) & (errors["k"].isin(list(ks))) & (errors["traj"] == traj)
    return errors[keep].sort_values(["metric", "model", "k"]).reset_index(drop=True)
