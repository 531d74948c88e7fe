"""uM-R: neighbour placement (GMM and lattice), the central-robot kernel and simulate()."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.inputs import model_inputs, solved_spacing
from flockpipe.io import write_table
from flockpipe.metrics import central_metrics
from flockpipe.models import relative
from flockpipe.rng import kernel_states
from flockpipe.scenario import Scenario

DIAMETER = 0.14
SHORT = Scenario().with_(n_steps=200, k_start=50)


def _pairwise_min(points: np.ndarray) -> float:
    """Smallest distance between any two of the points and the central robot at the origin."""
    allp = np.vstack([np.zeros((1, 2)), points])
    d = np.hypot(*(allp[:, None, :] - allp[None, :, :]).transpose(2, 0, 1))
    return d[np.triu_indices(len(allp), 1)].min()


def _gmm_table(n: int, means: np.ndarray, weights: np.ndarray, sd: float) -> pd.DataFrame:
    k = len(means)
    return pd.DataFrame(
        {
            "traj": "eight",
            "n": n,
            "n_ngb": min(n - 1, 23),
            "n_components": k,
            "component": np.arange(k),
            "weight": weights,
            "mean_x": means[:, 0],
            "mean_y": means[:, 1],
            "cov_xx": sd**2,
            "cov_xy": 0.0,
            "cov_yy": sd**2,
            "silhouette": 0.5,
            "selected": True,
        }
    )


def test_gmm_draws_have_n_ngb_members_at_distinct_places():
    rng = np.random.default_rng(0)
    angles = np.linspace(0, 2 * math.pi, 8, endpoint=False)
    means = 0.6 * np.c_[np.cos(angles), np.sin(angles)]
    chols = np.broadcast_to(0.15 * np.eye(2), (8, 2, 2))
    for _ in range(50):
        pts = relative.draw_gmm_neighbours(rng, np.full(8, 1 / 8), means, chols, 5, DIAMETER)
        assert pts.shape == (5, 2)
        assert _pairwise_min(pts) >= DIAMETER


def test_gmm_components_are_drawn_without_replacement_by_weight():
    rng = np.random.default_rng(1)
    means = np.array([[0.6, 0.0], [-0.6, 0.0], [0.0, 0.6], [0.0, -0.6]])
    chols = np.broadcast_to(1e-3 * np.eye(2), (4, 2, 2))  # sd 1 mm
    weights = np.array([0.5, 0.5 - 2e-12, 1e-12, 1e-12])
    for _ in range(20):
        pts = relative.draw_gmm_neighbours(rng, weights, means, chols, 2, DIAMETER)
        # the two heavy components, each once, never a negligible one
        np.testing.assert_allclose(sorted(pts[:, 0]), [-0.6, 0.6], atol=0.01)
    pts = relative.draw_gmm_neighbours(rng, weights, means, chols, 4, DIAMETER)
    np.testing.assert_allclose(np.sort(np.hypot(*pts.T)), 0.6, atol=0.01)
    with pytest.raises(ValueError, match="cannot place"):
        relative.draw_gmm_neighbours(rng, weights, means, chols, 5, DIAMETER)


def test_lattice_sites_are_the_nearest_shells():
    rng = np.random.default_rng(2)
    sites = relative.lattice_sites(0.5, 18, rng)
    r = np.sort(np.hypot(*sites.T))
    np.testing.assert_allclose(r[:6], 0.5)
    np.testing.assert_allclose(r[6:12], 0.5 * math.sqrt(3))
    np.testing.assert_allclose(r[12:], 1.0)
    three = relative.lattice_sites(0.5, 3, rng)
    np.testing.assert_allclose(np.hypot(*three.T), 0.5)
    assert _pairwise_min(three) == pytest.approx(0.5)


def test_lattice_draws_have_n_ngb_members_at_distinct_places():
    rng = np.random.default_rng(3)
    for _ in range(30):
        pts = relative.draw_lattice_neighbours(rng, 0.46, 42, 0.2, DIAMETER)
        assert pts.shape == (42, 2)
        assert _pairwise_min(pts) >= DIAMETER


@pytest.mark.parametrize("n_sites", [6, 18])
def test_central_robot_on_an_ideal_lattice_of_spacing_d_barely_moves(n_sites):
    nbrs = relative.lattice_sites(SHORT.controller.D, n_sites, np.random.default_rng(4))[None]
    states = kernel_states(0, "test", n_runs=1)
    _, _, quiet = relative.run_arrays(
        SHORT.with_(range_noise=0.0, bearing_noise=0.0), nbrs, states, record_traj=True
    )
    assert np.abs(quiet[0, :, 0, :2]).max() < 1e-9
    mc, md, noisy = relative.run_arrays(SHORT, nbrs, states, record_traj=True)
    assert np.hypot(noisy[0, :, 0, 0], noisy[0, :, 0, 1]).max() < 0.06
    assert np.abs(mc).max() < 0.03 and md.min() == 1.0


def test_first_step_metric_is_eq_14_of_the_placed_neighbours():
    nbrs = relative.draw_lattice_neighbours(np.random.default_rng(5), 0.55, 9, 0.2, DIAMETER)
    mc, md, _ = relative.run_arrays(SHORT, nbrs[None], kernel_states(0, "t", n_runs=1), ks=[3, 5])
    mc0, md0 = central_metrics(nbrs, [3, 5], SHORT.controller.D, SHORT.eps)
    np.testing.assert_allclose(mc[0, 0], mc0)
    np.testing.assert_allclose(md[0, 0], md0)


def test_simulate_lattice_is_seeded_and_shaped():
    spacing = solved_spacing(SHORT, 10)
    a = relative.simulate(
        SHORT, 10, 3, 7, neighbourhood="lattice", spacing=spacing, record_traj=True
    )
    b = relative.simulate(SHORT, 10, 3, 7, neighbourhood="lattice", spacing=spacing)
    assert a.metadata["model"] == "mmr-lattice" and a.metadata["n_ngb"] == 9
    assert len(a.metrics) == 3 * (SHORT.n_steps + 1)
    pd.testing.assert_frame_equal(a.metrics, b.metrics)
    assert b.traj is None
    assert set(a.traj["robot"]) == {0} and len(a.traj) == 3 * (SHORT.n_steps + 1)
    first = a.metrics[a.metrics["step"] == 0]
    assert first["mc"].nunique() == 3  # every run has its own neighbourhood
    lat = pd.DataFrame({"n": [10], "n_ngb": [9], "d": [a.metadata["d"]], "residual": [0.0]})
    from_table = model_inputs(SHORT, 10, lattice=lat)
    assert from_table == {"spacing": (a.metadata["d"], 9)}
    c = relative.simulate(SHORT, 10, 3, 7, neighbourhood="lattice", **from_table)
    pd.testing.assert_frame_equal(a.metrics, c.metrics)
    with pytest.raises(ValueError, match=r"^mmr-lattice needs its spacing=\(d, N_ngb\)"):
        relative.simulate(SHORT, 10, 1, 7, neighbourhood="lattice")


def test_simulate_gmm_from_a_parquet_table(tmp_path):
    angles = np.linspace(0, 2 * math.pi, 4, endpoint=False)
    means = 0.6 * np.c_[np.cos(angles), np.sin(angles)]
    tab = _gmm_table(4, means, np.full(4, 0.25), 0.05)
    path = write_table(tab, tmp_path / "gmm.parquet", "gmm")
    numbers = model_inputs(SHORT, 4, gmm=str(path))
    np.testing.assert_array_equal(numbers["mixture"][1], means)
    res = relative.simulate(SHORT, 4, 4, 1, neighbourhood="gmm", **numbers)
    assert res.metadata["n_ngb"] == 3 and res.metadata["n_components"] == 4
    assert np.isfinite(res.metrics["mc"]).all()
    # three neighbours near 0.6 m: the k = 3 metric starts close to zero error
    start = res.metrics[res.metrics["step"] == 0]
    assert start["mc"].abs().max() < 0.2
    with pytest.raises(ValueError, match=r"^mmr-gmm needs its mixture=\(weights, means, cov"):
        relative.simulate(SHORT, 4, 1, 1, neighbourhood="gmm")
    with pytest.raises(ValueError, match="1 <= k <= N - 1"):
        relative.simulate(
            SHORT, 4, 1, 1, neighbourhood="gmm", **model_inputs(SHORT, 4, gmm=tab), ks=[5]
        )
