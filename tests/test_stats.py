"""Mann-Whitney tests, model errors and speed-ups on synthetic samples with known answers."""

import math
import time
import warnings

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import per_run_table

from flockpipe.analysis import stats
from flockpipe.analysis.speedups import (
    SPEEDUP_COLUMNS,
    Timing,
    kinematics_saving,
    kinematics_saving_interleaved,
    kinematics_saving_of,
    paper_speedup,
    speedup,
    speedup_row,
    speedup_table,
    spread_cells,
    time_interleaved,
    time_one_run,
)
from flockpipe.analysis.uncertainty import Interval
from flockpipe.io import read_table, write_table
from flockpipe.paper_numbers import TABLE3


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
    assert paper_speedup("mma", 20) == TABLE3.values["µM-A"][20]
    assert np.isnan(paper_speedup("meanfield", 20))


class FakeScenario:
    def __init__(self, n_steps=2400):
        self.n_steps = n_steps

    def with_(self, n_steps):
        return FakeScenario(n_steps)


def test_time_one_run_warms_up_then_keeps_every_repeat():
    """A warm-up run of warmup_steps, then runs with fresh seeds of one setup of the full
    scenario, the options going to the setup; every timed run's wall and CPU seconds kept."""
    calls = []

    def setup(scen, n, **opts):
        return (scen.n_steps, n, opts)

    def run(prepared, runs, seed):
        calls.append((prepared, runs, seed))
        time.sleep(0.01 * (seed - 7))  # the timed runs sleep 10, 20 and 30 ms

    timing = time_one_run((setup, run), FakeScenario(), 4, 7, repeat=3, warmup_steps=5, flag=1)
    assert [c[0][0] for c in calls] == [5, 2400, 2400, 2400]
    assert [c[2] for c in calls] == [7, 8, 9, 10]
    assert all(c[0][1:] == (4, {"flag": 1}) and c[1] == 1 for c in calls)
    warm, walls, cpus = timing  # unpacks as (warm-up s, wall s of each run, CPU s of each run)
    assert warm >= 0 and len(walls) == len(cpus) == 3
    for wall, slept in zip(walls, (0.01, 0.02, 0.03), strict=True):
        assert slept <= wall < slept + 0.1  # in the order they ran
    assert max(cpus) < 0.005  # sleeping costs no CPU: the CPU clock, not the wall clock
    calls.clear()
    timing = time_one_run((setup, run), FakeScenario(), 4, 7, repeat=1, min_time=10.0, max_repeat=6)
    assert len(calls) == 1 + 6  # runs repeat up to max_repeat while under min_time
    assert len(timing.wall_s) == len(timing.cpu_s) == 6  # and each of them is kept


def test_speedup_row_reports_the_median_and_range_of_the_repeats():
    timing = Timing(0.3, wall_s=(1.1, 2.5, 4.2, 3.9), cpu_s=(1.0, 2.0, 4.0, 3.0))
    row = speedup_row("mma", 20, 2400, 0.05, timing)  # 120 s simulated: x 120, 60, 30, 40
    assert row["speedup"] == pytest.approx(50.0)  # median of the speed-ups, not of the seconds
    assert (row["speedup_lo"], row["speedup_hi"]) == pytest.approx((30.0, 120.0))
    assert row["repeats"] == 4 and row["cpu_s"] == 2.5 and row["wall_s"] == pytest.approx(3.2)
    assert row["cpu_repeats_s"] == [1.0, 2.0, 4.0, 3.0]
    assert row["wall_repeats_s"] == [1.1, 2.5, 4.2, 3.9]
    assert row["paper_speedup"] == 26 and row["warmup_s"] == 0.3
    assert list(row) == list(SPEEDUP_COLUMNS)


def speedup_rows():
    rows = [
        ("mma", 4, (0.5, 0.6, 0.7)),
        ("mma", 10, (1.1, 1.2, 1.3)),
        ("meanfield", 4, (0.01, 0.01)),
    ]
    return pd.DataFrame([speedup_row(m, n, 2400, 0.05, Timing(0.1, t, t)) for m, n, t in rows])


def test_speedups_rows_round_trip_with_their_repeats(tmp_path):
    df = speedup_rows()
    write_table(df, tmp_path / "s.parquet", "speedups")
    back = read_table(tmp_path / "s.parquet", "speedups")
    assert list(back["cpu_repeats_s"][1]) == [1.1, 1.2, 1.3]
    assert list(back["repeats"]) == [3, 3, 2]


def test_speedup_table_has_ours_with_its_range_and_the_papers_side_by_side():
    tab = speedup_table(speedup_rows())
    assert list(tab["N"]) == [4, 10]
    assert tab.loc[0, "mma"] == pytest.approx(120 / 0.6) and tab.loc[1, "mma (paper)"] == 67
    assert tab.loc[0, "mma lo"] == pytest.approx(120 / 0.7)
    assert tab.loc[0, "mma hi"] == pytest.approx(120 / 0.5)
    assert tab.loc[1, "mma repeats"] == 3 and tab.loc[0, "meanfield repeats"] == 2
    assert tab.loc[0, "meanfield"] == 12000 and np.isnan(tab.loc[1, "meanfield"])


def test_spread_cells_write_median_range_count_and_paper():
    cells = spread_cells(speedup_rows())
    assert list(cells.columns) == ["N", "mma", "meanfield"]
    assert cells.loc[0, "mma"] == "x 200 (171.4–240, 3 runs; paper x 200)"
    assert cells.loc[0, "meanfield"] == "x 12,000 (12,000–12,000, 2 runs)"  # no paper value
    assert cells.loc[1, "meanfield"] == "–"  # not timed at N = 10


# --- the kinematics saving (Section 3.2) with its bootstrap interval over repeats ------------


def noisy(centre, spread, size, seed):
    return centre * (1 + spread * np.random.default_rng(seed).uniform(-1, 1, size))


def test_kinematics_saving_is_one_minus_the_ratio_of_medians_and_its_mean_over_n():
    per_n, mean = kinematics_saving(
        {4: [1.0, 1.0, 5.0], 10: [2.0, 2.0]}, {4: [0.8, 0.8, 0.1], 10: [1.0, 1.0], 20: [1.0]}
    )
    assert list(per_n["n"]) == [4, 10]  # only the N both were timed at
    assert per_n["saving"].tolist() == pytest.approx([0.2, 0.5])  # medians: one outlier ignored
    assert per_n["repeats_kin"].tolist() == [3, 2]
    assert mean[0] == pytest.approx(0.35)
    assert per_n.loc[1, "saving_lo"] == per_n.loc[1, "saving_hi"] == pytest.approx(0.5)


def test_kinematics_saving_interval_is_seeded_and_needs_two_repeats():
    kin = {n: noisy(1.0, 0.2, 9, n) for n in (4, 10)}
    nokin = {n: noisy(0.75, 0.2, 9, n + 1) for n in (4, 10)}
    a = kinematics_saving(kin, nokin, n_resamples=999, seed=3)
    b = kinematics_saving(kin, nokin, n_resamples=999, seed=3)
    c = kinematics_saving(kin, nokin, n_resamples=999, seed=4)
    assert a[1] == b[1] and a[1] != c[1]
    assert a[1][1] <= a[1][0] <= a[1][2]
    one = kinematics_saving({4: [1.0]}, {4: [0.7, 0.8]})[1]
    assert one[0] == pytest.approx(0.25) and np.isnan(one[1]) and np.isnan(one[2])


@pytest.mark.parametrize(
    "nokin, spread, side, in_range",
    [
        (0.75, 0.01, True, True),  # a saving of ~25 %, timed precisely
        (1.0, 0.01, False, False),  # no saving
        (0.5, 0.01, True, False),  # twice as fast: a saving of ~50 %
        (0.85, 0.4, None, None),  # ~15 % but noisy: undecided at these runs
    ],
)
def test_kinematics_saving_interval_against_a_threshold(nokin, spread, side, in_range):
    kin = {n: noisy(1.0, spread, 10, n) for n in (4, 10, 20)}
    slow = {n: noisy(nokin, spread, 10, n + 100) for n in (4, 10, 20)}
    _, (point, lo, hi) = kinematics_saving(kin, slow, n_resamples=1999, seed=0)
    assert lo <= point <= hi
    assert Interval(point, lo, hi).above(0.15) is side
    assert Interval(point, lo, hi).within(0.15, 0.35) is in_range


def test_kinematics_saving_of_reads_the_repeats_of_a_speedups_table():
    rows = [
        speedup_row(m, n, 2400, 0.05, Timing(0.1, t, t))
        for m, t in (("mma", (1.0, 1.1, 0.9)), ("mma-nokin", (0.8, 0.7, 0.9)), ("submicro", (9.0,)))
        for n in (4, 10)
    ]
    per_n, mean = kinematics_saving_of(pd.DataFrame(rows), n_resamples=999)
    assert per_n["saving"].tolist() == pytest.approx([0.2, 0.2])
    assert mean[0] == pytest.approx(0.2) and mean[1] < 0.2 < mean[2]


def interleaved_table(kin, nokin):
    """A kinematics_timing table: per N, the CPU seconds per run of each batch of each model."""
    rows = [
        {"model": m, "n": n, "batch": b, "order": 0, "runs": 3, "cpu_s": t, "wall_s": t}
        for m, times in (("mma", kin), ("mma-nokin", nokin))
        for n, ts in times.items()
        for b, t in enumerate(ts)
    ]
    return pd.DataFrame(rows)


def test_kinematics_saving_interleaved_reads_the_batches():
    kin = {n: noisy(1.0, 0.1, 8, n) for n in (4, 10)}
    nokin = {n: noisy(0.75, 0.1, 8, n + 1) for n in (4, 10)}
    got = kinematics_saving_interleaved(interleaved_table(kin, nokin), n_resamples=999, seed=1)
    want = kinematics_saving(kin, nokin, n_resamples=999, seed=1)
    pd.testing.assert_frame_equal(got[0], want[0])
    assert got[1] == want[1]


class Recorder:
    """Stages of a fake model that note every run (its name, seed and steps) in ``log``."""

    def __init__(self, name, log):
        self.name, self.log = name, log

    def setup(self, scenario, n_robots, **options):
        return (scenario.n_steps, options)

    def run(self, state, runs, seed):
        self.log.append((self.name, seed, state[0], state[1]))


def test_time_interleaved_alternates_the_models_on_the_same_seeds():
    scen = FakeScenario(40)
    log = []
    calls = {m: ((Recorder(m, log).setup, Recorder(m, log).run), scen, {"k": m}) for m in "AB"}
    table = time_interleaved(calls, 7, seed=10, repeats=4, batch_s=1e-9)
    assert len(table) == 8 and set(table["n"]) == {7} and (table["runs"] == 1).all()
    assert table["model"].tolist() == ["A", "B", "B", "A", "A", "B", "B", "A"]
    assert table["order"].tolist() == list(range(8)) and (table["cpu_s"] >= 0).all()
    timed_runs = [entry for entry in log if entry[2] == 40]
    warmups = [entry for entry in log if entry[2] == 5]
    assert [w[0] for w in warmups] == ["A", "B"]  # one short JIT run each, before any timing
    # the probe (seed 10) of each, then one run per batch, batch b on seed 11 + b for both
    seeds = {m: [s for name, s, _, _ in timed_runs if name == m] for m in "AB"}
    assert seeds["A"] == seeds["B"] == [10, 11, 12, 13, 14]
    assert all(opts == {"k": name} for name, _, _, opts in log)


# --- mann_whitney: missing values, single runs and constant samples --------------------------


@pytest.mark.parametrize(
    "a, b",
    [([None, 1.0, 2.0], [3.0, 4.0]), ([1.0, 2.0], [3.0, None, 4.0])],
    ids=["None-in-a", "None-in-b"],
)
def test_none_counts_as_a_missing_value(a, b):
    """None (a missing value in a list or an object column) is dropped like NaN: the test of
    {1, 2} against {3, 4} is U = 0, exact two-sided p = 1/3."""
    u, p = stats.mann_whitney(a, b)
    assert u == 0.0 and p == pytest.approx(1 / 3)


def test_a_single_reference_run_is_tested():
    """One value in b is a valid sample: {1, 2, 3} below 5 gives U = 0 and the exact two-sided
    p = 2 * 1/4 (b's value is the largest in 1 of the 4 equally likely rank orders)."""
    u, p = stats.mann_whitney([1.0, 2.0, 3.0], [5.0])
    assert (u, p) == (0.0, pytest.approx(0.5))


def test_single_equal_values_give_no_shift():
    """One run each, equal: U = 1 * 1 / 2 and p = 1."""
    assert stats.mann_whitney([0.5], [0.5]) == (0.5, 1.0)


def test_a_constant_sample_against_a_varying_one_is_tested():
    """Only equal values in *both* samples mean 'no shift': a constant a = {1, 1, 1} below
    b = {2, 3, 4} gives U = 0 and the tie-corrected normal approximation with continuity
    correction, z = (0 - 4.5 + 0.5) / sqrt(9/12 * (7 - 24/30)), p = 2 Phi(z) = 0.0636."""
    u, p = stats.mann_whitney([1.0, 1.0, 1.0], [2.0, 3.0, 4.0])
    z = (0 - 4.5 + 0.5) / np.sqrt(9 / 12 * (7 - 24 / 30))
    assert u == 0.0
    assert p == pytest.approx(2 * 0.5 * (1 + math.erf(z / np.sqrt(2))))
    assert p == pytest.approx(0.0636, abs=1e-4)


# --- compare: every column hand-computed -------------------------------------------------------


def hand_per_run():
    """uM-A M_c {1, 2, 3} at N = 2, 4, 10, 20 (k = 3); sub-uM M_c {0.5, 1.5} at N = 4,
    {-2} at N = 10 and {-1, 1} at N = 20, none at N = 2 (uM-A's N = 2 has no reference)."""
    ref = {4: [0.5, 1.5], 10: [-2.0], 20: [-1.0, 1.0]}
    rows = [("mma", n, r, v) for n in (2, 4, 10, 20) for r, v in enumerate((1.0, 2.0, 3.0))]
    rows += [("submicro", n, r, v) for n, vals in ref.items() for r, v in enumerate(vals)]
    return pd.DataFrame(
        [
            {"model": m, "traj": "eight", "n": n, "run": r, "k": 3, "mc": v, "md": 0.5}
            for m, n, r, v in rows
        ]
    )


def test_compare_every_column_hand_computed():
    """Means, sample stds (ddof = 1; NaN for one run), error, |error|, error / |mean_ref| (NaN
    when the reference mean is 0), U and p per N, in the comparison columns' order; an N the
    reference lacks is skipped without stopping the later ones."""
    out = stats.compare(hand_per_run(), "mma", "submicro", metrics=["mc"])
    assert list(out.columns) == list(stats.COMPARISON_COLUMNS)
    assert out["n"].tolist() == [4, 10, 20]
    assert out["n_model"].tolist() == [3, 3, 3] and out["n_ref"].tolist() == [2, 1, 2]
    assert out["mean_model"].tolist() == [2.0, 2.0, 2.0]
    assert out["mean_ref"].tolist() == [1.0, -2.0, 0.0]
    assert out["std_model"].tolist() == [1.0, 1.0, 1.0]
    assert out["std_ref"].iloc[0] == pytest.approx(np.sqrt(0.5))
    assert np.isnan(out["std_ref"].iloc[1]) and out["std_ref"].iloc[2] == pytest.approx(np.sqrt(2))
    assert out["error"].tolist() == [1.0, 4.0, 2.0]
    assert out["abs_error"].tolist() == [1.0, 4.0, 2.0]
    assert out["rel_error"].iloc[:2].tolist() == [1.0, 2.0] and np.isnan(out["rel_error"].iloc[2])
    # U of uM-A: 5 of the 6 pairs above {0.5, 1.5}, 3 of 3 above -2; exact p 2 * 2/10, 2 * 1/4
    assert out["u"].iloc[:2].tolist() == [5.0, 3.0]
    assert out["p"].iloc[:2].tolist() == [pytest.approx(0.4), pytest.approx(0.5)]


def test_compare_of_single_runs_warns_nothing():
    """One run per model: the stds are NaN, without numpy's 'Degrees of freedom <= 0' warning."""
    per_run = hand_per_run()
    single = per_run[(per_run["run"] == 0) & (per_run["n"] == 10)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = stats.compare(single, "mma", "submicro", metrics=["mc"])
    assert np.isnan(out["std_model"].iloc[0]) and np.isnan(out["std_ref"].iloc[0])


def test_compare_std_of_two_runs():
    """Two runs are enough for a sample std: uM-A {1, 3} gives sqrt(2); one sub-uM run, NaN."""
    per_run = hand_per_run()
    two = per_run[(per_run["n"] == 10) & (per_run["run"] != 1)]
    out = stats.compare(two, "mma", "submicro", metrics=["mc"])
    assert out["n_model"].iloc[0] == 2 and out["std_model"].iloc[0] == pytest.approx(np.sqrt(2))
    assert np.isnan(out["std_ref"].iloc[0])


def test_compare_reads_an_object_metric_column_as_floats():
    """A metric column of Python objects (after concatenating a table whose M_c is None) is
    compared as floats, its None dropped as missing."""
    per_run = hand_per_run()
    extra = per_run[per_run["model"] == "submicro"].assign(model="mmc-recorded", mc=None)
    mixed = pd.concat([per_run, extra], ignore_index=True)
    assert mixed["mc"].dtype == object
    out = stats.compare(mixed, "mma", "submicro", metrics=["mc"])
    assert out["mean_ref"].tolist() == [1.0, -2.0, 0.0]
    assert stats.compare(mixed, "mmc-recorded", "mma", metrics=["mc"]).empty


def test_compare_without_a_common_group_keeps_the_columns():
    """No (traj, N, k) in common: an empty table that still has the comparison columns."""
    per_run = hand_per_run()
    out = stats.compare(per_run[per_run["n"] == 2], "mma", "submicro")
    assert out.empty and list(out.columns) == list(stats.COMPARISON_COLUMNS)


def test_model_errors_and_sensitivity_number_their_rows_from_zero():
    """The concatenated and the selected tables have a fresh 0..n-1 index and exactly the
    comparison columns (no leftover 'index' column)."""
    per_run = per_run_table({"submicro": 0.0, "mma": 0.01, "mmr-gmm": 0.02}, ns=(4, 20))
    errors = stats.model_errors(per_run)
    assert errors.index.tolist() == list(range(len(errors))) == list(range(8))
    sens = stats.sensitivity(errors, 20, [3])
    assert list(sens.columns) == list(stats.COMPARISON_COLUMNS)
    assert sens.index.tolist() == [0, 1, 2, 3]
