"""Does the calibration of Section 3.2 bring uM-A closer to sub-uM? Both uM-A beside sub-uM."""

from __future__ import annotations

import pandas as pd

from flockpipe.metrics import summary_over_runs, time_mean

EFFECT_SOURCES = ("submicro", "calibrated", "uncalibrated")


def calibration_effect(runs: dict[str, dict[tuple[str, int], pd.DataFrame]], k_start: int, k: int):
    """Eq. 5 means (mean and std over runs) of sub-uM, of uM-A with the
    fitted calibration and of uM-A with coefficient 1 and the nominal sigmas, per trajectory, N
    and metric, with each uM-A's error against sub-uM and whether calibration brings uM-A closer.

    ``runs[source][(traj, n)]`` is a metrics table (run, step, k, mc, md) of source ``source`` in
    :data:`EFFECT_SOURCES`.
    """
    rows = []
    for traj, n in sorted(runs["submicro"]):
        stats = {}
        for source in EFFECT_SOURCES:
            per_run = time_mean(runs[source][(traj, n)], k_start)
            summ = summary_over_runs(per_run[per_run["k"] == k])
            stats[source] = summ.iloc[0]
        for metric in ("mc", "md"):
            row = {"traj": traj, "n": n, "k": k, "metric": metric}
            for source in EFFECT_SOURCES:
                row[f"{source}_mean"] = stats[source][f"{metric}_mean"]
                row[f"{source}_std"] = stats[source][f"{metric}_std"]
            for source in EFFECT_SOURCES[1:]:
                row[f"{source}_error"] = row[f"{source}_mean"] - row["submicro_mean"]
            row["calibrated_closer"] = abs(row["calibrated_error"]) < abs(row["uncalibrated_error"])
            rows.append(row)
    return pd.DataFrame(rows)
