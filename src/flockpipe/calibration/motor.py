"""uM-A calibration against sub-uM (Section 3.2): motor coefficient and aggregated sensor noise.

uM-A replaces motors, gears, servos and wheel-floor contact by one linear coefficient g between the
commanded wheel speeds and the wheel displacement of a control period, ``d = g v T``; its single
omnidirectional sensor gets the noise level actually realised by the sub-uM board (noise, message
loss and held readings together). Both are fitted from the per-period sub-uM log
(:data:`flockpipe.models.submicro.LOG_COLUMNS`):

* ``motor_gain``, protocol ``open_loop`` (default): the paper's "dedicated" calibration
  experiment. One sub-uM robot receives piecewise-constant wheel commands (:func:`step_commands`:
  straight and turning levels over the whole speed range, each held ``hold`` seconds) through
  the same motors (acceleration-limited ramp, servos, wheel-floor contact) as in the flock; g is
  the least-squares slope through the origin of the realised on the commanded wheel displacement
  per control period, ramps included (:func:`fit_open_loop_gain`);
* ``motor_gain``, protocol ``closed_loop``: the same slope, ``g = sum(c d) / sum(c^2)``, over the
  flock runs' own per-period log, with c = v T the wheel displacement commanded at period k and
  d the one realised between k and k + 1, over both wheels of every robot. It is always reported
  (as ``motor_gain_closed_loop``). In the flock the commands jitter faster than the
  acceleration-limited wheels follow (sensor noise through K_w), so this slope measures how much
  of that jitter the wheels pass (about 0.2), not how far a commanded robot goes: applied, it
  makes uM-A robots move at a fifth of their commanded speed;
* ``distance_ratio`` (reported, not applied): ``sum(d) / sum(c)``, the ratio of realised to
  commanded wheel travel; it is not a usable gain either (about 1.35-1.4 here: the rate limit
  clips the command spikes asymmetrically): modelling the rate-limited ramp in uM-A would be the
  way to capture it;
* ``range_noise``: RMS of the multiplicative range error ``z_used / z_true - 1``;
* ``bearing_noise``: RMS of the bearing error ``b_used - b_true`` [rad].

Periods before ``k_start`` (the transient that eq. 5 drops) are left out. ``stderr`` is the
standard error over the independent runs (the spread of per-run estimates / sqrt(runs)).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.io import ArtifactError, read_metadata, read_table, register_schema
from flockpipe.provenance import check_params
from flockpipe.scenario import Scenario

KIND = "motor"
PARAMETERS = ("motor_gain", "range_noise", "bearing_noise")
# reported beside the applied parameters, for the record (not applied)
REPORTED = (*PARAMETERS, "motor_gain_closed_loop", "distance_ratio")
PROTOCOLS = ("open_loop", "closed_loop")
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
            "motor_gain_closed_loop": sums["motor_cd"] / sums["motor_cc"],
            "distance_ratio": sums["motor_d"] / sums["motor_c"],
            "range_noise": np.sqrt(sums["range_e2"] / sums["sensor_n"]),
            "bearing_noise": np.sqrt(sums["bearing_e2"] / sums["sensor_n"]),
        }
    )


def fit_motor_calibration(
    log: pd.DataFrame,
    k_start: int = 0,
    run_columns: tuple[str, ...] = ("run",),
    open_loop: tuple[float, float, int] | None = None,
) -> pd.DataFrame:
    """Fit the uM-A motor coefficient and sensor sigmas from sub-uM per-period logs.

    ``log`` has the columns of the ``submicro_log`` table (several artifacts may be concatenated;
    ``run_columns`` then names the columns that together identify one independent run, e.g.
    ``("n", "traj", "run")``). ``open_loop`` = (gain, stderr, samples) from
    :func:`fit_open_loop_gain` replaces the closed-loop ``motor_gain`` (protocol ``open_loop``).
    Returns the ``motor`` table: parameter, value, stderr, n_samples.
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
        "motor_gain_closed_loop": kept["motor_n"].sum(),
        "range_noise": kept["sensor_n"].sum(),
        "bearing_noise": kept["sensor_n"].sum(),
    }
    values = {p: float(total[p]) for p in REPORTED}
    errors = {p: float(stderr[p]) for p in REPORTED}
    if open_loop is not None:
        values["motor_gain"], errors["motor_gain"], counts["motor_gain"] = open_loop
    return pd.DataFrame(
        {
            "parameter": list(REPORTED),
            "value": [values[p] for p in REPORTED],
            "stderr": [errors[p] for p in REPORTED],
            "n_samples": np.array([counts[p] for p in REPORTED], dtype=np.int64),
        }
    )


def step_commands(v_max: float, levels: int, hold: float, dt: float, seed: int) -> np.ndarray:
    """Wheel commands (S, 2) [m/s] of the open-loop experiment: ``levels`` piecewise-constant
    (v_l, v_r) pairs, half straight (v_l = v_r) and half turning, uniform in [-v_max, v_max],
    each held for ``hold`` seconds (seeded)."""
    if levels < 1 or hold < dt:
        raise ValueError(f"need levels >= 1 and hold >= the control period, got {levels}, {hold}")
    rng = np.random.default_rng(seed)
    pairs = rng.uniform(-v_max, v_max, size=(levels, 2))
    pairs[::2, 1] = pairs[::2, 0]
    return np.repeat(pairs, int(round(hold / dt)), axis=0)


def fit_open_loop_gain(commands: np.ndarray, poses: np.ndarray, axle: float, dt: float):
    """Least-squares slope of realised on commanded wheel displacement per control period.

    ``poses`` (S + 1, 3) of a robot driven by ``commands`` (S, 2); the realised wheel travel of a
    period follows from the pose change: d_l,r = s -+ dtheta L / 2, with s the arc length of the
    period (chord along the mid-period heading, times (dtheta/2) / sin(dtheta/2)).
    Returns (gain, stderr over the command levels, samples).
    """
    dxy = np.diff(poses[:, :2], axis=0)
    dth = np.angle(np.exp(1j * np.diff(poses[:, 2])))
    mid = poses[:-1, 2] + dth / 2
    half = dth / 2
    arc = np.where(np.abs(half) > 1e-12, half / np.sin(np.where(half == 0, 1.0, half)), 1.0)
    ds = (dxy[:, 0] * np.cos(mid) + dxy[:, 1] * np.sin(mid)) * arc  # chord -> arc length
    d = np.stack([ds - dth * axle / 2, ds + dth * axle / 2], axis=1)
    c = commands * dt
    gain = float((c * d).sum() / (c * c).sum())
    change = np.r_[True, np.any(np.diff(commands, axis=0) != 0, axis=1)]
    level = np.cumsum(change) - 1
    per = [
        (c[level == i] * d[level == i]).sum() / (c[level == i] ** 2).sum()
        for i in range(level.max() + 1)
        if (c[level == i] ** 2).sum() > 0
    ]
    stderr = float(np.std(per, ddof=1) / np.sqrt(len(per))) if len(per) > 1 else float("nan")
    return gain, stderr, int(c.size)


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


def calibrated_scenario(scenario: Scenario, table, consumer: str) -> Scenario:
    """``scenario`` with a motor table applied (:func:`apply_motor_calibration`). ``table`` is
    the table itself or its path; a path is refused when the table was made with other
    parameters than ``scenario``'s (:func:`flockpipe.provenance.check_params`, whose error
    names ``consumer``) or lacks one of :data:`PARAMETERS` (an ArtifactError naming the file)."""
    if isinstance(table, pd.DataFrame):
        return apply_motor_calibration(scenario, table)
    frame = read_table(table, KIND)  # a missing or foreign file is named before its metadata
    check_params(read_metadata(table), table, scenario.flat_params(), consumer)
    try:
        return apply_motor_calibration(scenario, frame)
    except ValueError as exc:
        raise ArtifactError(f"{table}: {exc}") from None
