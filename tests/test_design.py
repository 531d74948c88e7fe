"""The design study's library (flockpipe.design): which settings run where, a parameter that
does or does not reach uM-R, the agreement of a model with the ground truth on responses whose
answer is known, the constrained optimiser on a function whose optimum is known, and the check
of an optimum in the ground truth."""

import numpy as np
import pandas as pd
import pytest

from flockpipe.design import intervals, optimise
from flockpipe.design import study as design_study

# SPLITMARK
from flockpipe.design.study import AGREEMENT_COLUMNS, BASE
from flockpipe.registry import GROUND_TRUTH

CONTROLLER = {"D": 0.6, "z_min": 0.14, "k_u": 0.6, "k_w": 2.0, "k_mig": 2.0, "k_nav": 0.1}
PARAMETERS = [
    {"name": "controller.k_u", "values": [0.4, 0.6, 0.8]},
    {"name": "controller.k_nav", "values": [0.05, 0.1]},
]


def test_the_config_setting_runs_once_for_every_parameter_that_lists_it():
    rows = design_study.study_rows(PARAMETERS, CONTROLLER)
    assert [tag for _, _, tag in rows] == [
        "controller.k_u=0.4", BASE, "controller.k_u=0.8", "controller.k_nav=0.05", BASE
    ]  # fmt: skip
    settings = design_study.study_settings(PARAMETERS, CONTROLLER)
    assert settings == {
        "controller.k_u=0.4": {"controller.k_u": 0.4},
        BASE: {},
        "controller.k_u=0.8": {"controller.k_u": 0.8},
        "controller.k_nav=0.05": {"controller.k_nav": 0.05},
    }


def test_urm_runs_only_the_parameters_that_reach_its_central_robot():
    runs = design_study.model_settings(PARAMETERS, CONTROLLER, ["submicro", "mmr-gmm"])
    assert [s for m, s in runs if m == "submicro"] == list(
        design_study.study_settings(PARAMETERS, CONTROLLER)
    )
    assert [s for m, s in runs if m == "mmr-gmm"] == [
        "controller.k_u=0.4",
        BASE,
        "controller.k_u=0.8",
    ]
    assert not design_study.reaches("mmc-recorded", "controller.k_u")
    assert design_study.reaches("mma-nokin", "controller.k_nav")


def test_setting_tags_tell_close_values_apart():
    assert design_study.setting_tag("controller.k_u", 0.1) != design_study.setting_tag(
        "controller.k_u", 0.1 + 1e-9
    )
    assert design_study.setting_tag("controller.k_nav", 0.075) == "controller.k_nav=0.075"


def _mmr_metrics(scenario, **change):
    """uM-R (lattice) runs at a changed setting: its per-step metrics."""
    from flockpipe.models.loader import model_function

    scen = design_study.with_change(scenario.with_(n_steps=150), change)
    return model_function("mmr-lattice")(scen, 10, 2, 7, spacing=(0.6, 6)).metrics


def test_reaches_is_what_urm_simulates(scenario):
    """The migration gains change nothing in uM-R, K_u does: :func:`design_study.reaches` holds."""
    base = _mmr_metrics(scenario)
    for gain in design_study.MIGRATION_KEYS:
        pd.testing.assert_frame_equal(_mmr_metrics(scenario, **{gain: 0.37}), base)
        assert not design_study.reaches("mmr-lattice", gain)
    assert not _mmr_metrics(scenario, **{"controller.k_u": 0.3}).equals(base)
    assert design_study.reaches("mmr-lattice", "controller.k_u")


def test_run_setting_gives_one_row_per_run_with_cohesion(scenario):
    scen = scenario.with_(n_steps=60, k_start=10)
    table, cpu = design_study.run_setting("mma", scen, 6, 3, 11)
    assert list(table["run"]) == [0, 1, 2] and set(table["k"]) == {3}
    assert table["groups"].between(1, 6).all() and table["groups_start"].between(1, 6).all()
    assert table["md"].between(0, 1).all() and table["centroid_error"].ge(0).all()
    assert cpu > 0
    central, _ = design_study.run_setting("mmr-lattice", scen, 6, 2, 11, spacing=(0.6, 5))
    assert central[["groups", "groups_start", "centroid_error"]].isna().all().all()


def response_rows(model, md, one_group=None, cpu=1.0, param="controller.k_u"):
    """A response table of one model over the k_u settings 0.4, 0.6 (the config's), 0.8."""
    values = [0.4, 0.6, 0.8]
    tags = ["controller.k_u=0.4", BASE, "controller.k_u=0.8"]
    return pd.DataFrame(
        {
            "model": model,
            "parameter": param,
            "value": values,
            "setting": tags,
            "runs": 4,
            "mc_mean": -np.asarray(md),
            "mc_std": 0.01,
            "md_mean": md,
            "md_std": 0.02,
            "one_group_runs": np.nan if one_group is None else np.asarray(one_group) * 4,
            "one_group_fraction": np.nan if one_group is None else one_group,
            "groups_mean": 1.0,
            "centroid_error_mean": 0.2,
            "cpu_s": cpu,
        }
    )


def test_agreement_on_responses_whose_answer_is_known():
    table = pd.concat(
        [
            response_rows(GROUND_TRUTH, [0.5, 0.6, 0.7], [1, 1, 1], cpu=10.0),
            response_rows("mma", [0.55, 0.58, 0.9], [1, 1, 1], cpu=0.5),  # same order
            response_rows("mma-nokin", [0.9, 0.6, 0.5], [1, 1, 1], cpu=0.25),  # reversed
            # uM-A's best (0.8) is not cohesive there, so it chooses 0.6 instead
            response_rows("submicro-kin", [0.5, 0.6, 0.95], [1, 1, 0.5], cpu=2.0),
        ]
    )
    out = design_study.agreement(table, min_one_group=0.95).set_index(["model", "scope"])
    assert list(out.reset_index().columns) == list(AGREEMENT_COLUMNS)
    assert list(out.index.get_level_values("model").unique()) == [
        "submicro-kin",
        "mma",
        "mma-nokin",
    ]
    same = out.loc[("mma", "controller.k_u")]
    assert same["spearman_md"] == pytest.approx(1.0) and same["spearman_mc"] == pytest.approx(1.0)
    assert same["best"] == same["best_ref"] == "controller.k_u=0.8" and same["same_best"]
    assert same["speedup"] == pytest.approx(20.0) and same["settings"] == 3
    # range 0.2 over a standard error of 0.02 / sqrt(4) = 0.01; uM-A's range is 0.35
    assert same["ref_range_se"] == pytest.approx(20.0)
    assert same["range_se"] == pytest.approx(35.0)
    reversed_ = out.loc[("mma-nokin", "controller.k_u")]
    assert reversed_["spearman_md"] == pytest.approx(-1.0)
    assert reversed_["best"] == "controller.k_u=0.4" and not reversed_["same_best"]
    cohesion = out.loc[("submicro-kin", "controller.k_u")]
    assert cohesion["spearman_md"] == pytest.approx(1.0)
    assert cohesion["best"] == BASE and not cohesion["same_best"]
    assert out.loc[("mma", "all"), "settings"] == 3


def test_agreement_leaves_out_what_a_parameter_does_not_reach():
    """uM-R runs K_u only; of the k_nav study it has the config's setting alone: no row."""
    nav = response_rows(GROUND_TRUTH, [0.6, 0.6, 0.5], [1, 1, 1], param="controller.k_nav")
    nav["setting"] = ["controller.k_nav=0.05", BASE, "controller.k_nav=0.2"]
    mmr_nav = response_rows("mmr-gmm", [0.7, 0.7, 0.7], param="controller.k_nav").iloc[[1]]
    table = pd.concat(
        [
            response_rows(GROUND_TRUTH, [0.5, 0.6, 0.7], [1, 1, 1]),
            nav,
            response_rows("mmr-gmm", [0.7, 0.7, 0.7]),  # flat: no ranking
            mmr_nav,
        ]
    )
    out = design_study.agreement(table, min_one_group=0.95)
    assert set(out["scope"]) == {"controller.k_u", "all"}
    flat = out.set_index("scope").loc["controller.k_u"]
    assert np.isnan(flat["spearman_md"])  # a constant response ranks nothing
    assert flat["best"] == "controller.k_u=0.4"  # the first of equals, uM-R has no cohesion


def test_no_cohesive_setting_chooses_none():
    rows = response_rows("mma", [0.5, 0.6, 0.7], [0.5, 0.9, 0.0])
    assert design_study.best_setting(rows, 0.95) is None
    assert design_study.best_setting(rows, 0.9) == BASE


def test_search_finds_the_best_cohesive_setting_and_runs_each_candidate_once():
    """M_d rises with x up to 0.9 and peaks at K_u = 0.6, but only x <= 0.5 keeps the flock
    together: the optimum (M_d 0.5) sits on the constraint, and the search gets within 0.005 of
    it (a search that minimised would not, though it records as many candidates)."""
    calls = []

    def evaluate(gains):
        x, y = gains["controller.k_nav"], gains["controller.k_u"]
        calls.append((x, y))
        return {
            "mc": 0.0,
            "md": x - (y - 0.6) ** 2,
            "one_group_fraction": 1.0 if x <= 0.5 else 0.5,
            "centroid_error": 0.1,
        }

    bounds = [
        {"name": "controller.k_nav", "low": 0.0, "high": 0.9},
        {"name": "controller.k_u", "low": 0.3, "high": 1.0},
    ]
    default = {"controller.k_nav": 0.1, "controller.k_u": 0.6}
    table = optimise.search(evaluate, bounds, default, 0.95, popsize=8, maxiter=30, seed=3)
    assert len(calls) == len(set(calls)) == len(table)
    first = table.iloc[0]
    assert first["default"] and first["controller.k_nav"] == 0.1 and first["controller.k_u"] == 0.6
    chosen = table[table["chosen"]]
    assert len(chosen) == 1 and chosen["feasible"].all()
    assert chosen["md"].iloc[0] == table.loc[table["feasible"], "md"].max()
    assert 0.495 < chosen["md"].iloc[0] <= 0.5 and chosen["controller.k_nav"].iloc[0] <= 0.5
    assert abs(chosen["controller.k_u"].iloc[0] - 0.6) < 0.05
    assert optimise.chosen_gains(table, "default") == default
    assert table.loc[~table["feasible"], "controller.k_nav"].gt(0.5).all()


def runs(md, groups, error=0.2):
    return pd.DataFrame(
        {"mc": -np.asarray(md), "md": md, "groups": groups, "centroid_error": error}
    )


def test_check_reports_the_difference_and_its_test():
    rng = np.random.default_rng(0)
    default = runs(0.5 + 0.01 * rng.standard_normal(80), np.ones(80))
    optimum = runs(0.6 + 0.01 * rng.standard_normal(80), np.ones(80), error=0.5)
    table = optimise.check(default, optimum, {"md": 0.12, "mc": -0.1, "one_group": 0.0})
    assert list(table.columns) == list(optimise.CHECK_COLUMNS)
    assert list(table["metric"]) == list(optimise.CHECK_METRICS)
    md = table.set_index("metric").loc["md"]
    assert md["difference"] == pytest.approx(optimum["md"].mean() - default["md"].mean())
    assert md["predicted_difference"] == 0.12 and md["p"] < 1e-6 and md["u"] == 80 * 80
    verdict, why = optimise.holds(table, alpha=0.05, min_one_group=0.95)
    assert verdict == optimise.HOLDS, why
    assert "80 of 80" in why and "tracking: centroid error 0.2 -> 0.5 (+0.3 m" in why
    # the same M_d gain, but the optimum's flock breaks apart in half the runs
    broken = runs(optimum["md"], np.r_[np.ones(40), 2 * np.ones(40)])
    verdict, why = optimise.holds(optimise.check(default, broken, {}), 0.05, 0.95)
    assert verdict == optimise.DOES_NOT_HOLD and "40 of 80" in why and "not cohesive" in why
    # one group in 20 of 20 runs: the Wilson interval (0.84, 1) cannot show 95 %
    few = optimise.check(default.iloc[:20], optimum.iloc[:20], {})
    assert few.set_index("metric").loc["one_group", "optimum_low"] == pytest.approx(0.839, abs=1e-3)
    verdict, why = optimise.holds(few, 0.05, 0.95)
    assert verdict == intervals.UNDECIDED and "undecided" in why
    # no gain at all
    verdict, why = optimise.holds(optimise.check(default, default, {}), 0.05, 0.95)
    assert verdict == optimise.DOES_NOT_HOLD and "+0 over the default" in why


def test_study_table_puts_each_run_set_under_the_parameters_that_reach_it():
    def part(model, setting, cpu):
        table = pd.DataFrame({"model": model, "setting": setting, "run": [0, 1], "k": 3})
        table[["mc", "md", "groups_start", "groups", "centroid_error"]] = 0.5
        return table, cpu

    parts = [part("submicro", s, 2.0) for s in design_study.study_settings(PARAMETERS, CONTROLLER)]
    parts += [part("mmr-gmm", s, 0.1) for s in ("controller.k_u=0.4", BASE, "controller.k_u=0.8")]
    study, cost = design_study.study_table(parts, design_study.study_rows(PARAMETERS, CONTROLLER))
    assert list(dict.fromkeys(study["parameter"])) == ["controller.k_u", "controller.k_nav"]
    sub_nav = study[(study["model"] == "submicro") & (study["parameter"] == "controller.k_nav")]
    assert sorted(set(sub_nav["value"])) == [0.05, 0.1]  # the config's runs under k_nav too
    assert set(study.loc[study["model"] == "mmr-gmm", "parameter"]) == {"controller.k_u"}
    resp = design_study.response(study, cost)
    assert list(resp.columns) == list(design_study.RESPONSE_COLUMNS)
    assert resp.loc[resp["model"] == "submicro", "cpu_s"].eq(2.0).all()
    assert len(resp) == 5 + 3


def test_one_run_more_or_less_on_the_edge_of_cohesion_is_judged_the_same_way():
    """One group in 18 and in 19 of 20 sub-uM runs, with the same M_d gain: the point estimate
    put the two on either side of 95 % ("does not hold" against "holds"), though one run of 20
    is within the noise of the other; both Wilson intervals straddle 0.95, so both are
    undecided at these runs."""
    rng = np.random.default_rng(1)
    default = runs(0.54 + 0.006 * rng.standard_normal(20), np.ones(20))
    gain = 0.64 + 0.05 * rng.standard_normal(20)
    verdicts = set()
    for splits in (1, 2):
        optimum = runs(gain, np.r_[np.ones(20 - splits), 2 * np.ones(splits)])
        verdict, why = optimise.holds(optimise.check(default, optimum, {}), 0.05, 0.95)
        verdicts.add(verdict)
        assert f"{20 - splits} of 20" in why
    assert verdicts == {intervals.UNDECIDED}


def test_the_optimiser_gives_the_same_candidates_under_one_and_two_threads(scenario):
    """uM-A's kernel runs its runs in parallel when numba has several threads (a job alone
    on the machine and one of `-j2` can differ there); every run owns its stream, so the
    search must not depend on it."""
    import numba

    scen = scenario.with_(n_steps=80, k_start=20)
    bounds = [
        {"name": "controller.k_u", "low": 0.3, "high": 1.0},
        {"name": "controller.k_nav", "low": 0.0, "high": 0.3},
    ]
    default = {"controller.k_u": 0.6, "controller.k_nav": 0.1}
    tables = []
    before = numba.get_num_threads()
    try:
        for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(threads)
            evaluate = optimise.evaluator("mma", scen, 8, 4, 5)
            tables.append(optimise.search(evaluate, bounds, default, 0.95, 2, 1, seed=9))
    finally:
        numba.set_num_threads(before)
    pd.testing.assert_frame_equal(tables[0], tables[1])
    assert len(tables[0]) > 1
