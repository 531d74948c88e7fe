"""uM-A calibration against sub-uM (Section 3.2): motor coefficient and aggregated sensor noise.

uM-A replaces motors, gears, servos and wheel-floor contact by one linear coefficient g between the
commanded wheel speeds and the wheel displacement of a control period, ``d = g v T``; its single
omnidirectional sensor gets the noise level actually realised by the sub-uM board (noise, message
loss and held readings together). Both are fitted from the per-period sub-uM log
(:data:`flockpipe.models.submicro.LOG_COLUMNS`):

* ``motor_gain``: least squares through the origin per control period,
  ``g = sum(c d) / sum(c^2)``, with c = v T the wheel displacement commanded at period k and d the
  one realised between k and k + 1, over both wheels of every robot. When the commands jitter
  faster than the acceleration-limited wheels follow (sensor noise through K_w), g is well below
  the steady-state gain of ~1: a single coefficient cannot represent that low-pass, and least
  squares picks the value that best reproduces the per-period displacements;
* ``distance_ratio`` (reported, not applied): ``sum(d) / sum(c)``, the ratio of realised to
  commanded wheel travel; it is not a usable gain either (about 1.35-1.4 here: the rate limit
  clips the command spikes asymmetrically), which is why the issue note discusses modelling the
  rate-limited ramp in uM-A instead;
* ``range_noise``: RMS of the multiplicative range error ``z_used / z_true - 1``;
* ``bearing_noise``: RMS of the bearing error ``b_used - b_true`` [rad].

Periods before ``k_start`` (the transient that eq. 5 drops) are left out. ``stderr`` is the
standard error over the independent runs (the spread of per-run estimates / sqrt(runs)).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.io import register_schema
from flockpipe.scenario import Scenario

KIND = "motor"
PARAMETERS = ("motor_gain", "range_noise", "bearing_noise")
# reported beside the applied parameters, for the record (not applied): sum(d) / sum(c)
REPORTED = (*PARAMETERS, "distance_ratio")
register_schema(
    KIND,
    {
        "parameter": pa.string(),
        "value": pa.float64(),
        "stderr": pa.float64(),
        "n_samples": pa.int64(),
    },
)

_SUMS = (
    "motor_n",
    "motor_c",
    "motor_d",
    "motor_cd",
    "motor_cc",
    "sensor_n",
    "range_e2",
    "bearing_e2",
)


def _estimates(sums: pd.DataFrame) -> pd.DataFrame:
    """motor_gain, range_noise, bearing_noise from summed log columns (one row per group)."""
    return pd.DataFrame(
        {
            "motor_gain": sums["motor_cd"] / sums["motor_cc"],
            "distance_ratio": sums["motor_d"] / sums["motor_c"],
            "range_noise": np.sqrt(sums["range_e2"] / sums["sensor_n"]),
            "bearing_noise": np.sqrt(sums["bearing_e2"] / sums["sensor_n"]),
        }
    )


def fit_motor_calibration(
    log: pd.DataFrame, k_start: int = 0, run_columns: tuple[str, ...] = ("run",)
) -> pd.DataFrame:
    """Fit the uM-A motor coefficient and sensor sigmas from sub-uM per-period logs.

    ``log`` has the columns of the ``submicro_log`` table (several artifacts may be concatenated;
    ``run_columns`` then names the columns that together identify one independent run, e.g.
    ``("n", "traj", "run")``). Returns the ``motor`` table: parameter, value, stderr, n_samples.
    """
    kept = log[log["step"] >= k_start]
    if kept.empty or kept["motor_cc"].sum() <= 0.0 or kept["sensor_n"].sum() <= 0:
        raise ValueError(f"no sub-uM log rows with motion and readings at steps >= {k_start}")
    total = _estimates(kept[list(_SUMS)].sum().to_frame().T).iloc[0]
    per_run = _estimates(kept.groupby(list(run_columns))[list(_SUMS)].sum())
    n_runs = len(per_run)
    stderr = per_run.std(ddof=1) / np.sqrt(n_runs) if n_runs > 1 else per_run.std() * np.nan
    counts = {
        "motor_gain": kept["motor_n"].sum(),
        "distance_ratio": kept["motor_n"].sum(),
        "range_noise": kept["sensor_n"].sum(),
        "bearing_noise": kept["sensor_n"].sum(),
    }
    return pd.DataFrame(
        {
            "parameter": list(REPORTED),
            "value": [float(total[p]) for p in REPORTED],
            "stderr": [float(stderr[p]) for p in REPORTED],
            "n_samples": np.array([counts[p] for p in REPORTED], dtype=np.int64),
        }
    )


def apply_motor_calibration(scenario: Scenario, table: pd.DataFrame) -> Scenario:
    """The scenario with uM-A's motor_gain and aggregated sensor sigmas from a ``motor`` table."""
    values = dict(zip(table["parameter"], table["value"], strict=True))
    missing = [p for p in PARAMETERS if p not in values]
    if missing:
        raise ValueError(f"motor calibration table lacks {missing}")
    return scenario.with_(
        motor_gain=float(values["motor_gain"]),
        range_noise=float(values["range_noise"]),
        bearing_noise=float(values["bearing_noise"]),
    )
