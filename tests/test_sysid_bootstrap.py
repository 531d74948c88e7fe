"""Bootstrap intervals of Table 2 (Gamma refitted on perturbation runs resampled per N)."""

import numpy as np
import pytest

from flockpipe.calibration.sysid import GAMMA_NAMES, Response, candidate_md, fit_gamma
from flockpipe.calibration.sysid_bootstrap import gamma_bootstrap
from flockpipe.models.canonical import simulate
from flockpipe.scenario import Scenario

SCEN = Scenario()
TRUE = np.array([0.8, 0.3, 0.1, 0.5])
V = 0.2
STEPS = 300
NS = (4, 10, 20, 40)
RUNS = 6
RESAMPLES = 20


@pytest.fixture(scope="module")
def noisy():
    """Six runs per N of the stochastic uM-C at TRUE, 40 chains to a run: M_d curves that
    scatter about the candidate model's, as perturbation runs do; speeds all V."""
    scen = SCEN.with_(n_steps=STEPS)
    out = []
    for n in NS:
        chains = max(1, 40 // n)
        res = simulate(
            scen, n, RUNS * chains, 7, source="geometric", gamma=list(TRUE), speed=V, ks=[3]
        )
        md = res.metrics.sort_values(["run", "step"])["md"].to_numpy()
        md = md.reshape(RUNS, chains, STEPS + 1).mean(axis=1)
        out.append(Response(n, md))
    return out, [np.full(RUNS, V) for _ in NS]


def identical_runs():
    """RUNS identical copies of the candidate curve at TRUE per N: no scatter over runs."""
    return [
        Response(n, np.repeat(candidate_md(TRUE, V, SCEN, n, STEPS, 3)[None, :], RUNS, axis=0))
        for n in NS
    ]


def interval(responses, speeds, seed=3, n_resamples=RESAMPLES):
    return gamma_bootstrap(
        responses, speeds, SCEN, 3, [0.5] * 4, n_resamples=n_resamples, seed=seed
    ).set_index("gamma")


def test_estimate_is_table_2_and_the_interval_holds_it(noisy):
    responses, speeds = noisy
    out = interval(responses, speeds)
    fit = fit_gamma(responses, V, SCEN, 3, [0.5] * 4)
    assert out.index.tolist() == list(GAMMA_NAMES)
    np.testing.assert_allclose(out["estimate"], fit[list(GAMMA_NAMES)].to_numpy()[0])
    assert np.all(out["low"] <= out["high"])
    assert np.all(out["high"] - out["low"] > 1e-3)  # runs that scatter give a real interval
    # the runs were made at TRUE: the intervals, widened by the bootstrap's own sampling, hold it
    width = out["high"] - out["low"]
    assert np.all(np.abs(TRUE - out["estimate"].to_numpy()) < 2 * width.to_numpy() + 0.05)
    assert set(out["n_resamples"]) == {RESAMPLES} and set(out["seed"]) == {3}


def test_runs_without_scatter_give_a_point_interval():
    out = interval(identical_runs(), [np.full(RUNS, V) for _ in NS])
    np.testing.assert_allclose(out["low"], out["estimate"], atol=1e-12)
    np.testing.assert_allclose(out["high"], out["estimate"], atol=1e-12)


def test_v_is_recomputed_from_the_resampled_runs():
    """Identical M_d curves but speeds that differ between runs: each resample has its own V of
    eq. 8, so its own Gamma; an interval of zero width would mean V was held fixed."""
    speeds = [np.linspace(0.1, 0.3, RUNS) for _ in NS]
    out = interval(identical_runs(), speeds)
    assert np.any(out["high"] - out["low"] > 1e-3)


def test_seeded(noisy):
    responses, speeds = noisy
    a, b, c = (interval(responses, speeds, seed, n_resamples=8) for seed in (5, 5, 6))
    np.testing.assert_array_equal(a[["low", "high"]], b[["low", "high"]])
    assert not np.array_equal(a[["low", "high"]].to_numpy(), c[["low", "high"]].to_numpy())


def test_refuses_speeds_that_do_not_match_the_runs(noisy):
    responses, speeds = noisy
    with pytest.raises(ValueError, match="one speed array per response"):
        gamma_bootstrap(responses, speeds[:-1], SCEN, 3, [0.5] * 4)
    with pytest.raises(ValueError, match="N = 4"):
        gamma_bootstrap(responses, [np.ones(RUNS + 1), *speeds[1:]], SCEN, 3, [0.5] * 4)
