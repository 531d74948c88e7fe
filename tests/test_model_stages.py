"""Every model is a ``setup`` and a ``run``: simulate is exactly the two, one setup serves any
number of run sets unchanged, and Table 3 times the run alone."""

import time

import numpy as np
import pandas as pd
import pytest

from flockpipe.analysis.speedups import time_one_run
from flockpipe.models.base import Runs, result
from flockpipe.models.loader import model_function, model_stages
from flockpipe.registry import MODELS, SPATIAL
from flockpipe.scenario import Scenario
from flockpipe.warm import WARM_OPTIONS

SCEN = Scenario().with_(n_steps=12)
N, RUNS, SEED = 4, 2, 11  # N = 4: the stand-in GMM of warm has three components


def same_metadata(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for key in a:
        if isinstance(a[key], np.ndarray):
            np.testing.assert_array_equal(a[key], b[key])
        else:
            assert a[key] == b[key], key


@pytest.mark.parametrize("name", sorted(MODELS))
def test_simulate_is_the_run_of_its_setup(name):
    """simulate == result(run(setup)), in data and metadata; two run sets of one setup are the
    same (a run changes nothing the setup holds) and the seed and run count are the run's."""
    options = dict(WARM_OPTIONS.get(name, {}), record_traj=name in SPATIAL)
    direct = model_function(name)(SCEN, N, RUNS, SEED, **options)
    setup, run = model_stages(name)
    prepared = setup(SCEN, N, **options)
    first, second = run(prepared, RUNS, SEED), run(prepared, RUNS, SEED)
    assert isinstance(first, Runs)
    staged = result(first)
    pd.testing.assert_frame_equal(staged.metrics, direct.metrics)
    same_metadata(staged.metadata, direct.metadata)
    if name in SPATIAL:
        assert first.poses.shape == (RUNS, SCEN.n_steps + 1, N, 3)
        pd.testing.assert_frame_equal(staged.traj, direct.traj)
    else:
        assert first.poses is None and direct.traj is None
    np.testing.assert_array_equal(second.md, first.md)
    assert first.metadata["seed"] == SEED and prepared.metadata["seed"] is None
    other = run(prepared, 1, SEED + 1)
    assert other.metadata["seed"] == SEED + 1
    if name != "meanfield":  # the mean field is deterministic: one run, whatever the seed
        assert other.metadata["runs"] == 1 and other.md.shape[0] == 1
        assert not np.array_equal(other.md[0], first.md[0])


@pytest.mark.parametrize("name", ["mma", "mmc-recorded", "meanfield", "mmr-gmm"])
def test_a_results_metadata_is_its_own(name):
    """Editing one result's metadata (its parameters, its probabilities) reaches neither the
    setup nor the next run set of it."""
    setup, run = model_stages(name)
    prepared = setup(SCEN, N, **WARM_OPTIONS.get(name, {}))
    meta = result(run(prepared, 1, SEED)).metadata
    meta["params"]["robot.axle_length"] = -1.0
    if "p" in meta:
        meta["p"][0] = -1.0
    assert prepared.metadata["params"]["robot.axle_length"] == SCEN.robot.axle_length
    again = result(run(prepared, 1, SEED)).metadata
    assert again["params"]["robot.axle_length"] == SCEN.robot.axle_length
    assert "p" not in again or again["p"][0] == WARM_OPTIONS[name]["p"][0]


def test_time_one_run_times_the_run_not_the_setup():
    """A setup of 0.2 s and a run of nothing: the time reported is the run's; the setup is made
    twice (warm-up scenario, timed scenario) however often the run is repeated."""
    calls = []

    def setup(scenario, n_robots, **options):
        calls.append((scenario.n_steps, n_robots, options))
        time.sleep(0.2)
        return scenario

    def run(prepared, n_runs, seed):
        assert n_runs == 1

    warm, walls, cpus = time_one_run((setup, run), SCEN, 7, 0, repeat=5, record_traj=False)
    assert len(walls) == len(cpus) == 5
    assert max(walls) < 0.05 and max(cpus) < 0.05
    assert warm >= 0.2
    assert calls == [(5, 7, {"record_traj": False}), (SCEN.n_steps, 7, {"record_traj": False})]
