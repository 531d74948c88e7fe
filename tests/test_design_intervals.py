"""The design study's intervals and verdicts (flockpipe.design.intervals): each criterion on
inputs built to sit clearly above its threshold, clearly below it, and straddling it."""

import math

import numpy as np
import pandas as pd
import pytest

from flockpipe.design import intervals as di
from flockpipe.design import optimise, report
from flockpipe.design import study as design_study

# SPLITMARK
from flockpipe.design.study import BASE
from flockpipe.registry import GROUND_TRUTH


def test_critical_rho_is_the_one_sided_rank_test():
    """Five settings: P(rho = 1) = 1/120, P(rho >= 0.9) = 5/120 <= 0.05 < P(rho >= 0.8) =
    10/120; three settings never reach 5 % (P(rho = 1) = 1/6); nine need 0.6 (Zar's table)."""
    assert di.critical_rho(5, 0.05) == pytest.approx(0.9)
    assert di.critical_rho(5, 0.01) == pytest.approx(1.0)
    assert math.isinf(di.critical_rho(3, 0.05))
    assert di.critical_rho(9, 0.05) == pytest.approx(0.6)
    assert di.critical_rho(12, 0.05) == pytest.approx(0.497, abs=0.02)  # t approximation


@pytest.mark.parametrize(
    ("low", "high", "verdict"),
    [
        (0.92, 1.0, "above"),
        (0.1, 0.85, "below"),
        (0.7, 1.0, di.UNDECIDED),
        (np.nan, 1, di.UNDECIDED),
    ],
)
def test_interval_verdict_on_either_side_and_straddling(low, high, verdict):
    assert di.interval_verdict(low, high, 0.9, "above", "below") == verdict


@pytest.mark.parametrize(
    ("one_group", "runs", "verdict"),
    [
        (80, 80, di.COHESIVE),  # Wilson lower end 0.954
        (20, 20, di.UNDECIDED),  # 0.84: 20 runs cannot show 95 %
        (19, 20, di.UNDECIDED),
        (15, 20, di.NOT_COHESIVE),  # upper end 0.89
        (70, 80, di.NOT_COHESIVE),
    ],
)
def test_cohesion_verdict_from_the_wilson_interval(one_group, runs, verdict):
    low, high = di.cohesion_interval(one_group, runs, 0.95)
    assert 0 <= low <= one_group / runs <= high <= 1
    assert di.cohesion_verdict(one_group, runs, 0.95, 0.95) == verdict


@pytest.mark.parametrize(
    ("fraction", "verdict"),
    [(1.0, di.SAME), (0.96, di.SAME), (0.5, di.UNDECIDED), (0.01, di.DIFFERENT)],
)
def test_choice_verdict(fraction, verdict):
    assert di.choice_verdict(fraction, 0.05) == verdict


def matrix(means, noise, runs=20, seed=0):
    """M_d (settings, runs): the given means plus normal noise of std ``noise`` per run."""
    rng = np.random.default_rng(seed)
    return np.asarray(means)[:, None] + noise * rng.standard_normal((len(means), runs))


MEANS = [0.50, 0.55, 0.60, 0.65, 0.70]


def test_bootstrap_of_a_model_that_ranks_as_the_reference_does():
    own, ref = (matrix(MEANS, 0.005, seed=1), None), (matrix(MEANS, 0.005, seed=2), None)
    low, high, same = di.resampled_agreement(own, ref, 0.95, 500, 0.95, 7)
    assert low == high == pytest.approx(1.0) and same == 1.0
    assert di.interval_verdict(low, high, di.critical_rho(5, 0.05), "alike", "unlike") == "alike"
    # the same seed gives the same interval; another seed draws other resamples
    assert di.resampled_agreement(own, ref, 0.95, 500, 0.95, 7) == (low, high, same)


def test_bootstrap_of_a_model_that_reverses_the_ranking():
    own, ref = (matrix(MEANS[::-1], 0.005, seed=1), None), (matrix(MEANS, 0.005, seed=2), None)
    low, high, same = di.resampled_agreement(own, ref, 0.95, 500, 0.95, 7)
    assert high == pytest.approx(-1.0) and same == 0.0
    assert di.choice_verdict(same, 0.05) == di.DIFFERENT


def test_bootstrap_where_the_reference_cannot_tell_its_settings_apart():
    """The reference's settings are 0.01 apart with a run-to-run spread of 0.03 (a standard
    error of 0.0067 over 20 runs): its ranking and its best setting change from resample to
    resample, so neither verdict can be reached at these runs."""
    own = (matrix(MEANS, 0.005, seed=1), None)
    ref = (matrix([0.60, 0.61, 0.62, 0.63, 0.64], 0.03, seed=2), None)
    low, high, same = di.resampled_agreement(own, ref, 0.95, 500, 0.95, 7)
    assert low < di.critical_rho(5, 0.05) <= high
    assert di.interval_verdict(low, high, 0.9, "alike", "unlike") == di.UNDECIDED
    assert 0.05 < same < 0.95 and di.choice_verdict(same, 0.05) == di.UNDECIDED


def test_bootstrap_recomputes_cohesion_in_each_resample():
    """The best setting by M_d is one group in 18 of 20 runs of the model: in most resamples it
    is not cohesive at 95 %, so the model chooses the next one, as the reference does."""
    md = matrix(MEANS, 0.005, seed=1)
    one = np.ones_like(md, dtype=bool)
    one[-1, :2] = False  # 18 of 20 at the last setting
    ref_md = matrix(MEANS, 0.005, seed=2)
    ref_one = np.ones_like(md, dtype=bool)
    ref_one[-1, :10] = False  # the reference's last setting splits in half its runs
    _, _, same = di.resampled_agreement((md, one), (ref_md, ref_one), 0.95, 500, 0.95, 3)
    # the model keeps its last setting only in resamples that draw neither split run, where
    # 0 or 1 of 20 splits (at most 5 %): about P(at most one split run drawn) = 0.38
    assert 0.2 < 1 - same < 0.55
    _, _, same_all = di.resampled_agreement((md, None), (ref_md, ref_one), 0.95, 500, 0.95, 3)
    assert same_all == 0.0  # without cohesion the model always takes the last setting


def study(model_means, runs=20):
    """A design study table of sub-uM and uM-A over K_u 0.4 .. 0.8 (0.6 the config's)."""
    values = [0.4, 0.5, 0.6, 0.7, 0.8]
    tags = [BASE if v == 0.6 else design_study.setting_tag("controller.k_u", v) for v in values]
    parts = []
    for model, (means, noise) in model_means.items():
        md = matrix(means, noise, runs, seed=len(parts))
        for i, tag in enumerate(tags):
            table = pd.DataFrame({"model": model, "setting": tag, "run": np.arange(runs), "k": 3})
            table["mc"], table["md"] = -md[i], md[i]
            table[["groups_start", "groups", "centroid_error"]] = [1.0, 1.0, 0.2]
            parts.append((table, 1.0))
    rows = [("controller.k_u", v, t) for v, t in zip(values, tags, strict=True)]
    return design_study.study_table(parts, rows)


def test_judged_agreement_puts_intervals_beside_the_point_estimates():
    runs, cost = study(
        {GROUND_TRUTH: (MEANS, 0.005), "mma": (MEANS, 0.005), "mma-nokin": (MEANS[::-1], 0.005)}
    )
    response = design_study.response(runs, cost)
    out = design_study.judged_agreement(response, runs, 0.95, 300, 0.05, 2023).set_index("model")
    assert list(out.reset_index().columns) == list(design_study.JUDGED_AGREEMENT_COLUMNS)
    alike = out[out["scope"] == "controller.k_u"].loc["mma"]
    assert alike["spearman_md_low"] <= alike["spearman_md"] <= alike["spearman_md_high"]
    assert alike["ranking"] == di.RANKS_ALIKE and alike["same_best_verdict"] == di.SAME
    assert alike["rho_critical"] == pytest.approx(0.9) and alike["resamples"] == 300
    unlike = out[out["scope"] == "controller.k_u"].loc["mma-nokin"]
    assert unlike["ranking"] == di.RANKS_UNLIKE and unlike["same_best_verdict"] == di.DIFFERENT
    again = design_study.judged_agreement(response, runs, 0.95, 300, 0.05, 2023).set_index("model")
    pd.testing.assert_frame_equal(out, again)  # seeded


def test_resamples_without_a_ranking_are_left_out_of_the_interval():
    """Two runs a setting, the model's two runs equal at its first two settings and its scores
    discrete: some resamples leave all its means equal (no rho); the interval comes from the
    others instead of being lost."""
    own = (np.array([[0.5, 0.5], [0.5, 0.5], [0.5, 0.6]]), None)
    ref = (matrix([0.5, 0.6, 0.7], 0.005, runs=2, seed=2), None)
    low, high, _ = di.resampled_agreement(own, ref, 0.95, 400, 0.95, 1)
    assert np.isfinite(low) and np.isfinite(high) and low <= high <= 1


def test_summary_section_states_the_verdicts_with_their_uncertainty():
    runs_table, cost = study({GROUND_TRUTH: (MEANS, 0.005), "mma": (MEANS, 0.005)})
    agreement = design_study.judged_agreement(
        design_study.response(runs_table, cost), runs_table, 0.95, 200, 0.05, 1
    )
    rng = np.random.default_rng(4)
    default = pd.DataFrame(
        {"mc": -0.13, "md": 0.54 + 0.01 * rng.standard_normal(20), "groups": 1.0,
         "centroid_error": 0.58}
    )  # fmt: skip
    optimum = default.assign(md=default["md"] + 0.1, groups=[1.0] * 19 + [2.0], centroid_error=0.67)
    evaluations = pd.DataFrame(
        {
            "evaluation": [0, 1], "mc": [-0.13, -0.11], "md": [0.58, 0.70],
            "one_group_fraction": [1.0, 0.95], "centroid_error": [0.23, 0.81],
            "feasible": True, "chosen": [False, True], "default": [True, False],
            "controller.k_u": [0.6, 0.33], "controller.k_nav": [0.1, 0.02],
        }
    )  # fmt: skip
    check = optimise.check(default, optimum, optimise.predicted_differences(evaluations))
    context = {
        "n_robots": 20, "trajectory": "eight", "k": 3, "alpha": 0.05, "min_one_group": 0.95,
        "optimiser_model": "mma", "check_model": GROUND_TRUTH, "runs": "20 runs",
        "resamples": 200,
    }  # fmt: skip
    text = report.summary_section(agreement, check, evaluations, context)
    assert "ranks alike" in text and "200 resamples" in text
    assert f"**Whether the design found in µM-A holds in sub-µM is {di.UNDECIDED}**" in text
    assert "19 of 20 runs" in text and "centroid error 0.58 -> 0.67 (+0.09 m" in text
    assert "centroid 0.81 m from p_ref" in text
