"""Every figure function renders from a small synthetic artifact set, and the image is not blank."""

import matplotlib.image as mpimg
import numpy as np
import pytest
from PIL import Image
from synthetic_runs import per_run_table

from flockpipe.analysis import stats
from flockpipe.analysis.figures import common, flock, hierarchy, mmc

MODELS = ["submicro", "submicro-kin", "mma", "mma-nokin", "mmr-gmm", "mmc-recorded", "meanfield"]


@pytest.fixture(scope="module")
def per_run():
    shifts = {m: 0.01 * i for i, m in enumerate(MODELS)}
    return per_run_table(shifts, ns=(4, 10, 20), sens_n=20, sens_ks=(3, 5, 10, 19), n_runs=4)


@pytest.fixture(scope="module")
def run0():
    """One short run of 12 robots, shape (steps + 1, N, 3)."""
    rng = np.random.default_rng(1)
    traj = np.zeros((41, 12, 3))
    traj[0, :, :2] = rng.uniform(-1.5, 1.5, (12, 2))
    traj[0, :, 2] = rng.uniform(-np.pi, np.pi, 12)
    traj[1:] = rng.normal(0, 0.02, (40, 12, 3))
    return np.cumsum(traj, axis=0)


REFERENCE = np.stack(
    [2 * np.sin(np.linspace(0, 2 * np.pi, 100)), np.sin(np.linspace(0, 4 * np.pi, 100))], axis=1
)


def assert_not_blank(path):
    img = mpimg.imread(path)[..., :3]
    assert img.shape[0] > 100 and img.shape[1] > 100
    non_white = (img < 0.95).any(axis=-1).mean()
    assert non_white > 0.02, f"{path} is (nearly) blank"
    assert img.std() > 0.05


def render(fig, tmp_path, name):
    paths = common.save(fig, tmp_path / name)
    assert [p.suffix for p in paths] == [".png", ".svg"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert_not_blank(paths[0])


def test_select_runs(per_run):
    sub = common.select_runs(per_run, "eight", k=None, n=20)
    assert set(sub["n"]) == {20} and set(sub["k"]) == {3, 5, 10, 19}
    assert set(common.select_runs(per_run, "eight", k=3)["k"]) == {3}


@pytest.mark.parametrize("metric", ["mc", "md"])
def test_models_figure_versus_n(per_run, tmp_path, metric):
    fig = common.figure_models(common.select_runs(per_run), metric, MODELS, title="Figure 14")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    if metric == "mc":  # uM-C and the mean field have no M_c and are left out
        assert "µM-C (recorded)" not in labels and "mean field" not in labels
    assert "µM-A" in labels
    render(fig, tmp_path, f"fig14{metric}")


def test_models_figure_versus_k(per_run, tmp_path):
    data = common.select_runs(per_run, k=None, n=20)
    fig = common.figure_models(data, "md", MODELS, x="k")
    ax = fig.axes[0]
    assert list(ax.get_xticks()) == [3, 5, 10, 19]
    assert ax.get_xlabel().startswith("neighbours k")
    render(fig, tmp_path, "fig15")


def test_figure_potential(tmp_path):
    fig = flock.figure_potential(0.6, 0.15, 0.14)
    assert len(fig.axes) == 2
    render(fig, tmp_path, "fig1")


def test_snapshot_figure(run0, tmp_path):
    fig = flock.figure_snapshot(run0, REFERENCE, 0.0704, step=40, title="snapshot")
    ax = fig.axes[0]
    assert ax.get_aspect() == 1.0 and ax.get_xlabel() == "x [m]"
    render(fig, tmp_path, "fig3")


def test_save_animation_writes_a_small_gif(run0, tmp_path):
    path = flock.save_animation(run0, REFERENCE, 0.0704, tmp_path / "anim.gif", dt=0.05, frames=5)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames == 5
        frame = np.asarray(im.convert("RGB"), dtype=float) / 255
    assert frame.std() > 0.05
    assert path.stat().st_size < 500_000
    assert not list(tmp_path.glob(".*.tmp.gif"))


def test_figure_kinematics(per_run, tmp_path):
    data = common.select_runs(per_run)
    fig = flock.figure_kinematics(data, stats.kinematics_test(per_run))
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert sum(t.startswith("p=") for t in texts) == 3  # one p-value per N
    render(fig, tmp_path, "fig5")


def test_figure_zones(tmp_path):
    fig = mmc.figure_zones(0.6, 0.15, 1.5, 0.14, V=0.3, T=0.05)
    ax = fig.axes[0]
    assert ax.get_xlim()[1] == pytest.approx(1.5 * 1.05)
    assert "3.0 cm" in fig.axes[1].get_title(loc="left")  # 2 V T = 2 * 0.3 * 0.05 m
    render(fig, tmp_path, "fig6")


def test_cohesion_figure_plots_the_fraction_of_one_group_runs(tmp_path):
    """One panel per trajectory, one line per model at one_group / runs (and a dotted one at the
    first step)."""
    import pandas as pd

    table = pd.DataFrame(
        [
            (model, traj, n, 20, 20, one, 1.0, 2, 0.0)
            for model, traj in [("mma", "eight"), ("mma", "static"), ("submicro", "eight")]
            for n, one in [(4, 20), (40, 10), (100, 5)]
        ],
        columns=list(stats.COHESION_COLUMNS),
    )
    fig = flock.figure_cohesion(table)
    assert [ax.get_title() for ax in fig.axes] == ["eight", "static"]
    solid = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "-"]
    assert len(solid) == 2
    np.testing.assert_allclose(solid[0].get_ydata(), [1.0, 0.5, 0.25])
    render(fig, tmp_path, "cohesion")


def test_design_response_figure_draws_each_parameter_and_model(tmp_path):
    """One row per parameter, three panels (M_c, M_d, cohesion); uM-R has no cohesion line."""
    import pandas as pd

    from flockpipe.design.study import RESPONSE_COLUMNS

    rows = []
    for param, values in [("controller.k_u", [0.4, 0.6, 0.8]), ("controller.k_nav", [0.05, 0.1])]:
        for model in ["submicro", "mma", "mmr-gmm"]:
            if model == "mmr-gmm" and param == "controller.k_nav":
                continue
            for v in values:
                one = np.nan if model == "mmr-gmm" else 1.0 - v / 2
                rows.append(
                    (model, param, v, f"{param}={v}", 4, -0.1, 0.01, v, 0.02, one * 4, one)
                    + (1.0, 0.2, 1.0)
                )
    table = pd.DataFrame(rows, columns=list(RESPONSE_COLUMNS))
    fig = hierarchy.figure_design_response(table, ["submicro", "mma", "mmr-gmm"], {}, 0.95)
    assert len(fig.axes) == 6
    assert [ax.get_xlabel() for ax in fig.axes[::3]] == ["controller.k_u", "controller.k_nav"]
    md_lines = [ln for ln in fig.axes[1].get_lines() if ln.get_marker() == "o"]
    assert len(md_lines) == 3
    np.testing.assert_allclose(md_lines[1].get_ydata(), [0.4, 0.6, 0.8])
    cohesion = [ln for ln in fig.axes[2].get_lines() if ln.get_marker() == "o"]
    assert len(cohesion) == 2  # sub-uM and uM-A
    np.testing.assert_allclose(cohesion[0].get_ydata(), [0.8, 0.7, 0.6])
    render(fig, tmp_path, "design")
