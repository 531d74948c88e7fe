"""The averaged neighbourhood of uM-R: body-frame PDFs, GMM fits, N_ngb and the lattice d(N)."""

from __future__ import annotations

import math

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
    from flockpipe import plots

    pdf = neighbour_pdf(_two_robot_poses(), 1, R_W, 0.1)
    pdf.insert(0, "traj", "eight")
    pdf.insert(1, "n", 3)
    gmm = pd.DataFrame(
        {"traj": "eight", "n": 3, "n_ngb": 2, "n_components": 2, "component": [0, 1],
         "weight": [0.5, 0.5], "mean_x": [1.0, 0.0], "mean_y": [0.0, 1.0], "cov_xx": 0.01,
         "cov_xy": [0.0, 0.002], "cov_yy": 0.02, "silhouette": 0.8, "selected": True}
    )  # fmt: skip
    fig9 = plots.figure_neighbour_pdf(pdf, "eight", 3, R_W, title="Figure 9B")
    fig10 = plots.figure_gmm(gmm, pdf, "eight", 3, R_W)
    assert "N = 3" in fig9.axes[0].get_title() and "K = 2" in fig10.axes[0].get_title()
    with pytest.raises(ValueError, match="no PDF"):
        plots.figure_neighbour_pdf(pdf, "static", 3, R_W)
