"""The trajectory table: the poses of a run set, (R, S + 1, N, 3) of (x [m], y [m], theta
[rad]), as the long table (run, step, robot, x, y, theta) that trajectory files hold, and back.

The table holds the poses as float32; :func:`traj_array` reads them back as float64.
"""

from __future__ import annotations

import numpy as np
import pandas as pd


def traj_frame(poses: np.ndarray) -> pd.DataFrame:
    """Long trajectory table from an array of shape (runs, steps + 1, N, 3) of (x, y, theta);
    :func:`traj_array` is its inverse."""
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


def traj_array(traj: pd.DataFrame) -> np.ndarray:
    """Inverse of :func:`traj_frame`: array (runs, steps + 1, N, 3) of (x, y, theta), sorted by
    run, step, robot."""
    t = traj.sort_values(["run", "step", "robot"])
    n_runs = t["run"].nunique()
    n_t = t["step"].nunique()
    n_rob = t["robot"].nunique()
    return t[["x", "y", "theta"]].to_numpy(dtype=np.float64).reshape(n_runs, n_t, n_rob, 3)
