"""The split-time table (flockpipe.analysis.split_time) on hand-built per-run summaries."""

import numpy as np
import pandas as pd
import pytest

from flockpipe.analysis.split_time import (
    SPLIT_TIME_COLUMNS,
    differing,
    mean_interval,
    split_markdown,
    split_table,
)
from flockpipe.io import read_table, write_table


def _runs(model, n, split_fraction, mc, md, mc_one, md_one, traj="eight", k=3):
    """Per-run summary rows of one model and N (one row per run, one k)."""
    size = len(split_fraction)
    return pd.DataFrame(
        {
            "model": model,
            "traj": traj,
            "n": n,
            "run": np.arange(size),
            "k": k,
            "mc": mc,
            "md": md,
            "split_fraction": split_fraction,
            "mc_one_group": mc_one,
            "md_one_group": md_one,
        }
    )


MC = np.array([0.10, 0.12, 0.08, 0.11, 0.09, 0.10])
MD = np.array([0.50, 0.55, 0.45, 0.52, 0.48, 0.50])
# the runs of a flock split a quarter of the time, whose one-group steps are 0.02 m more cohesive
# in M_c in every run; and of one never split, whose one-group means are its all-step means
SPLIT = _runs("mma", 100, [0.20, 0.30, 0.25, 0.22, 0.28, 0.25], MC, MD, MC - 0.02, MD)
WHOLE = _runs("mma", 4, np.zeros(6), MC, MD, MC, MD)


def test_mean_fraction_of_split_steps_and_its_interval():
    """The mean over runs of split_fraction, inside its bootstrap interval, which lies within
    the runs' range and brackets neither 0 for the split flock nor anything but 0 for the whole."""
    table = split_table(pd.concat([SPLIT, WHOLE]), "eight", 3)
    assert table["n"].tolist() == [4, 100]  # sorted by model and N
    whole, split = table.iloc[0], table.iloc[1]
    assert split["split_fraction_mean"] == pytest.approx(0.25)
    assert 0.20 <= split["split_fraction_low"] < 0.25 < split["split_fraction_high"] <= 0.30
    assert (whole["split_fraction_mean"], whole["split_fraction_low"]) == (0.0, 0.0)
    assert whole["split_fraction_high"] == 0.0
    assert split["runs"] == whole["runs"] == 6
    assert list(table.columns) == list(SPLIT_TIME_COLUMNS)


def test_one_group_means_against_all_step_means():
    """The all-step and one-group means over runs and their paired difference: -0.02 m in M_c
    where every run's one-group steps are more cohesive (interval excludes 0), 0 in M_d."""
    row = split_table(SPLIT, "eight", 3).iloc[0]
    assert row["mc_all"] == pytest.approx(MC.mean())
    assert row["mc_one_group"] == pytest.approx(MC.mean() - 0.02)
    assert row["mc_diff"] == pytest.approx(-0.02)
    assert row["mc_diff_high"] < 0
    assert row["md_diff"] == pytest.approx(0.0)
    assert row["md_diff_low"] <= 0 <= row["md_diff_high"]


def test_a_difference_on_either_side_of_its_interval():
    """Per-run differences of +-0.01 around a mean of 0.001 leave 0 inside the interval; the same
    spread around 0.03 does not: only the second is reported as differing, and by the section."""
    noise = np.array([0.01, -0.01, 0.01, -0.01, 0.01, -0.01])
    inside = _runs("mma", 20, np.full(6, 0.3), MC, MD, MC + 0.001 + noise, MD)
    outside = _runs("submicro", 20, np.full(6, 0.3), MC, MD, MC + 0.03 + noise, MD)
    table = split_table(pd.concat([inside, outside]), "eight", 3)
    assert table["mc_diff_low"].iloc[0] < 0 < table["mc_diff_high"].iloc[0]
    assert table["mc_diff_low"].iloc[1] > 0
    assert differing(table) == [("submicro", 20, "mc")]
    text = split_markdown(table)
    assert text.startswith("## Split time")
    assert "beyond their 95 % interval in 1 of the 4" in text and "submicro N = 20 mc" in text
    largest = table.iloc[1][["mc_diff", "mc_diff_low", "mc_diff_high"]]
    assert "the largest difference, mc of submicro at N = 20, is " in text
    assert f"is {largest.iloc[0]:.3g} [{largest.iloc[1]:.3g}, {largest.iloc[2]:.3g}])" in text
    assert "| mma | 20 | 6 | 0.3 [0.3, 0.3] | 6 |" in text
    none = split_markdown(split_table(inside, "eight", 3))
    assert "In none of the 2 model, N and metric cells" in none


def test_runs_without_a_one_group_step():
    """A run never one group after k_start (NaN one-group means) is left out of the one-group
    mean and of the paired difference; with a single run left the interval is undefined, with
    none the means are NaN too, and the section says so of no cell."""
    one = MC.copy()
    one[[0, 1]] = np.nan
    md_one = MD + 0.1
    md_one[[0, 1]] = np.nan
    some = split_table(_runs("mma", 100, np.full(6, 0.9), MC, MD, one, md_one), "eight", 3)
    assert some["runs_one_group"].iloc[0] == 4
    assert some["mc_one_group"].iloc[0] == pytest.approx(MC[2:].mean())
    assert some["mc_diff"].iloc[0] == 0.0
    assert some["md_all"].iloc[0] == pytest.approx(MD.mean())  # every run
    assert some["md_one_group"].iloc[0] == pytest.approx(MD[2:].mean() + 0.1)
    assert some["md_diff"].iloc[0] == pytest.approx(0.1)
    nan = np.full(6, np.nan)
    lone = nan.copy()
    lone[3] = 0.2
    table = split_table(
        pd.concat(
            [
                _runs("mma", 40, np.ones(6), MC, MD, lone, lone),
                _runs("mma", 100, np.ones(6), MC, MD, nan, nan),
            ]
        ),
        "eight",
        3,
    )
    lone_row, never = table.iloc[0], table.iloc[1]
    assert lone_row["runs_one_group"] == 1
    assert lone_row["mc_diff"] == pytest.approx(0.2 - MC[3])
    assert np.isnan(lone_row["mc_diff_low"]) and np.isnan(lone_row["mc_diff_high"])
    assert never["runs_one_group"] == 0
    assert never[["mc_one_group", "md_one_group", "mc_diff", "md_diff"]].isna().all()
    assert never["mc_all"] == pytest.approx(MC.mean())
    assert differing(table) == []
    assert "no difference has an interval" in split_markdown(table)


def test_the_trajectory_and_k_select_the_rows():
    other = _runs("mma", 100, np.ones(6), MC + 1, MD, MC, MD, traj="static")
    other_k = _runs("mma", 100, np.ones(6), MC + 1, MD, MC, MD, k=5)
    table = split_table(pd.concat([SPLIT, other, other_k]), "eight", 3)
    assert len(table) == 1 and table["mc_all"].iloc[0] == pytest.approx(MC.mean())
    assert (table["traj"].iloc[0], table["k"].iloc[0]) == ("eight", 3)


def test_the_summaries_of_a_model_without_group_counts_are_refused():
    with pytest.raises(KeyError, match="split_fraction"):
        split_table(SPLIT.drop(columns="split_fraction"), "eight", 3)


def test_seeded_intervals_repeat_and_the_seed_and_stream_matter():
    x = np.random.default_rng(0).normal(size=30)
    assert mean_interval(x, seed=1) == mean_interval(x, seed=1)
    assert mean_interval(x, seed=1) != mean_interval(x, seed=2)
    assert mean_interval(x, 1, ("mma", 20, "mc")) != mean_interval(x, 1, ("mma", 20, "md"))
    assert all(np.isnan(mean_interval([0.5], seed=1)))


def test_the_table_is_reproducible_and_follows_the_seed():
    noisy = SPLIT.assign(mc_one_group=SPLIT["mc"] - np.linspace(0.01, 0.03, len(SPLIT)))
    first, again = split_table(noisy, "eight", 3, 5), split_table(noisy, "eight", 3, 5)
    pd.testing.assert_frame_equal(first, again)
    other = split_table(noisy, "eight", 3, 6)
    assert other["mc_diff_low"].iloc[0] != first["mc_diff_low"].iloc[0]
    assert other["mc_diff"].iloc[0] == first["mc_diff"].iloc[0]


def test_the_table_round_trips_its_schema(tmp_path):
    table = split_table(pd.concat([SPLIT, WHOLE]), "eight", 3)
    path = write_table(table, tmp_path / "split_time.parquet", "split_time", traj="eight", k=3)
    pd.testing.assert_frame_equal(read_table(path, "split_time"), table)


def test_the_section_names_the_largest_difference():
    """Of two differing cells (-0.02 m at N = 100, +0.03 m at N = 20) the sentence quotes the
    larger in size."""
    noise = np.array([0.01, -0.01, 0.01, -0.01, 0.01, -0.01])
    larger = _runs("mma", 20, np.full(6, 0.3), MC, MD, MC + 0.03 + noise, MD)
    text = split_markdown(split_table(pd.concat([SPLIT, larger]), "eight", 3))
    assert "in 2 of the 4" in text
    assert "the largest difference, mc of mma at N = 20, is 0.03 [" in text
