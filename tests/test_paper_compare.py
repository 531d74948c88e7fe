"""The paper's numbers beside ours (paper_numbers, paper_compare, paper_markdown) on hand-built
tables with known answers, and the compare_paper script on hand-built artifacts."""

import itertools
import runpy
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy.stats import bootstrap, spearmanr

import flockpipe.calibration.sysid_bootstrap  # noqa: F401  (registers gamma_interval)
from flockpipe.analysis import paper_compare as pc
from flockpipe.analysis import paper_markdown
from flockpipe.analysis.paper_markdown import comparison_markdown
from flockpipe.analysis.speedups import SPEEDUP_COLUMNS
from flockpipe.analysis.stats import COMPARISON_COLUMNS
from flockpipe.calibration.sysid import GAMMA_NAMES
from flockpipe.calibration.transitions import TRANSITIONS, ZONES
from flockpipe.io import read_table, write_table
from flockpipe.paper_numbers import KINEMATICS_P, TABLE1, TABLE2, TABLE3, PValue

ROOT = Path(__file__).resolve().parents[1]


def runs_table(p_by_n, totals_by_run, traj="eight"):
    """A transition_runs table: at each N, run r has totals_by_run[r] neighbour-steps starting
    in every zone and round(p * total) of them along each transition X-Y of p_by_n[N]."""
    rows = []
    for n, p in p_by_n.items():
        for run, total in enumerate(totals_by_run):
            for a, b in itertools.product(ZONES, ZONES):
                t = f"{a}-{b}"
                count = round(p[t] * total) if t in p else 0
                rows.append(
                    dict(traj=traj, n=n, n_ngb=3, run=run, source=a, target=b, count=count,
                         total=total)
                )  # fmt: skip
    return pd.DataFrame(rows)


def paper_rows(ns):
    """{N: {transition: the paper's p}} at the given N of Table 1."""
    return {n: {t: TABLE1.values[t][n] for t in TRANSITIONS} for n in ns}


# --- paper_numbers -----------------------------------------------------------------------------


def test_printed_upper_bounds_are_significant_only_where_the_bound_tells():
    assert PValue(0.001, upper_bound=True).significant(0.05) is True
    assert PValue(0.1, upper_bound=True).significant(0.05) is None  # p < 0.1 says nothing
    assert PValue(0.026).significant(0.05) is True and PValue(0.116).significant(0.05) is False
    assert str(PValue(0.001, True)) == "< 0.001" and str(PValue(0.026)) == "0.026"
    bounds = {n for n, p in KINEMATICS_P.values.items() if p.upper_bound}
    assert bounds == {4, 40, 100} and KINEMATICS_P.section == "3.2"


def test_the_papers_tables_are_keyed_as_the_pipeline_names_them():
    assert set(TABLE1.values) == set(TRANSITIONS)
    assert set(TABLE2.values) == set(GAMMA_NAMES)
    assert all(set(row) == {4, 8, 10, 20, 40, 100} for row in TABLE1.values.values())
    assert all(set(row) == {4, 10, 20, 40, 100} for row in TABLE3.values.values())
    with pytest.raises(TypeError):
        TABLE1.values["R-F"][4] = 0.5


# --- the bootstrap over runs -------------------------------------------------------------------


def test_bootstrap_of_run_indices_is_scipys_bootstrap_of_the_runs():
    """Resampling run indices and taking the statistic of the resampled runs gives scipy's own
    percentile interval of the runs (same seed, same resamples)."""
    x = np.array([0.3, 1.2, 0.7, 2.5, 1.1, 0.4, 0.9])
    point, lo, hi = pc.bootstrap_runs([x.size], lambda idx: x[idx[0]].mean(-1)[:, None], 999, 5)
    ref = bootstrap(
        (x,), np.mean, n_resamples=999, method="percentile", rng=np.random.default_rng(5)
    )
    assert point[0] == pytest.approx(x.mean())
    assert lo[0] == pytest.approx(ref.confidence_interval.low)
    assert hi[0] == pytest.approx(ref.confidence_interval.high)
    again = pc.bootstrap_runs([x.size], lambda idx: x[idx[0]].mean(-1)[:, None], 999, 5)
    other = pc.bootstrap_runs([x.size], lambda idx: x[idx[0]].mean(-1)[:, None], 999, 6)
    assert again[1][0] == lo[0] and other[1][0] != lo[0]


def test_bootstrap_with_a_single_run_has_no_interval():
    point, lo, hi = pc.bootstrap_runs([1, 5], lambda idx: np.ones((idx[0].shape[0], 2)), 99, 0)
    assert point.tolist() == [1.0, 1.0] and np.isnan(lo).all() and np.isnan(hi).all()


@pytest.mark.parametrize(
    ("lo", "hi", "side"),
    [(0.5, 0.9, "above"), (0.1, 0.3, "below"), (0.3, 0.5, "straddles"), (np.nan, 1, "n/a")],
)
def test_interval_side_of_a_threshold(lo, hi, side):
    assert pc.interval_side(lo, hi, 0.4) == side


# --- Table 1 -----------------------------------------------------------------------------------


def test_table1_ratios_pool_counts_over_runs():
    """Run 0 has 100 neighbour-steps from R with 20 to F, run 1 has 300 with 30: pooled
    p_R-F = 50 / 400 = 0.125 (not the mean of 0.2 and 0.1); against a paper value of 0.25 the
    ratio is 0.5, inside its interval."""
    runs = runs_table({4: {"R-F": 0.2}}, [100])
    extra = runs_table({4: {"R-F": 0.1}}, [300]).assign(run=1)
    runs = pd.concat([runs, extra, extra.assign(run=2), runs.assign(run=3)], ignore_index=True)
    paper = {t: {4: 0.25} for t in TRANSITIONS}
    cells = pc.table1_comparison(runs, 999, 1, paper=paper).set_index("transition")
    rf = cells.loc["R-F"]
    assert rf["ours"] == pytest.approx((20 + 30 + 30 + 20) / 800)
    assert rf["ratio"] == pytest.approx(rf["ours"] / 0.25) and rf["runs"] == 4
    assert rf["ratio_lo"] < rf["ratio"] < rf["ratio_hi"]
    assert cells.loc["F-R", "ours"] == 0.0 and cells.loc["F-R", "ratio_hi"] == 0.0


def test_table1_keeps_the_n_the_paper_has_and_identical_runs_give_a_point_interval():
    runs = runs_table(paper_rows([4, 20]) | {7: paper_rows([4])[4]}, [10000, 10000, 10000])
    cells = pc.table1_comparison(runs, 199, 3)
    assert sorted(set(cells["n"])) == [4, 20]  # N = 7 is not in Table 1
    np.testing.assert_allclose(cells["ratio"], 1.0)
    np.testing.assert_allclose(cells["ratio_lo"], 1.0)
    np.testing.assert_allclose(cells["ratio_hi"], 1.0)


def test_directions_of_each_step():
    assert pc.directions([1.0, 2.0, 2.0, 1.0]) == [1, 0, -1]
    assert pc.directions([1.0, np.nan, 2.0]) == [None, None]


def test_a_zone_never_visited_has_no_step_and_no_peak():
    """No run visits zone R at N = 10: p_R-F is NaN there, its two steps are not compared, and
    the peak is taken over the other N."""
    ns = [4, 8, 10, 20, 40, 100]
    runs = runs_table(paper_rows(ns), [10000] * 3)
    runs.loc[(runs["n"] == 10) & (runs["source"] == "R"), ["count", "total"]] = 0
    trends = pc.table1_trends(runs, 99, 0, alpha=0.05).set_index("transition")
    assert trends.loc["R-F", "steps_ours"] == "- ? ? - -"
    assert trends.loc["R-F", "steps"] == 3 and trends.loc["R-F", "steps_agree"] == 3
    assert trends.loc["R-F", "peak_ours"] == 4 and trends.loc["F-R", "steps"] == 5


def test_spearman_is_scipys_with_ties():
    rng = np.random.default_rng(0)
    ours = rng.integers(0, 4, size=(20, 6)).astype(float)
    paper = np.array([3.0, 1.0, 2.0, 2.0, 5.0, 0.0])
    for row, rho in zip(ours, pc.spearman(ours, paper), strict=True):
        expected = spearmanr(row, paper).statistic
        assert rho == pytest.approx(expected, nan_ok=True)


def test_spearman_threshold_is_the_exact_one_sided_critical_value():
    assert pc.spearman_threshold(4, 0.05) == 1.0  # P(rho = 1) = 1/24
    assert pc.spearman_threshold(5, 0.05) == pytest.approx(0.9)  # 5 of 120 orders reach it
    assert np.isnan(pc.spearman_threshold(3, 0.05))  # 1/6 > 0.05: no order is rare enough
    n, thr = 6, pc.spearman_threshold(6, 0.05)
    ranks = np.arange(n)
    rhos = np.array([spearmanr(ranks, p).statistic for p in itertools.permutations(ranks)])
    assert np.mean(rhos >= thr - 1e-12) <= 0.05
    below = rhos[rhos < thr - 1e-12].max()
    assert np.mean(rhos >= below - 1e-12) > 0.05


def test_curvature_of_a_line_a_bend_and_a_peak():
    ns = [1, 2, 3, 4, 5, 6]
    assert pc.curvature(ns, np.array([2.0, 4, 6, 8, 10, 12])) == pytest.approx(0.0)
    # slope 1 over N = 1..3, 2 over N = 4..6: a factor 2, the threshold
    bend = pc.curvature(ns, np.array([1.0, 2, 3, 5, 7, 9]))
    assert bend == pytest.approx(1 / 3) == pytest.approx(pc.curvature_threshold(2.0))
    assert pc.curvature(ns, np.array([1.0, 2, 3, 3, 2, 1])) == pytest.approx(1.0)
    assert np.isnan(pc.curvature([4, 10], np.array([1.0, 2.0])))


def test_the_papers_own_table1_passes_both_claims():
    """Our p equal to the paper's (counts of 10,000 neighbour-steps per run): every step and peak
    agrees, rho = 1, and every row's curvature is that of the paper's row, above the threshold
    (the criterion is one the paper's evidence passes)."""
    ns = [4, 8, 10, 20, 40, 100]
    runs = runs_table(paper_rows(ns), [10000] * 4)
    trends = pc.table1_trends(runs, 199, 2, alpha=0.05).set_index("transition")
    assert list(trends.index) == [*TRANSITIONS, "all"]
    rows = trends.loc[list(TRANSITIONS)]
    assert (rows["steps_ours"] == rows["steps_paper"]).all()
    assert (rows["steps_agree"] == rows["steps"]).all()
    assert trends.loc["F-A", "steps"] == 4  # the paper prints 0.0019 at N = 8 and 10
    assert (rows["peak_ours"] == rows["peak_paper"]).all() and trends.loc["F-R", "peak_ours"] == 20
    np.testing.assert_allclose(trends["rho"], 1.0)
    np.testing.assert_allclose(trends["curvature"], trends["curvature_paper"], atol=1e-9)
    assert trends.loc["F-R", "rho_threshold"] == pytest.approx(pc.spearman_threshold(6, 0.05))
    claims = pc.table1_claims(trends.reset_index())
    assert set(claims["side"]) == {"above"}
    assert set(claims["claim"]) == {"nonlinear-in-n", "table1-trends"}


def test_a_reversed_row_and_a_linear_row_fail_their_claims():
    """R-F reversed over N: rho = -1, below its threshold; every row a line in N: curvature 0,
    below the threshold."""
    ns = [4, 8, 10, 20, 40, 100]
    linear = {n: {t: 0.001 + 0.0004 * n for t in TRANSITIONS} for n in ns}
    rev = {n: dict(linear[n]) for n in ns}
    for n, m in zip(ns, ns[::-1], strict=True):
        rev[n]["R-F"] = TABLE1.values["R-F"][m]
    trends = pc.table1_trends(runs_table(rev, [100000] * 3), 199, 2, alpha=0.05)
    claims = pc.table1_claims(trends).set_index(["claim", "transition"])
    assert claims.loc[("table1-trends", "R-F"), "point"] == pytest.approx(-1.0)
    assert claims.loc[("table1-trends", "R-F"), "side"] == "below"
    for t in ("F-R", "F-A", "A-F"):
        assert claims.loc[("nonlinear-in-n", t), "point"] == pytest.approx(0.0, abs=1e-6)
        assert claims.loc[("nonlinear-in-n", t), "side"] == "below"


def test_noisy_runs_straddle_a_threshold():
    """Runs whose p_A-F swings between 0 and twice its mean make its rank correlation with the
    paper's uncertain: the interval straddles the threshold (undecided at these runs)."""
    ns = [4, 8, 10, 20, 40, 100]
    rows = paper_rows(ns)
    low = runs_table({n: {**rows[n], "A-F": 0.0} for n in ns}, [1000])
    high = runs_table({n: {**rows[n], "A-F": 2 * rows[n]["A-F"]} for n in ns}, [1000])
    runs = pd.concat([low.assign(run=r) if r % 2 else high.assign(run=r) for r in range(6)])
    claims = pc.table1_claims(pc.table1_trends(runs, 999, 4, alpha=0.05))
    af = claims[(claims["claim"] == "table1-trends") & (claims["transition"] == "A-F")].iloc[0]
    assert af["lo"] < af["threshold"] < af["hi"] and af["side"] == "straddles"


def test_too_few_n_for_a_trend():
    trends = pc.table1_trends(runs_table(paper_rows([4, 10]), [100, 100]), 99, 0, alpha=0.05)
    assert np.isnan(trends["curvature"]).all() and np.isnan(trends["rho_threshold"]).all()
    assert set(pc.table1_claims(trends)["side"]) == {"n/a"}


# --- Table 2, the p-values, Table 3 ------------------------------------------------------------


def test_table2_ratio_per_gamma_with_an_empty_interval():
    gamma = pd.DataFrame([{name: 0.5 for name in GAMMA_NAMES}])
    table = pc.table2_comparison(gamma).set_index("gamma")
    assert table.loc["gamma_rf", "ratio"] == pytest.approx(0.5 / TABLE2.values["gamma_rf"])
    assert table.loc["gamma_af", "transition"] == "A-F"
    assert table[["ratio_lo", "ratio_hi"]].isna().all().all()


def gamma_interval(low, high):
    """A gamma_interval table: every Gamma 0.5 with the given bounds."""
    return pd.DataFrame(
        {"gamma": list(GAMMA_NAMES), "estimate": 0.5, "low": low, "high": high,
         "std": 0.1, "n_resamples": 20, "confidence_level": 0.95, "seed": 0}
    )  # fmt: skip


def test_table2_ratio_interval_is_the_refits_interval_over_the_papers_value():
    gamma = pd.DataFrame([{name: 0.5 for name in GAMMA_NAMES}])
    table = pc.table2_comparison(gamma, gamma_interval(0.1, 0.5)).set_index("gamma")
    for name in GAMMA_NAMES:
        paper = TABLE2.values[name]
        assert table.loc[name, "ratio_lo"] == pytest.approx(0.1 / paper)
        assert table.loc[name, "ratio_hi"] == pytest.approx(0.5 / paper)
    # Gamma_R-F 0.91 and Gamma_A-F 0.74 lie above 0.5, Gamma_F-R 0.09 and F-A 0.03 below 0.1:
    # no ratio interval holds 1; with bounds 0.02-0.95 every one does
    note = paper_markdown.table2_note(table.reset_index(), 20)
    assert note.endswith("within it for: none.")
    wide = pc.table2_comparison(gamma, gamma_interval(0.02, 0.95))
    held = "Gamma_R-F, Gamma_F-R, Gamma_F-A, Gamma_A-F."
    assert paper_markdown.table2_note(wide, 20).endswith(held)
    narrow = pc.table2_comparison(gamma, gamma_interval(0.1, 0.8))
    assert paper_markdown.table2_note(narrow, 20).endswith("for: Gamma_A-F.")
    assert paper_markdown.table2_note(pc.table2_comparison(gamma), None).startswith("No interval")


def test_table2_refuses_an_interval_table_without_every_gamma():
    gamma = pd.DataFrame([{name: 0.5 for name in GAMMA_NAMES}])
    with pytest.raises(ValueError, match="gamma_af"):
        pc.table2_comparison(gamma, gamma_interval(0.4, 0.8).iloc[:3])


def kinematics(ps):
    rows = [
        {c: np.nan for c in COMPARISON_COLUMNS}
        | {"model": "mma-nokin", "reference": "mma", "traj": "eight", "n": n, "k": 3,
           "metric": metric, "n_model": 20, "n_ref": 20, "p": p}
        for n, p in ps.items()
        for metric in ("mc", "md")
    ]  # fmt: skip
    return pd.DataFrame(rows)


def test_pvalue_pattern_agrees_where_both_are_significant_or_both_not():
    """N = 4: ours 1e-4, the paper's < 0.001: both significant. N = 10: ours 0.2, the paper's
    0.026: disagree. N = 20: ours 0.01, the paper's 0.116: disagree. N = 40, 100: ours missing."""
    table = pc.pvalue_comparison(kinematics({4: 1e-4, 10: 0.2, 20: 0.01}), 0.05).set_index("n")
    assert list(table.index) == [4, 10, 20, 40, 100]
    assert table.loc[4, "p_paper"] == "< 0.001" and bool(table.loc[4, "p_paper_upper_bound"])
    assert bool(table.loc[4, "agree"]) and bool(table.loc[4, "significant_paper"])
    assert not table.loc[10, "agree"] and not table.loc[10, "significant_ours"]
    assert not table.loc[20, "agree"] and not table.loc[20, "significant_paper"]
    assert pd.isna(table.loc[40, "significant_ours"]) and pd.isna(table.loc[40, "agree"])
    assert table.loc[10, "runs_ours"] == 20


def test_table3_ratios_for_the_models_of_table3_only():
    speedups = pd.DataFrame(
        {
            "model": ["mma", "submicro", "meanfield"],
            "n": [4, 100, 4],
            "speedup": [400.0, 0.02, 1e6],
            "paper_speedup": [200.0, 0.01, np.nan],
        }
    )
    table = pc.table3_comparison(speedups).set_index("model")
    assert list(table.index) == ["submicro", "mma"]  # Table 3's order: Sub-uM first
    assert table.loc["mma", "ratio"] == pytest.approx(2.0) and table.loc["mma", "table3"] == "µM-A"
    assert bool(table.loc["submicro", "approximate"]) and not table.loc["mma", "approximate"]


# --- Markdown and the script -------------------------------------------------------------------


def artifacts(tmp_path):
    """Hand-built inputs of compare_paper: counts per run at Table 1's N, a Gamma, the Section
    3.2 tests and the speed-ups."""
    paths = SimpleNamespace(
        runs=str(tmp_path / "transition_runs.parquet"),
        gamma=str(tmp_path / "gamma.parquet"),
        gamma_interval=str(tmp_path / "gamma_interval.parquet"),
        kinematics=str(tmp_path / "kinematics_test.parquet"),
        speedups=str(tmp_path / "speedups.parquet"),
    )
    runs = runs_table(paper_rows([4, 8, 10, 20, 40, 100]), [1000, 2000, 3000])
    write_table(runs, paths.runs, "transition_runs")
    gamma = {name: 0.5 for name in GAMMA_NAMES}
    gamma |= dict(speed=0.1, loss=0.0, calls=1, converged=True, init="paper", md_mode="exact",
                  message="")  # fmt: skip
    write_table(pd.DataFrame([gamma]), paths.gamma, "gamma")
    write_table(gamma_interval(0.4, 0.8), paths.gamma_interval, "gamma_interval")
    write_table(kinematics({4: 1e-4, 10: 0.2}), paths.kinematics, "comparison")
    speed = pd.DataFrame(
        {"model": ["mma", "mma"], "n": [4, 10], "steps": 2400, "warmup_s": 0.1, "wall_s": 1.0,
         "cpu_s": 1.0, "speedup": [400.0, 67.0], "paper_speedup": [200.0, 67.0],
         "speedup_lo": [390.0, 60.0], "speedup_hi": [410.0, 70.0], "repeats": 5,
         "wall_repeats_s": [[1.0] * 5] * 2, "cpu_repeats_s": [[1.0] * 5] * 2}
    )  # fmt: skip
    speed = speed.astype({"n": "int32", "steps": "int32", "repeats": "int32"})
    speed = speed[list(SPEEDUP_COLUMNS)]
    write_table(speed, paths.speedups, "speedups")
    return paths


def test_compare_paper_script_writes_every_table(tmp_path):
    keys = ("table1", "trends", "claims", "table2", "pvalues", "table3")
    out = {k: str(tmp_path / f"paper_{k}.parquet") for k in keys}
    out |= {f"{k}_csv": str(tmp_path / f"paper_{k}.csv") for k in keys}
    out["md"] = str(tmp_path / "paper_comparison.md")
    sm = SimpleNamespace(
        input=artifacts(tmp_path),
        output=SimpleNamespace(**out),
        log=[str(tmp_path / "log.txt")],
        params=SimpleNamespace(
            traj="eight", alpha=0.05, n_resamples=199, seed=7, gamma_resamples=20
        ),
    )
    runpy.run_path(str(ROOT / "workflow/scripts/compare_paper.py"), init_globals={"snakemake": sm})
    for key in keys:
        table = read_table(out[key], f"paper_{key}")
        assert len(table) == len(pd.read_csv(out[f"{key}_csv"])) > 0, key
    pvalues = read_table(out["pvalues"], "paper_pvalues").set_index("n")
    assert pvalues["agree"].isna().sum() == 3 and bool(pvalues.loc[4, "agree"])
    text = Path(out["md"]).read_text()
    headings = ("Table 1 (Section 4.2)", "Table 2 (Section 4.2.2)", "Table 3 (Section 6)")
    for heading in (*headings, "Mann-Whitney p-values (Section 3.2)"):
        assert f"## {heading}" in text
    assert "| < 0.001 |" in text and "<NA>" not in text and "199 resamples, seed 7" in text
    assert "bootstrap of 20 refits of eq. 13" in text
    table2 = read_table(out["table2"], "paper_table2")
    assert np.isfinite(table2[["ratio_lo", "ratio_hi"]].to_numpy()).all()


def test_comparison_markdown_marks_approximate_and_missing_values():
    empty_trends = pc.table1_trends(runs_table(paper_rows([4, 10]), [100, 100]), 99, 0, 0.05)
    table3 = pc.table3_comparison(
        pd.DataFrame(
            {"model": ["submicro"], "n": [100], "speedup": [0.02], "paper_speedup": [0.01]}
        )
    )
    text = comparison_markdown(
        pc.table1_comparison(runs_table(paper_rows([4, 10]), [100, 100]), 99, 0),
        empty_trends,
        pc.table2_comparison(pd.DataFrame([{name: 0.5 for name in GAMMA_NAMES}])),
        pc.pvalue_comparison(kinematics({4: 1e-4}), 0.05),
        table3,
        0.05,
        99,
        0,
    )
    assert "| ~0.01 |" in text and "<NA>" not in text and "nan" not in text.lower()
