"""Shared helpers of the calibration side studies (Table 1, Table 2, Section 3.2).

Every interval of ``benchmarks/ablations`` is a percentile interval of scipy.stats.bootstrap over
runs, with a stated number of resamples and a seeded ``numpy.random.default_rng``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from scipy.stats import bootstrap

from flockpipe.calibration.motor import calibrated_scenario
from flockpipe.io import read_metadata, read_table, traj_array
from flockpipe.models import absolute
from flockpipe.scenario import MAIN_CASE, Scenario

CONFIG = Path("config/config.yaml")
PAPER_TRAJ = MAIN_CASE.traj  # the trajectory of Tables 1 and 2


def merged(base: dict, overlay: dict) -> dict:
    """``base`` with ``overlay``'s keys replaced, recursively (as snakemake's --configfile)."""
    out = dict(base)
    for key, value in overlay.items():
        both = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = merged(out[key], value) if both else value
    return out


def run_scenario(results: Path, overlays=(), traj: str = PAPER_TRAJ) -> Scenario:
    """The scenario of the run in ``results``: config/config.yaml, then each of ``overlays``
    (the run's --configfile, e.g. config/test.yaml), with the run's motor table (uM-A's
    coefficient and aggregated sensor sigmas, Section 3.2) applied when ``mma.calibrate``."""
    cfg = yaml.safe_load(CONFIG.read_text())
    for path in overlays:
        cfg = merged(cfg, yaml.safe_load(Path(path).read_text()))
    scen = Scenario.from_config(cfg, traj=traj)
    if not cfg["mma"]["calibrate"]:
        return scen
    return calibrated_scenario(scen, results / "calibration" / "motor.parquet", "ablation")


def recorded_poses(results: Path, model: str, n: int, traj: str = PAPER_TRAJ) -> np.ndarray:
    """Poses (R, S+1, N, 3) of the run's ``model`` trajectories at N = n."""
    path = results / "sim" / model / traj / f"N{n}.traj.parquet"
    return traj_array(read_table(path, "traj"))


def recorded_seed(results: Path, model: str, n: int, traj: str = PAPER_TRAJ) -> int:
    """The seed the run's ``model`` trajectories at N = n were made with (their metadata)."""
    return int(read_metadata(results / "sim" / model / traj / f"N{n}.traj.parquet")["seed"])


def rerun_mma(scenario: Scenario, n: int, runs: int, seed: int) -> np.ndarray:
    """uM-A with kinematics (the model of Table 1) at N = n: poses (R, S+1, N, 3), run r from
    the placement and on the noise stream of the pipeline's run r."""
    setup = absolute.setup(scenario, n, kinematics=True, record_traj=True)
    return absolute.run(setup, runs, seed).poses


def interval(data: tuple, statistic, n_resamples: int, seed: int, paired: bool = True):
    """(low, high) arrays: 95 % percentile bootstrap interval of ``statistic`` over the first
    axis of every array of ``data`` (runs), resampled together when ``paired``."""
    res = bootstrap(
        data,
        statistic,
        n_resamples=int(n_resamples),
        vectorized=False,
        paired=paired,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return np.asarray(res.confidence_interval.low), np.asarray(res.confidence_interval.high)


def with_interval(value: float, low: float, high: float, digits: int = 3) -> str:
    """``value [low, high]`` with ``digits`` significant digits."""
    return f"{value:.{digits}g} [{low:.{digits}g}, {high:.{digits}g}]"
