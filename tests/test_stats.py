"""Mann-Whitney tests, model errors and speed-ups on synthetic samples with known answers."""

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import per_run_table

from flockpipe import stats
from flockpipe.speedups import paper_speedup, speedup, speedup_table, time_one_run


def test_identical_samples_give_a_large_p():
    x = np.random.default_rng(1).normal(size=20)
    u, p = stats.mann_whitney(x, x.copy())
    assert p > 0.9
    assert u == pytest.approx(200.0)  # n_a n_b / 2: no shift at all


def test_clearly_shifted_samples_give_a_small_p():
    rng = np.random.default_rng(2)
    a, b = rng.normal(0, 1, 20), rng.normal(5, 1, 20)
    u, p = stats.mann_whitney(a, b)
    assert p < 1e-6
    assert u == 0.0  # every value of a below every value of b


def test_hand_computed_u_and_exact_p():
    # a = {1, 2}, b = {3, 4}: U_a = 0, exact two-sided p = 2 / C(4, 2) = 1/3
    u, p = stats.mann_whitney([1.0, 2.0], [3.0, 4.0])
    assert u == 0.0
    assert p == pytest.approx(1 / 3)


def test_constant_equal_samples_and_empty_samples():
    assert stats.mann_whitney([0.5] * 5, [0.5] * 5) == (12.5, 1.0)
    u, p = stats.mann_whitney([], [1.0, 2.0])
    assert np.isnan(u) and np.isnan(p)
    assert stats.mann_whitney([np.nan, 1.0, 2.0], [1.0, 2.0])[1] == pytest.approx(1.0)


def test_compare_reports_the_known_error_and_significance():
    per_run = per_run_table({"mma": 0.0, "submicro": 0.05, "mma-nokin": 0.0}, seed=3)
    out = stats.compare(per_run, "mma", "submicro")
    assert set(out["metric"]) == {"mc", "md"} and set(out["n"]) == {4, 10}
    assert out["error"].to_numpy() == pytest.approx(-0.05, abs=0.01)
    assert (out["abs_error"] == out["error"].abs()).all()
    assert (out["p"] < 1e-4).all()
    assert (out["n_model"] == 20).all() and (out["n_ref"] == 20).all()
    same = stats.compare(per_run, "mma-nokin", "mma")
    assert (same["p"] > 0.001).all()
    assert same["error"].abs().max() < 0.01


def test_metric_a_model_does_not_produce_is_skipped():
    per_run = per_run_table({"mma": 0.0, "mmc-recorded": 0.0})  # uM-C has no M_c (NaN)
    out = stats.compare(per_run, "mmc-recorded", "mma")
    assert set(out["metric"]) == {"md"}


def test_model_errors_pairs_each_present_model_with_its_present_reference():
    per_run = per_run_table({"mma": 0.0, "mma-nokin": 0.01, "mmr-gmm": 0.02})
    out = stats.model_errors(per_run)
    # sub-uM is absent: uM-A and uM-A (no kin) have no reference; uM-R is compared with uM-A
    assert set(zip(out["model"], out["reference"], strict=True)) == {("mmr-gmm", "mma")}
    empty = stats.model_errors(per_run[per_run["model"] == "mma"])
    assert empty.empty and list(empty.columns) == list(stats.COMPARISON_COLUMNS)


def test_kinematics_test_and_sensitivity_select_their_rows():
    per_run = per_run_table(
        {"mma": 0.0, "mma-nokin": 0.03, "submicro": 0.0}, ns=(4, 20), ks=(3, 5, 19)
    )
    static = per_run.assign(traj="static", mc=per_run["mc"] + 1)
    both = pd.concat([per_run, static], ignore_index=True)
    kin = stats.kinematics_test(both, traj="eight", k=3)
    assert set(kin["n"]) == {4, 20} and set(kin["k"]) == {3} and set(kin["traj"]) == {"eight"}
    assert (kin["model"] == "mma-nokin").all() and (kin["reference"] == "mma").all()
    assert kin["error"].to_numpy() == pytest.approx(0.03, abs=0.01)
    errors = stats.model_errors(both)
    sens = stats.sensitivity(errors, 20, [3, 5, 19])
    assert set(sens["n"]) == {20} and set(sens["k"]) == {3, 5, 19}
    assert set(sens["traj"]) == {"eight"}


def test_speedup_is_simulated_over_wall_time():
    assert speedup(1.2, 2400, 0.05) == pytest.approx(100.0)
    assert speedup(0.0, 2400, 0.05) == float("inf")
    assert paper_speedup("mma", 20) == 26
    assert np.isnan(paper_speedup("meanfield", 20))


class FakeScenario:
    def __init__(self, n_steps=2400):
        self.n_steps = n_steps

    def with_(self, n_steps):
        return FakeScenario(n_steps)


def test_time_one_run_warms_up_then_repeats_until_min_time():
    calls = []

    def sim(scen, n, runs, seed, **opts):
        calls.append((scen.n_steps, seed, opts))

    warm, best, cpu = time_one_run(sim, FakeScenario(), 4, 7, repeat=3, warmup_steps=5, flag=1)
    assert [c[0] for c in calls] == [5, 2400, 2400, 2400]
    assert [c[1] for c in calls] == [7, 8, 9, 10]
    assert all(c[2] == {"flag": 1} for c in calls)
    assert warm >= 0 and best >= 0 and cpu >= 0
    calls.clear()
    time_one_run(sim, FakeScenario(), 4, 7, repeat=1, min_time=10.0, max_repeat=6)
    assert len(calls) == 1 + 6  # fast runs repeat up to max_repeat while under min_time


def test_speedup_table_has_ours_and_the_papers_side_by_side():
    df = pd.DataFrame(
        {
            "model": ["mma", "mma", "meanfield"],
            "n": [4, 10, 4],
            "steps": 2400,
            "warmup_s": 0.1,
            "wall_s": [0.6, 1.2, 0.01],
            "speedup": [200.0, 100.0, 12000.0],
            "paper_speedup": [200.0, 67.0, np.nan],
        }
    )
    tab = speedup_table(df)
    assert list(tab["N"]) == [4, 10]
    assert tab.loc[0, "mma"] == 200 and tab.loc[1, "mma (paper)"] == 67
    assert tab.loc[0, "meanfield"] == 12000 and np.isnan(tab.loc[1, "meanfield"])
