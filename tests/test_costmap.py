"""The cost-accuracy map: the Pareto front on a hand-computed case, the points' errors taken as
the model-errors table takes them, the anchors, the figure and the summary section."""

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import per_run_table
from test_summary import every_model_inputs

from flockpipe.analysis import costmap, stats
from flockpipe.analysis.figures import common, hierarchy
from flockpipe.analysis.summary import document

# Hand-computed: (speed-up, error) and whether each is on the front.
HAND = [
    ((10.0, 0.0), True),  # the most accurate
    ((100.0, 0.05), True),
    ((50.0, 0.10), False),  # B is faster and more accurate
    ((1000.0, 0.20), True),  # the fastest
    ((1000.0, 0.30), False),  # as fast as D, less accurate
    ((np.nan, 0.01), False),  # no speed-up measured
    ((100.0, 0.05), True),  # equal to B: neither dominates
    ((20.0, 0.05), False),  # as accurate as B, slower
    ((5.0, np.nan), False),  # no error
]


def test_pareto_front_of_a_hand_computed_case():
    speed, error = zip(*(p for p, _ in HAND), strict=True)
    got = costmap.pareto_front(speed, error)
    assert got.dtype == bool
    assert got.tolist() == [on for _, on in HAND]


def test_pareto_front_keeps_a_single_point_and_refuses_unequal_lengths():
    assert costmap.pareto_front([3.0], [0.5]).tolist() == [True]
    assert costmap.pareto_front([], []).tolist() == []
    with pytest.raises(ValueError, match="differ in shape"):
        costmap.pareto_front([1.0, 2.0], [0.1])


SHIFTS = {
    "submicro": 0.0,
    "submicro-kin": 0.005,
    "mma": 0.02,
    "mma-nokin": 0.03,
    "mmr-gmm": 0.05,
    "mmr-lattice": 0.08,
    "mmc-recorded": -0.01,
    "mmc-geometric": 0.06,
    "meanfield": 0.015,
}
SPEED = {  # at N = 4; halved at N = 10
    "submicro": 20.0,
    "submicro-kin": 25.0,
    "mma": 200.0,
    "mma-nokin": 250.0,
    "mmr-gmm": 2000.0,
    "mmr-lattice": 1500.0,
    "mmc-recorded": 1e5,
    "mmc-geometric": 2e5,
}  # no speed-up for the mean field


@pytest.fixture(scope="module")
def runs():
    table = per_run_table(SHIFTS, ns=(4, 10), ks=(3, 5), n_runs=8)
    other = per_run_table(SHIFTS, ns=(4, 10), ks=(3,), n_runs=8, seed=1, traj="static")
    return pd.concat([table, other], ignore_index=True)


@pytest.fixture(scope="module")
def points(runs):
    speedups = pd.DataFrame(
        [(m, n, s / (1 if n == 4 else 2)) for m, s in SPEED.items() for n in (4, 10)],
        columns=["model", "n", "speedup"],
    )
    return costmap.cost_accuracy_points(runs, speedups, traj="eight", k=3)


def test_points_against_the_ground_truth_and_through_uma(points):
    pairs = set(zip(points["model"], points["reference"], strict=True))
    every = {(m, "submicro") for m in SHIFTS}
    calibrated_on_mma = {"mmr-gmm", "mmr-lattice", "mmc-recorded", "mmc-geometric", "meanfield"}
    assert pairs == every | {(m, "mma") for m in calibrated_on_mma | {"mma"}}
    assert list(points.columns) == list(costmap.COST_ACCURACY_COLUMNS)
    # uM-C and the mean field have no M_c; everything else has both metrics at both N
    assert not ((points["metric"] == "mc") & points["model"].str.startswith(("mmc", "mean"))).any()
    assert len(points) == 2 * (2 * len(SHIFTS) - 3) + 2 * (2 * 6 - 3)


def test_errors_are_the_model_errors_tables(runs, points):
    """The same function, inputs and selection as stats/model_errors.parquet: the rows through
    uM-A are its rows at the trajectory and k of the map."""
    errors = stats.model_errors(runs)
    errors = errors[(errors["traj"] == "eight") & (errors["k"] == 3)]
    keys = ["model", "reference", "n", "metric"]
    merged = points.merge(errors[[*keys, "abs_error"]], on=keys, how="inner")
    assert len(merged) == len(errors)  # every row of model_errors at this trajectory and k
    assert (merged["error"] == merged["abs_error"]).all()
    # against sub-uM, uM-C (recorded) is |mean - sub-uM mean|: shift 0.01, not its 0.03 to uM-A
    row = points.query("model == 'mmc-recorded' and reference == 'submicro' and n == 4")
    assert row["error"].item() == pytest.approx(0.01, abs=0.01)
    through = points.query("model == 'mmc-recorded' and reference == 'mma' and n == 4")
    assert through["error"].item() == pytest.approx(0.03, abs=0.01)


def test_each_reference_is_its_own_anchor_at_zero_error_on_the_front(points):
    anchors = points[points["model"] == points["reference"]]
    assert set(anchors["model"]) == {"submicro", "mma"}
    assert (anchors["error"] == 0).all()
    assert anchors["on_front"].all()


def test_front_is_taken_per_n_metric_and_reference(points):
    for (n, metric, ref), group in points.groupby(["n", "metric", "reference"]):
        expected = costmap.pareto_front(group["speedup"], group["error"])
        assert group["on_front"].tolist() == expected.tolist(), (n, metric, ref)
    # the mean field has no speed-up: never on the front; uM-C (geometric), the fastest, always
    assert not points.loc[points["model"] == "meanfield", "on_front"].any()
    assert points.loc[points["model"] == "mmc-geometric", "on_front"].all()
    assert points["speedup"].isna().sum() == (points["model"] == "meanfield").sum()


def test_figure_has_a_log_x_panel_per_metric_reference_and_n(points):
    fig = hierarchy.figure_cost_accuracy(points)
    axes = fig.axes
    assert len(axes) == 4 * 2  # (M_c, M_d) x (sub-uM, uM-A), N = 4 and 10
    assert all(ax.get_xscale() == "log" for ax in axes)
    assert [ax.get_title() for ax in axes[:2]] == ["N = 4", "N = 10"]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[-1] == "Pareto front" and "µM-C (recorded)" in labels
    assert "mean field" not in labels  # no speed-up, not placed
    styles = {tuple(sorted(common.model_style(m).items())) for m in SHIFTS}
    assert len(styles) == len(SHIFTS)  # one marker and colour per model


def test_summary_section_states_the_trade_off_with_the_front(points):
    text = costmap.summary_section(points, traj="eight", k=3)
    assert text.startswith("## Cost-accuracy map (Section 6)")
    assert "µM-C is the fastest" in text  # the paper's words
    assert "µM-A runs 10x faster than sub-µM over N = 4, 10" in text
    assert "the fastest is µM-C (recorded) at 2 of 2 N" in text
    front = costmap.front_table(points)
    assert len(front) == 2 * 2 * 2  # metric x reference x N
    first = front.iloc[0]
    assert (first["metric"], first["against"], first["N"]) == ("M_c", "sub-µM", 4)
    assert first["front: model (speed-up, error)"].startswith("sub-µM (x20, 0)")


def test_no_points_without_runs():
    empty = pd.DataFrame(columns=["model", "traj", "n", "run", "k", "mc", "md"])
    speed = pd.DataFrame(columns=["model", "n", "speedup"])
    points = costmap.cost_accuracy_points(empty, speed, traj="eight", k=3)
    assert points.empty and list(points.columns) == list(costmap.COST_ACCURACY_COLUMNS)
    assert "_not available_" in costmap.summary_section(points, "eight", 3)


def test_summary_prints_the_section_after_table3_and_only_when_given(points):
    section = costmap.summary_section(points, traj="eight", k=3)
    text = document.build_summary(every_model_inputs(cost_accuracy=section))
    assert (
        text.index("## Table 3") < text.index("## Cost-accuracy map") < text.index("## Section 6")
    )
    assert "## Cost-accuracy map" not in document.build_summary(every_model_inputs())
