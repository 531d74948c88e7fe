"""System identification of uM-C geometric (Section 4.2.2): Gamma of eq. 9 by Nelder-Mead (eq. 13).

1. Perturbation experiments: uM-A runs from the random initial placement (the transient into the
   flock is the response), L runs per N, on their own random streams ("mma-perturbation").
2. Candidate model: eq. 8 at the measured mean speed V times Gamma (eq. 9), initial zone fractions
   of eqs. 10-12 times N_ngb, and the expected M_d[k] of the model (models/meanfield.py).
3. theta_o = argmin_Gamma sum_N sum_l sum_k (M^_d[k](Gamma, N) - M_d,l[k](N))^2 (eq. 13), SciPy's
   Nelder-Mead with at most ``max_calls`` calls and xatol = fatol = ``tolerance``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.optimize import minimize

from flockpipe.geometry import chain_start, geometric_probabilities
from flockpipe.io import read_checked, read_table, register_schema
from flockpipe.models.meanfield import expected_curves
from flockpipe.scenario import Scenario

GAMMA_NAMES = ("gamma_rf", "gamma_fr", "gamma_fa", "gamma_af")
PERTURBATION_MODEL = "mma-perturbation"

register_schema(
    "gamma",
    {
        **{g: pa.float64() for g in GAMMA_NAMES},
        "speed": pa.float64(),
        "loss": pa.float64(),
        "calls": pa.int64(),
        "converged": pa.bool_(),
        "init": pa.string(),
        "md_mode": pa.string(),
        "message": pa.string(),
    },
)
register_schema("speed", {"run": pa.int32(), "speed": pa.float64()})


@dataclass(frozen=True)
class Response:
    """Measured perturbation response at one N: M_d[k] of every run (L, S+1), for one metric k."""

    n_robots: int
    md: np.ndarray

    @property
    def mean(self) -> np.ndarray:
        return self.md.mean(axis=0)


def perturbation_experiments(scenario: Scenario, n_robots: int, n_runs: int, seed: int):
    """uM-A with kinematics from random placement on the streams of PERTURBATION_MODEL.

    Returns (metrics table, speed table): per-step M_c,k, M_d,k of every run, and each run's mean
    robot speed over k >= k_start (V of eq. 8).
    """
    from flockpipe.calibration.transitions import mean_speed
    from flockpipe.metrics import check_ks
    from flockpipe.models.absolute import run_arrays
    from flockpipe.models.base import metrics_frame
    from flockpipe.rng import kernel_states
    from flockpipe.scenario import initial_poses

    traj = scenario.trajectory.kind
    poses0 = initial_poses(seed, traj, n_robots, n_runs, scenario.robot.diameter)
    states = kernel_states(seed, PERTURBATION_MODEL, n_robots, traj, n_runs=n_runs)
    mc, md, poses = run_arrays(scenario, poses0, states, kinematics=True, record_traj=True)
    speeds = [mean_speed(poses[r : r + 1], scenario.dt, scenario.k_start) for r in range(n_runs)]
    metrics = metrics_frame(mc, md, check_ks(scenario.ks, n_robots), scenario.dt)
    return metrics, pd.DataFrame({"run": np.arange(n_runs, dtype=np.int32), "speed": speeds})


def response_from_metrics(metrics: pd.DataFrame, n_robots: int, k: int) -> Response:
    """The (L, S+1) array of M_d,k[step] per run from a metrics table."""
    sub = metrics[metrics["k"] == k].sort_values(["run", "step"])
    n_runs = sub["run"].nunique()
    return Response(n_robots, sub["md"].to_numpy(dtype=np.float64).reshape(n_runs, -1))


def read_perturbations(
    metric_paths, speed_paths, k: int, own: dict, consumer
) -> tuple[list[Response], list[np.ndarray], list[dict]]:
    """The perturbation experiments of Section 4.2.2 as eq. 13 reads them, one N per path.

    Per pair of ``metric_paths[i]`` (kind metrics, its parameters checked against ``own``, the
    flat parameters of the job that writes ``consumer``) and ``speed_paths[i]`` (kind speed):
    the :class:`Response` (L, S+1) of M_d,k, the per-run mean speeds (L,) [m/s] in the same run
    order, and the metrics' metadata. V of eq. 8 is the mean of every run's speed.
    """
    responses, speeds, metas = [], [], []
    for metrics_path, speed_path in zip(metric_paths, speed_paths, strict=True):
        metrics, meta = read_checked(metrics_path, "metrics", own, consumer)
        speed = read_table(speed_path, "speed").sort_values("run")
        responses.append(response_from_metrics(metrics, int(meta["n"]), k))
        if speed.shape[0] != responses[-1].md.shape[0]:
            raise ValueError(
                f"{speed_path}: {speed.shape[0]} runs of speed but {responses[-1].md.shape[0]} "
                f"runs of M_d in {metrics_path}"
            )
        speeds.append(speed["speed"].to_numpy(dtype=np.float64))
        metas.append(meta)
    return responses, speeds, metas


def candidate_md(
    gamma,
    speed: float,
    scenario: Scenario,
    n_robots: int,
    n_steps: int,
    k: int,
    init: str = "paper",
    md_mode: str = "exact",
    R_p: float | None = None,
) -> np.ndarray:
    """Expected M_d,k[0..n_steps] of the candidate model (eqs. 8-12) at N = n_robots."""
    p = geometric_probabilities(scenario, speed, gamma, R_p)
    n_ngb, f0 = chain_start(scenario, n_robots, init)
    return expected_curves(p, n_ngb, f0, n_steps, [k], md_mode)[1][:, 0]


def eq13_loss(
    gamma,
    responses: list[Response],
    speed: float,
    scenario: Scenario,
    k: int,
    init: str = "paper",
    md_mode: str = "exact",
    R_p: float | None = None,
) -> float:
    """sum_N sum_l sum_k (M^_d(Gamma) - M_d,l)^2 (eq. 13); Gamma outside [0, 1] is clipped and
    penalised by its squared distance to the box, so Nelder-Mead stays in the valid range."""
    g = np.asarray(gamma, dtype=np.float64)
    clipped = np.clip(g, 0.0, 1.0)
    total = 1e3 * float(np.sum((g - clipped) ** 2))
    for resp in responses:
        model = candidate_md(
            clipped, speed, scenario, resp.n_robots, resp.md.shape[1] - 1, k, init, md_mode, R_p
        )
        total += float(np.sum((resp.md - model[None, :]) ** 2))
    return total


def fit_gamma(
    responses: list[Response],
    speed: float,
    scenario: Scenario,
    k: int,
    gamma0,
    max_calls: int = 2000,
    tolerance: float = 1e-4,
    init: str = "paper",
    md_mode: str = "exact",
    R_p: float | None = None,
) -> pd.DataFrame:
    """Table 2: Gamma_R-F, Gamma_F-R, Gamma_F-A, Gamma_A-F minimising eq. 13, one row."""
    res = minimize(
        eq13_loss,
        np.asarray(gamma0, dtype=np.float64),
        args=(responses, speed, scenario, k, init, md_mode, R_p),
        method="Nelder-Mead",
        options={"maxfev": int(max_calls), "xatol": tolerance, "fatol": tolerance},
    )
    gamma = np.clip(res.x, 0.0, 1.0)
    row = {name: float(v) for name, v in zip(GAMMA_NAMES, gamma, strict=True)}
    row.update(
        speed=float(speed),
        loss=float(res.fun),
        calls=int(res.nfev),
        converged=bool(res.success),
        init=init,
        md_mode=md_mode,
        message=str(res.message),
    )
    return pd.DataFrame([row])


def gamma_and_speed(table) -> tuple[np.ndarray, float | None]:
    """(Gamma array, V or None) from a gamma table, or from a plain list of four Gammas."""
    if isinstance(table, pd.DataFrame):
        row = table.iloc[0]
        return row[list(GAMMA_NAMES)].to_numpy(dtype=np.float64), float(row["speed"])
    return np.asarray(table, dtype=np.float64), None


def evaluate_gamma(
    gamma_table: pd.DataFrame,
    responses: dict[str, list[Response]],
    scenario: Scenario,
    k: int,
    R_p: float | None = None,
) -> pd.DataFrame:
    """Per N and role ('fit', 'eval'): RMSE over steps of model vs measured mean M_d[k], and the
    eq. 5 means (k >= k_start) of both."""
    gamma, speed = gamma_and_speed(gamma_table)
    row = gamma_table.iloc[0]
    rows = []
    for role, resps in responses.items():
        for resp in resps:
            model = candidate_md(
                gamma,
                speed,
                scenario,
                resp.n_robots,
                resp.md.shape[1] - 1,
                k,
                row["init"],
                row["md_mode"],
                R_p,
            )
            meas = resp.mean
            ks = scenario.k_start
            rows.append(
                {
                    "n": resp.n_robots,
                    "role": role,
                    "runs": resp.md.shape[0],
                    "rmse": float(np.sqrt(np.mean((model - meas) ** 2))),
                    "md_model": float(model[ks:].mean()),
                    "md_measured": float(meas[ks:].mean()),
                }
            )
    out = pd.DataFrame(rows)
    out["difference"] = out["md_model"] - out["md_measured"]
    return out
