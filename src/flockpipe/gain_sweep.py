"""The controller-gain sweep that chooses K_u, K_w, k_mig and k_nav once, before any comparison
between models (docs/scenario.md, Controller), run in uM-A with kinematics:

    python -m flockpipe.gain_sweep --out results/gain_sweep.parquet [--runs 20] [--jobs 2]
    python -m flockpipe.gain_sweep --confirm submicro --k-u 0.6 --k-w 2 --k-mig 2 --k-nav 0.1

Each setting runs ``runs`` runs at every N of ``--n`` on both trajectories, from the common
start poses of the pipeline's seed, and is judged by the criteria, in order:

1. cohesion: one connected group (robots linked at the sensing range, 1.5 m) at the last step
   in at least 95 % of the runs (19 of 20), at every N, on both trajectories;
2. tracking: on the figure eight the flock's centroid stays within ``max_centroid_error`` m of
   p_ref(t), on average over k >= k_start and over runs, at every N;
3. among the settings passing both, the least compressed flock: the largest M_d (k = 3) at
   N = 20 on the figure eight, eq. 5 mean over runs.

The table has one row per (setting, trajectory, N): groups at the last step (mean, runs that are
one group), mean centroid error (eight only), eq. 5 means of M_c and M_d.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

GRID = {
    "k_u": (0.4, 0.6, 0.8),
    "k_w": (1.0, 2.0),
    "k_mig": (1.0, 2.0),
    "k_nav": (0.0, 0.05, 0.1, 0.2, 0.4),
}
GAINS = tuple(GRID)
N_ROBOTS = (4, 10, 20, 40, 100)
TRAJECTORIES = ("static", "eight")


def centroid_error(poses: np.ndarray, reference: np.ndarray, k_start: int) -> np.ndarray:
    """Per run, the mean over steps k >= k_start of |centroid(k) - p_ref(k T)| [m].

    ``poses`` (R, S+1, N, 3), ``reference`` (S+1, 2)."""
    centroid = poses[:, :, :, :2].mean(axis=2)
    return np.linalg.norm(centroid[:, k_start:] - reference[k_start:], axis=-1).mean(axis=1)


def groups_at(poses: np.ndarray, step: int, link: float) -> np.ndarray:
    """Per run, the number of connected groups (robots linked within ``link`` m) at ``step``."""
    from flockpipe.metrics import sensing_components

    parent = np.empty(poses.shape[2], np.int64)
    return np.array(
        [
            sensing_components(
                np.ascontiguousarray(p[step, :, 0]), np.ascontiguousarray(p[step, :, 1]),
                link**2, parent,
            )
            for p in poses
        ]
    )  # fmt: skip


def simulated_poses(model: str, scen, n: int, runs: int, seed: int):
    """Poses (R, S+1, N, 3) and eq. 5 means of M_c, M_d (k = 3, or N - 1 below N = 4) per run
    of ``model`` at these settings: what its ``simulate`` gives, uM-A through ``run_arrays``
    directly (same placement, same streams) to skip the trajectory table."""
    from flockpipe.io import traj_array
    from flockpipe.metrics import check_ks
    from flockpipe.models import absolute
    from flockpipe.models.loader import model_function
    from flockpipe.rng import kernel_states
    from flockpipe.scenario import initial_poses

    ks = check_ks([min(3, n - 1)], n)
    if model in absolute.MODEL_NAMES.values():
        poses0 = initial_poses(seed, scen.trajectory.kind, n, runs, scen.robot.diameter)
        states = kernel_states(seed, model, n, scen.trajectory.kind, n_runs=runs)
        kin = model == absolute.MODEL_NAMES[True]
        mc, md, poses = absolute.run_arrays(scen, poses0, states, kinematics=kin, ks=ks)
        return poses, mc[:, scen.k_start :, 0].mean(axis=1), md[:, scen.k_start :, 0].mean(axis=1)
    res = model_function(model)(scen.with_(ks=tuple(ks)), n, runs, seed, record_traj=True)
    m = res.metrics[res.metrics["step"] >= scen.k_start].groupby("run")[["mc", "md"]].mean()
    return traj_array(res.traj), m["mc"].to_numpy(), m["md"].to_numpy()


def run_setting(task: tuple) -> dict:
    """The row of one (model, gains, N, trajectory) cell of the sweep (module docstring)."""
    model, gains, n, traj, runs, seed, config = task
    from flockpipe.scenario import Scenario

    scen = Scenario.from_config(config, traj=traj).with_(**gains)
    poses, mc, md = simulated_poses(model, scen, n, runs, seed)
    link = scen.sensing.range
    last = groups_at(poses, -1, link)
    steps = np.arange(scen.n_steps + 1)
    error = (
        centroid_error(poses, scen.trajectory.position(steps * scen.dt), scen.k_start)
        if traj == "eight"
        else np.full(runs, np.nan)
    )
    return {
        "model": model, **gains, "traj": traj, "n": n, "runs": runs,
        "groups_start_mean": float(groups_at(poses, 0, link).mean()),
        "groups_mean": float(last.mean()), "one_group_runs": int((last == 1).sum()),
        "centroid_error": float(np.mean(error)), "mc": float(mc.mean()), "md": float(md.mean()),
    }  # fmt: skip


def judge(
    table: pd.DataFrame, min_one_group: float = 0.95, max_centroid_error: float = 0.3
) -> pd.DataFrame:
    """One row per setting: the worst cell of each criterion, whether it passes, M_d at N = 20
    on the eight, and its rank (1 = chosen) among the settings that pass."""
    rows = []
    for gains, cell in table.groupby(list(GAINS)):
        eight = cell[cell["traj"] == "eight"]
        md20 = eight.loc[eight["n"] == 20, "md"]
        row = dict(zip(GAINS, gains, strict=True))
        row.update(
            min_one_group_runs=int(cell["one_group_runs"].min()),
            worst_n=int(cell.loc[cell["one_group_runs"].idxmin(), "n"]),
            max_groups_mean=float(cell["groups_mean"].max()),
            max_centroid_error=float(eight["centroid_error"].max()),
            md_n20=float(md20.iloc[0]) if len(md20) else np.nan,
        )
        row["cohesive"] = row["min_one_group_runs"] >= min_one_group * cell["runs"].min()
        row["tracks"] = row["max_centroid_error"] <= max_centroid_error
        row["passes"] = row["cohesive"] and row["tracks"]
        rows.append(row)
    out = pd.DataFrame(rows)
    out = out.sort_values(["passes", "md_n20"], ascending=[False, False]).reset_index(drop=True)
    out["rank"] = np.where(out["passes"], np.arange(1, len(out) + 1), np.nan)
    return out


def sweep(
    config: dict, settings: list[dict], model: str, n_robots, runs: int, seed: int, jobs: int
) -> pd.DataFrame:
    """Every (setting, N, trajectory) cell, ``jobs`` processes at a time (largest N first)."""
    tasks = [
        (model, gains, n, traj, runs, seed, config)
        for n in sorted(n_robots, reverse=True)
        for gains in settings
        for traj in TRAJECTORIES
    ]
    if jobs == 1:
        rows = [run_setting(t) for t in tasks]
    else:
        with ProcessPoolExecutor(jobs) as pool:
            rows = list(pool.map(run_setting, tasks))
    return pd.DataFrame(rows).sort_values([*GAINS, "traj", "n"]).reset_index(drop=True)


def main(argv: list[str] | None = None) -> int:
    import yaml

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default="config/config.yaml")
    p.add_argument("--out", default="results/gain_sweep.parquet")
    p.add_argument("--model", default="mma", help="mma (the sweep) or submicro (--confirm)")
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--n", type=int, nargs="+", default=list(N_ROBOTS))
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--min-one-group", type=float, default=0.95, help="fraction of the runs")
    p.add_argument("--max-centroid-error", type=float, default=0.3)
    for gain in GAINS:
        p.add_argument(f"--{gain.replace('_', '-')}", type=float, nargs="+", default=None)
    a = p.parse_args(argv)
    with open(a.config) as fh:
        config = yaml.safe_load(fh)
    grid = {g: getattr(a, g) or GRID[g] for g in GAINS}
    settings = [dict(zip(GAINS, v, strict=True)) for v in itertools.product(*grid.values())]
    print(f"{len(settings)} settings x {len(a.n)} N x 2 trajectories, {a.runs} runs, {a.model}")
    table = sweep(config, settings, a.model, a.n, a.runs, config["seed"], a.jobs)
    verdict = judge(table, a.min_one_group, a.max_centroid_error)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    table.to_parquet(out)
    verdict.to_parquet(out.with_suffix(".verdict.parquet"))
    with pd.option_context("display.width", 200, "display.max_rows", 200):
        print(verdict.to_string(float_format=lambda v: f"{v:.3g}"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
