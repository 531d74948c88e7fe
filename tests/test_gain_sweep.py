"""The controller-gain sweep (flockpipe.gain_sweep): its measures on hand-made poses and the
order of its criteria (docs/scenario.md, Controller)."""

import numpy as np
import pandas as pd
import pytest

from flockpipe.gain_sweep import GAINS, centroid_error, groups_at, judge


def test_centroid_error_is_the_mean_distance_of_the_centroid_from_the_reference():
    # two robots symmetric about (1, 0) at every step; reference at the origin: error 1 m,
    # except the dropped first step (error 5 m)
    poses = np.zeros((1, 4, 2, 3))
    poses[0, :, 0, :2] = [1.0, 1.0]
    poses[0, :, 1, :2] = [1.0, -1.0]
    poses[0, 0, :, 0] = 5.0
    assert centroid_error(poses, np.zeros((4, 2)), k_start=1) == pytest.approx([1.0])
    assert centroid_error(poses, np.zeros((4, 2)), k_start=0) == pytest.approx([2.0])


def test_groups_at_links_robots_within_the_range():
    poses = np.zeros((2, 1, 3, 3))
    poses[0, 0, :, 0] = [0.0, 1.5, 3.0]  # a chain at exactly the range: one group
    poses[1, 0, :, 0] = [0.0, 1.6, 3.2]  # links just too long: three groups
    assert groups_at(poses, -1, 1.5).tolist() == [1, 3]


def _cells(k_nav, one_group, error, md20, runs=20):
    return [
        {**dict.fromkeys(GAINS, 1.0), "k_nav": k_nav, "traj": traj, "n": n, "runs": runs,
         "groups_mean": 1.0, "one_group_runs": one_group if n == 100 else runs,
         "centroid_error": error if traj == "eight" else np.nan,
         "md": md20 if n == 20 else 0.5}
        for traj in ("static", "eight") for n in (20, 100)
    ]  # fmt: skip


def test_judge_applies_cohesion_then_tracking_then_the_least_compression():
    table = pd.DataFrame(
        _cells(0.0, 18, 0.1, 0.9)  # 18 of 20 at N = 100: not cohesive, whatever its M_d
        + _cells(0.1, 19, 0.31, 0.8)  # cohesive, tracks 1 cm too far
        + _cells(0.2, 19, 0.3, 0.6)  # passes
        + _cells(0.4, 20, 0.05, 0.7)  # passes, less compressed: chosen
    )
    verdict = judge(table).set_index("k_nav")
    assert verdict.loc[0.0, ["cohesive", "passes"]].tolist() == [False, False]
    assert verdict.loc[0.0, "worst_n"] == 100 and verdict.loc[0.0, "min_one_group_runs"] == 18
    assert verdict.loc[0.1, ["cohesive", "tracks", "passes"]].tolist() == [True, False, False]
    assert verdict.loc[0.2, "passes"] and verdict.loc[0.4, "passes"]
    assert verdict.loc[0.4, "rank"] == 1 and verdict.loc[0.2, "rank"] == 2
    assert verdict.loc[[0.0, 0.1], "rank"].isna().all()
    assert verdict.loc[0.4, "md_n20"] == pytest.approx(0.7)
