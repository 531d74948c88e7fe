"""The averaged neighbourhood of uM-R: body-frame PDFs, GMM fits, N_ngb and the lattice d(N)."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.neighbourhood import (
    edge_spacing,
    fit_gmm,
    gmm_components,
    lattice_spacing,
    lattice_table,
    neighbour_offsets,
    neighbour_pdf,
)
from flockpipe.geometry import n_neighbours, n_neighbours_max
from flockpipe.io import read_table, write_table

D, R_W = 0.6, 1.5


def test_n_ngb_max_is_23_for_the_paper_values():
    assert n_neighbours_max(D, R_W) == 23


@pytest.mark.parametrize("n", [2, 3, 4, 10, 20, 24])
def test_n_ngb_is_n_minus_1_for_small_flocks(n):
    assert n_neighbours(n, D, R_W) == n - 1


def test_n_ngb_saturates_for_large_flocks():
    assert n_neighbours(40, D, R_W) == 23
    assert n_neighbours(100, D, R_W) == 23


def test_edge_spacing_hand_values():
    # eq. 21: d^7 = 2 D^7 pi / N_ngb, so N_ngb = 2 pi gives d = D
    assert edge_spacing(2 * math.pi, D) == pytest.approx(D)
    assert edge_spacing(3, D) == pytest.approx(D * (2 * math.pi / 3) ** (1 / 7))


@pytest.mark.parametrize("n", [4, 10, 20, 40, 100])
def test_lattice_spacing_is_a_fixed_point_of_eqs_18_and_21(n):
    d, n_ngb, residual = lattice_spacing(n, D, R_W, 0.5)
    assert n_ngb == n_neighbours(n, d, R_W)
    assert d == pytest.approx(edge_spacing(n_ngb, D), abs=1e-8)
    assert abs(residual) < 1e-8


def test_lattice_table_small_n_and_monotone_spacing():
    tab = lattice_table([4, 10, 20, 40, 100], D, R_W, 0.5)
    assert list(tab.columns) == ["n", "n_ngb", "d", "residual"]
    assert tab.loc[tab["n"] == 4, "n_ngb"].item() == 3
    assert tab.loc[tab["n"] == 4, "d"].item() == pytest.approx(D * (2 * math.pi / 3) ** (1 / 7))
    assert np.all(np.diff(tab["d"]) < 0)  # more neighbours pull the edge robots closer


def _two_robot_poses():
    """Robot 0 at the origin heading +x, robot 1 at (1, 0) heading +y, robot 2 far away."""
    poses = np.zeros((1, 3, 3, 3))
    poses[:, :, 1] = [1.0, 0.0, math.pi / 2]
    poses[:, :, 2] = [10.0, 0.0, 0.0]
    return poses


def test_offsets_are_in_the_body_frame_and_within_range():
    pts = neighbour_offsets(_two_robot_poses(), 1, R_W, 100, np.random.default_rng(0))
    # steps 1 and 2 kept; robot 0 sees robot 1 ahead, robot 1 sees robot 0 on its left
    expected = np.array([[1.0, 0.0], [0.0, 1.0]] * 2)
    np.testing.assert_allclose(pts, expected, atol=1e-12)


def test_offsets_subsample_is_without_replacement_and_seeded():
    rng = np.random.default_rng(1)
    poses = rng.uniform(-1, 1, size=(2, 5, 6, 3))
    full = neighbour_offsets(poses, 0, R_W, 10**6, np.random.default_rng(0))
    sub_a = neighbour_offsets(poses, 0, R_W, 20, np.random.default_rng(5))
    sub_b = neighbour_offsets(poses, 0, R_W, 20, np.random.default_rng(5))
    np.testing.assert_array_equal(sub_a, sub_b)
    assert sub_a.shape == (20, 2)
    rows = {tuple(p) for p in full}
    assert all(tuple(p) in rows for p in sub_a)
    assert len({tuple(p) for p in sub_a}) == 20


def test_pdf_integrates_to_one_and_bins_the_offsets():
    pdf = neighbour_pdf(_two_robot_poses(), 1, R_W, 0.1)
    assert (pdf["density"].sum() * 0.1**2) == pytest.approx(1.0)
    assert pdf["count"].sum() == 4
    hit = pdf[pdf["count"] > 0]
    np.testing.assert_allclose(
        sorted(zip(hit["x"], hit["y"], strict=True)), [(0.05, 1.05), (1.05, 0.05)], atol=1e-9
    )


def test_gmm_recovers_three_known_gaussians(tmp_path):
    rng = np.random.default_rng(3)
    means = np.array([[0.6, 0.0], [-0.3, 0.5], [-0.3, -0.5]])
    sizes = [600, 300, 600]
    pts = np.vstack(
        [m + 0.06 * rng.standard_normal((s, 2)) for m, s in zip(means, sizes, strict=True)]
    )
    tab = fit_gmm(pts, 2, 4, n_init=2, max_iter=100, silhouette_sample=600, seed=0)
    assert sorted(tab["n_components"].unique()) == [2, 3, 4]
    assert tab.loc[tab["selected"], "n_components"].unique().tolist() == [3]
    tab["traj"] = "eight"
    tab["n"] = 4
    tab["n_ngb"] = 3
    path = write_table(tab, tmp_path / "gmm.parquet", "gmm")
    w, mu, cov = gmm_components(read_table(path, "gmm"), 4, "eight")
    order = [int(np.argmin(np.sum((mu - m) ** 2, axis=1))) for m in means]
    assert sorted(order) == [0, 1, 2]
    np.testing.assert_allclose(mu[order], means, atol=0.02)
    np.testing.assert_allclose(w[order], np.array(sizes) / sum(sizes), atol=0.02)
    np.testing.assert_allclose(cov[order][:, 0, 0], 0.06**2, rtol=0.2)
    with pytest.raises(ValueError, match="no selected mixture"):
        gmm_components(tab, 10, "eight")


def test_figures_9_and_10_draw_from_the_tables():
    from flockpipe.analysis.figures import mmr

    pdf = neighbour_pdf(_two_robot_poses(), 1, R_W, 0.1)
    pdf.insert(0, "traj", "eight")
    pdf.insert(1, "n", 3)
    gmm = pd.DataFrame(
        {"traj": "eight", "n": 3, "n_ngb": 2, "n_components": 2, "component": [0, 1],
         "weight": [0.5, 0.5], "mean_x": [1.0, 0.0], "mean_y": [0.0, 1.0], "cov_xx": 0.01,
         "cov_xy": [0.0, 0.002], "cov_yy": 0.02, "silhouette": 0.8, "selected": True}
    )  # fmt: skip
    fig9 = mmr.figure_neighbour_pdf(pdf, "eight", 3, R_W, title="Figure 9B")
    fig10 = mmr.figure_gmm(gmm, pdf, "eight", 3, R_W)
    assert "N = 3" in fig9.axes[0].get_title() and "K = 2" in fig10.axes[0].get_title()
    with pytest.raises(ValueError, match="no PDF"):
        mmr.figure_neighbour_pdf(pdf, "static", 3, R_W)


# --- poses, offsets and the PDF: shapes, ranges, bins ------------------------------------------


def _line_poses(n_steps=5):
    """One run of four robots heading +x: at the origin, at (1, 0), at (0, 1.5) (exactly R_w) and
    at (0, -1.55) (just beyond R_w); robot 1 at (1, 0) and robot 2 at (0, 1.5) are 1.80 m
    apart, robot 1 and robot 3 1.85 m."""
    poses = np.zeros((1, n_steps, 4, 3))
    poses[:, :, 1, 0] = 1.0
    poses[:, :, 2, 1] = 1.5
    poses[:, :, 3, 1] = -1.55
    return poses


# visit order of one step: robot i (ascending) sees robot j (ascending) within R_w
LINE_STEP = [[1.0, 0.0], [0.0, 1.5], [-1.0, 0.0], [0.0, -1.5]]


@pytest.mark.parametrize("shape", [(3, 3, 3), (1, 5, 4, 2), (1, 5, 4, 4), (1, 1, 5, 4, 3)])
def test_poses_must_be_runs_steps_robots_xytheta(shape):
    """Both functions refuse poses that are not (runs, steps + 1, N, 3), naming the shape."""
    msg = f"poses must have shape (runs, steps + 1, N, 3), got {shape}"
    for call in (
        lambda p: neighbour_pdf(p, 0, R_W, 0.1),
        lambda p: neighbour_offsets(p, 0, R_W, 10, np.random.default_rng(0)),
    ):
        with pytest.raises(ValueError, match=f"^{re.escape(msg)}$"):
            call(np.zeros(shape))


def test_offsets_pool_is_every_neighbour_within_r_w_in_visit_order():
    """A subsample as large as the pool is the whole pool, each offset once, in scan order
    (runs, steps >= k_start, robot i, neighbour j); R_w = 1.5 is inclusive, 1.55 is out."""
    poses = _line_poses()
    pts = neighbour_offsets(poses, 2, R_W, 10**6, np.random.default_rng(0))
    np.testing.assert_allclose(pts, LINE_STEP * 3, atol=1e-12)  # steps 2, 3, 4
    same = neighbour_offsets(poses, 2, R_W, 12, np.random.default_rng(1))
    np.testing.assert_allclose(same, LINE_STEP * 3, atol=1e-12)


def test_offsets_of_float32_poses_are_computed_in_float64():
    """Trajectory tables hold float32 poses; offsets are those of the same values in float64."""
    rng = np.random.default_rng(2)
    poses = rng.uniform(-1, 1, size=(1, 4, 5, 3)).astype(np.float32)
    got = neighbour_offsets(poses, 0, R_W, 10**6, np.random.default_rng(0))
    want = neighbour_offsets(poses.astype(np.float64), 0, R_W, 10**6, np.random.default_rng(0))
    np.testing.assert_array_equal(got, want)


def test_pdf_bins_centres_and_density_by_hand():
    """Bin width 0.4 over [-1.5, 1.5]: ceil(7.5) = 8 bins from x0 = -1.6, centres -1.4 .. 1.4;
    x is the body-frame forward axis, y the left axis (indexing ij); density = count /
    (total bin_width^2); count is an integer column."""
    pdf = neighbour_pdf(_line_poses(), 3, R_W, 0.4)  # steps 3, 4: 8 offsets
    assert pdf.columns.tolist() == ["x", "y", "count", "density"]
    assert len(pdf) == 64 and pdf["count"].dtype == np.int64
    centres = -1.4 + 0.4 * np.arange(8)
    np.testing.assert_allclose(np.sort(pdf["x"].unique()), centres, atol=1e-12)
    np.testing.assert_allclose(pdf["x"].iloc[:9], [-1.4] * 8 + [-1.0], atol=1e-12)
    np.testing.assert_allclose(pdf["y"].iloc[:9], [*centres, -1.4], atol=1e-12)
    hit = pdf[pdf["count"] > 0]
    # (1, 0) -> bin (6, 4) at (1.0, 0.2); (0, 1.5) -> (4, 7) at (0.2, 1.4); (-1, 0) -> (1, 4) at
    # (-1.0, 0.2); (0, -1.5) -> (4, 0) at (0.2, -1.4): two offsets in each
    np.testing.assert_allclose(
        hit[["x", "y"]].to_numpy(), [[-1.0, 0.2], [0.2, -1.4], [0.2, 1.4], [1.0, 0.2]], atol=1e-12
    )
    assert hit["count"].tolist() == [2, 2, 2, 2]
    np.testing.assert_allclose(hit["density"], 2 / (8 * 0.16))
    assert pdf["density"].sum() * 0.16 == pytest.approx(1.0)


def test_pdf_of_an_empty_pool_is_zero():
    """No neighbour within R_w at all: every count and density is 0, not NaN."""
    poses = np.zeros((1, 2, 2, 3))
    poses[:, :, 1, 0] = 5.0
    pdf = neighbour_pdf(poses, 0, R_W, 0.5)
    assert (pdf["count"] == 0).all() and (pdf["density"] == 0.0).all()


# --- fit_gmm: the configuration of scikit-learn, the table, the selection --------------------


class _SpyMixture:
    """Stands in for sklearn's GaussianMixture: records its arguments and what it is fitted to;
    K = 1 predicts one label, K >= 2 alternating labels 0, 1; weights, means and covariances are
    distinct numbers per K and component."""

    calls: list = []

    def __init__(self, **kwargs):
        self.kwargs = kwargs
        k = kwargs["n_components"]
        _SpyMixture.calls.append(self)
        self.weights_ = np.arange(1, k + 1) / (k * (k + 1) / 2)
        self.means_ = np.stack([10.0 * k + np.arange(k), -10.0 * k - np.arange(k)], axis=1)
        c = 0.01 * (k + np.arange(k))
        self.covariances_ = np.stack(
            [np.stack([c, c / 2], axis=-1), np.stack([c / 2, 3 * c], axis=-1)], axis=1
        )

    def fit(self, points):
        self.fitted = points
        return self

    def predict(self, points):
        self.predicted = points
        k = self.kwargs["n_components"]
        return np.zeros(len(points), int) if k == 1 else np.arange(len(points)) % 2


@pytest.fixture
def spy_sklearn(monkeypatch):
    """fit_gmm with the spy mixture; the silhouette score of K is 0.1 K (recorded)."""
    import sklearn.metrics
    import sklearn.mixture

    _SpyMixture.calls = []
    scored = []

    def score(points, labels):
        scored.append((points, labels))
        return 0.1 * len(scored) + 0.1  # K = 2, 3, ...: 0.2, 0.3, ...

    monkeypatch.setattr(sklearn.mixture, "GaussianMixture", _SpyMixture)
    monkeypatch.setattr(sklearn.metrics, "silhouette_score", score)
    return _SpyMixture.calls, scored


def test_fit_gmm_defaults_configure_scikit_learn(spy_sklearn):
    """Defaults: 4 k-means initialisations of at most 100 EM iterations, full covariances,
    silhouette on 5000 of the points, seed 0 (each K seeded from one generator, after the
    silhouette sample is drawn without replacement)."""
    calls, scored = spy_sklearn
    points = np.random.default_rng(0).uniform(-1, 1, size=(5003, 2))
    fit_gmm(points, 1, 3)
    rng = np.random.default_rng(0)
    idx = rng.choice(5003, size=5000, replace=False)
    seeds = [int(rng.integers(2**31 - 1)) for _ in range(3)]
    assert [c.kwargs for c in calls] == [
        {
            "n_components": k,
            "covariance_type": "full",
            "init_params": "kmeans",
            "n_init": 4,
            "max_iter": 100,
            "random_state": s,
        }
        for k, s in zip([1, 2, 3], seeds, strict=True)
    ]
    for c in calls:
        assert c.fitted.dtype == np.float64
        np.testing.assert_array_equal(c.fitted, points)
        np.testing.assert_array_equal(c.predicted, points[idx])
    assert len(scored) == 2  # K = 1 has a single label: no silhouette score
    for pts, labels in scored:  # the sample and the mixture's hard labels of it
        np.testing.assert_array_equal(pts, points[idx])
        np.testing.assert_array_equal(labels, np.arange(5000) % 2)


def test_fit_gmm_passes_its_arguments(spy_sklearn):
    """n_init, max_iter, silhouette_sample and seed given explicitly; a silhouette sample
    larger than the points takes every point once."""
    calls, scored = spy_sklearn
    points = [[0, 0], [1, 0], [0, 1], [1, 1], [2, 2]]  # integers: fitted as floats
    fit_gmm(points, 2, 2, n_init=3, max_iter=7, silhouette_sample=50, seed=9)
    rng = np.random.default_rng(9)
    idx = rng.choice(5, size=5, replace=False)
    (call,) = calls
    assert call.kwargs["n_init"] == 3 and call.kwargs["max_iter"] == 7
    assert call.kwargs["random_state"] == int(rng.integers(2**31 - 1))
    assert call.fitted.dtype == np.float64
    np.testing.assert_array_equal(call.predicted, np.asarray(points, float)[idx])
    assert sorted(map(tuple, scored[0][0])) == sorted(map(tuple, np.asarray(points, float)))


def test_fit_gmm_table_and_selection(spy_sklearn):
    """One row per (K, component) with the mixture's weights, means and covariances (xx, xy,
    yy), the K's silhouette (-1 for a single label) and the best K selected."""
    points = np.random.default_rng(0).uniform(-1, 1, size=(40, 2))
    tab = fit_gmm(points, 1, 3)
    assert tab.columns.tolist() == [
        "n_components", "component", "weight", "mean_x", "mean_y",
        "cov_xx", "cov_xy", "cov_yy", "silhouette", "selected",
    ]  # fmt: skip
    assert tab.index.tolist() == list(range(6))
    assert tab["n_components"].tolist() == [1, 2, 2, 3, 3, 3]
    assert tab["component"].tolist() == [0, 0, 1, 0, 1, 2]
    np.testing.assert_allclose(tab["weight"], [1, 1 / 3, 2 / 3, 1 / 6, 2 / 6, 3 / 6])
    np.testing.assert_allclose(tab["mean_x"], [10, 20, 21, 30, 31, 32])
    np.testing.assert_allclose(tab["mean_y"], [-10, -20, -21, -30, -31, -32])
    c = 0.01 * np.array([1, 2, 3, 3, 4, 5])
    np.testing.assert_allclose(tab["cov_xx"], c)
    np.testing.assert_allclose(tab["cov_xy"], c / 2)
    np.testing.assert_allclose(tab["cov_yy"], 3 * c)
    np.testing.assert_allclose(tab["silhouette"], [-1.0, 0.2, 0.2, 0.3, 0.3, 0.3])
    assert tab["selected"].tolist() == [False, False, False, True, True, True]


@pytest.mark.parametrize("k_min, k_max", [(1, 1), (3, 3)])
def test_fit_gmm_single_k(spy_sklearn, k_min, k_max):
    """k_min = k_max fits one mixture, which is selected (k_min = 1 is allowed)."""
    calls, _ = spy_sklearn
    tab = fit_gmm(np.random.default_rng(0).uniform(size=(10, 2)), k_min, k_max)
    assert [c.kwargs["n_components"] for c in calls] == [k_min]
    assert tab["selected"].all()


@pytest.mark.parametrize(
    "n_points, k_min, k_max, msg",
    [
        (10, 0, 2, "need 1 <= k_min <= k_max, got 0, 2"),
        (10, 3, 2, "need 1 <= k_min <= k_max, got 3, 2"),
        (3, 1, 3, "3 points cannot be fitted with up to 3 components"),
        (2, 1, 5, "2 points cannot be fitted with up to 5 components"),
    ],
)
def test_fit_gmm_refuses(spy_sklearn, n_points, k_min, k_max, msg):
    with pytest.raises(ValueError, match=f"^{re.escape(msg)}$"):
        fit_gmm(np.zeros((n_points, 2)), k_min, k_max)


def test_fit_gmm_two_components_on_three_points(spy_sklearn):
    """More points than the largest K (here 3 > 2) is enough, whatever the dimension."""
    tab = fit_gmm(np.zeros((3, 2)), 2, 2)
    assert tab["n_components"].tolist() == [2, 2]


# --- gmm_components -----------------------------------------------------------------------------


def _gmm_table():
    """Selected K = 2 of (N = 4, eight), stored out of component order, weights not normalised;
    decoys: unselected rows, another N, another trajectory. Weights and means are integers
    (as in a hand-written table)."""
    base = {"n_ngb": 3, "silhouette": 0.5}
    rows = [
        dict(traj="eight", n=4, n_components=2, component=1, weight=3, mean_x=1, mean_y=2,
             cov_xx=0.1, cov_xy=0.02, cov_yy=0.3, selected=True),
        dict(traj="eight", n=4, n_components=2, component=0, weight=1, mean_x=-1, mean_y=-2,
             cov_xx=0.4, cov_xy=-0.05, cov_yy=0.6, selected=True),
        dict(traj="eight", n=4, n_components=1, component=0, weight=1, mean_x=9, mean_y=9,
             cov_xx=9.0, cov_xy=0.0, cov_yy=9.0, selected=False),
        dict(traj="eight", n=5, n_components=1, component=0, weight=1, mean_x=8, mean_y=8,
             cov_xx=8.0, cov_xy=0.0, cov_yy=8.0, selected=True),
        dict(traj="static", n=4, n_components=1, component=0, weight=1, mean_x=7, mean_y=7,
             cov_xx=7.0, cov_xy=0.0, cov_yy=7.0, selected=True),
    ]  # fmt: skip
    return pd.DataFrame([{**base, **r} for r in rows])


def test_gmm_components_of_the_selected_mixture():
    """Weights normalised to 1, means and symmetric 2 x 2 covariances, in component order, of
    the selected mixture of the N and trajectory asked for only; float arrays even from integer
    weights and means."""
    w, mu, cov = gmm_components(_gmm_table(), 4, "eight")
    assert w.dtype == np.float64 and mu.dtype == np.float64
    np.testing.assert_array_equal(w, [0.25, 0.75])
    np.testing.assert_array_equal(mu, [[-1.0, -2.0], [1.0, 2.0]])
    np.testing.assert_array_equal(cov, [[[0.4, -0.05], [-0.05, 0.6]], [[0.1, 0.02], [0.02, 0.3]]])


def test_gmm_components_message():
    with pytest.raises(
        ValueError, match=r"^the GMM table has no selected mixture for N = 6, traj 'eight'$"
    ):
        gmm_components(_gmm_table(), 6, "eight")


# --- the lattice: optimiser settings and the table --------------------------------------------


def test_lattice_spacing_runs_without_optimiser_warnings():
    """Nelder-Mead is given only options it knows (SciPy warns about unknown ones)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d, n_ngb, residual = lattice_spacing(10, D, R_W, 0.5)
    assert n_ngb == 9 and abs(residual) < 1e-8


def test_lattice_table_rows_by_hand():
    """One row per N, in the order given, n as int: N = 4 has 3 neighbours and
    d = D (2 pi / 3)^(1/7) (eq. 21)."""
    tab = lattice_table(np.array([10, 4]), D, R_W, 0.5)
    assert tab["n"].tolist() == [10, 4] and tab["n_ngb"].tolist() == [9, 3]
    d4 = D * (2 * math.pi / 3) ** (1 / 7)
    assert tab["d"].iloc[1] == pytest.approx(d4, abs=1e-9)
    assert tab["d"].iloc[0] == pytest.approx(D * (2 * math.pi / 9) ** (1 / 7), abs=1e-9)


def test_lattice_spacing_without_a_fixed_point_ends_on_the_jump():
    """D = 1.2 m, R_w = 1 m, N = 10: N_ngb(d) drops from 6 to 3 as d passes R_w, and
    d - d_21(N_ngb(d)) stays negative across the jump, so there is no fixed point. The
    minimiser of the squared residual is the end d = R_w of the N_ngb = 6 plateau; the f tolerance
    1e-14 (with |residual| ~ 0.2) holds the simplex until it is ~1e-13 wide there."""
    d, n_ngb, residual = lattice_spacing(10, 1.2, 1.0, 0.9)
    assert n_ngb == 6
    assert d == pytest.approx(1.0, abs=1e-12)
    assert residual == pytest.approx(1.0 - 1.2 * (2 * math.pi / 6) ** (1 / 7), abs=1e-12)


def test_lattice_spacing_never_evaluates_a_spacing_without_neighbours():
    """Beyond 2 R_w / sqrt(3) a lattice robot has no neighbour and eq. 21 is undefined: a start
    there is refused by name, and a search from any start with neighbours stays where there are
    (it once divided by N_ngb = 0 when Nelder-Mead stepped out)."""
    with pytest.raises(ValueError, match=r"the start d0 = 3\.5 m leaves no neighbour within R_w"):
        lattice_spacing(10, 0.6, 1.5, 3.5)
    with pytest.raises(ValueError, match="eq. 21 needs at least one neighbour, got N_ngb = 0"):
        edge_spacing(0, 0.6)
    for d0 in np.linspace(0.05, 1.7, 12):
        d, n_ngb, _ = lattice_spacing(10, 0.6, 1.5, float(d0))
        assert d > 0 and n_ngb >= 1
