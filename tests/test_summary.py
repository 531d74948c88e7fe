"""results/summary.md builds from small synthetic inputs, and judges each of the paper's claims
by its direction and magnitude tests on intervals: every claim is tried on per-run values (or
timings) that reproduce it, that fail its direction, that fail its magnitude and whose interval
straddles a threshold, with the verdict and the cause asserted."""

import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from summary_inputs import (
    MATCH_CASES,
    MATCH_CLAIMS,
    MATCH_REL,
    NS,
    REF_MEANS,
    TIGHT,
    alternating,
    block,
    comparisons,
    inputs,
    judge,
    kinematics_inputs,
    match_inputs,
    off_by,
    precision_inputs,
    row,
    saving_inputs,
    sensitivity_inputs,
    spaced,
    speedups,
)
from synthetic_runs import per_run_table

from flockpipe.analysis import markdown, stats, uncertainty
from flockpipe.analysis.metric_names import METRICS
from flockpipe.analysis.summary import claims, cost, document, verdicts
from flockpipe.analysis.summary.inputs import Inputs, Missing
from flockpipe.analysis.summary.verdicts import (
    DIFFERS,
    NOT_AVAILABLE,
    NOT_COMPARABLE,
    NOT_REPRODUCED,
    REPRODUCED,
    UNDECIDED,
)
from flockpipe.registry import label, paper_speedups

CLAIM_NAMES = [
    "kinematics-significant",
    "kinematics-cost",
    "nonlinear-in-n",
    "table1-trends",
    "mma-matches",
    "calibrated-match",
    "geometric-similar",
    "mmr-precision",
    "submicro-scales-badly",
    "kinematic-mode-gain",
    "mma-one-order",
    "mmr-further",
    "mmc-four-orders",
    "k-sensitivity",
]
BEYOND_NAMES = ["meanfield", "lattice-md"]


def verdict(inp, name):
    """(status, cause) of the claim called ``name``."""
    v = judge(inp, name)
    return v.status, v.cause


def shape(text):
    """``text`` with every bracketed interval '[lo, hi]' written '[…]': the bounds of a
    bootstrap are asserted through the decisions they give, the words and points whole."""
    return re.sub(r"\[[^\[\]]*\]", "[…]", text)


def at_scales(inp, name):
    """The 'at ½ / 2x tolerance' cell of the claim called ``name``."""
    return row(inp, name)["at ½ / 2x tolerance"]


def every_model_inputs(**kw):
    """Synthetic runs of every model (uM-R (GMM) widest; one robot of sub-uM and uM-A scored
    too), the kinematics and sensitivity tests derived from them, and the paper's Table 3 (uM-A
    without kinematics 25 % cheaper) as our speed-ups with a 1 % spread."""
    models = {
        "submicro": 0.0,
        "submicro-kin": 0.0,
        "mma": 0.01,
        "mma-nokin": 0.03,
        "mmr-gmm": 0.2,
        "mmr-lattice": 0.05,
        "mmc-recorded": 0.02,
        "mmc-geometric": 0.04,
        "meanfield": 0.02,
    }
    runs = per_run_table(models, ns=NS, sens_n=20, n_runs=12, sd=0.005, sd_of={"mmr-gmm": 0.05})
    rng = np.random.default_rng(1)
    spatial = runs["model"].isin(["submicro", "mma"])
    for m in ("mc", "md"):
        runs[f"{m}_robot"] = np.where(spatial, runs[m] + rng.normal(0, 0.01, len(runs)), np.nan)
    errors = stats.model_errors(runs)
    table3 = {(m, n): float(v) for m, by_n in paper_speedups().items() for n, v in by_n.items()}
    table3 |= {("mma-nokin", n): v / 0.75 for (m, n), v in table3.items() if m == "mma"}
    kw.setdefault(
        "paper_claims",
        pd.concat(
            [
                table1_claims("nonlinear-in-n", [(0.8, 0.6, 0.9)] * 4, threshold=1 / 3),
                table1_claims("table1-trends", [(0.9, 0.85, 0.95)] * 4, threshold=0.829),
            ],
            ignore_index=True,
        ),
    )
    return Inputs(
        errors=errors,
        kinematics=stats.kinematics_test(runs),
        speedups=speedups(table3),
        sensitivity=stats.sensitivity(errors, 20, [3, 5, 19]),
        models=list(models),
        runs=runs,
        resamples=300,
        **kw,
    )


# --- the claims ------------------------------------------------------------------------------


def test_claims_are_built_per_call_with_their_quotes_and_models():
    """claims() builds a new table at each call (no table at import), one claim per name; each
    quotes its sentence, names its models and states both criteria."""
    first, second = claims.claims(), claims.claims()
    assert [c.name for c in first] == CLAIM_NAMES
    assert [c.name for c in claims.beyond_the_paper()] == BEYOND_NAMES
    assert first[0] is not second[0]
    for c in first + claims.beyond_the_paper():
        assert c.quote and all(len(q) > 20 for q in c.quote), c.name
        assert c.models and c.direction and c.magnitude, c.name
        assert (c.measure is None) == bool(c.not_comparable), c.name


def test_section6_claims_concern_the_gmm_and_recorded_variants():
    """Section 6's uM-R is the GMM variant and its uM-C the recorded one: the lattice and the
    geometric variants are rivals of no Section 6 claim (only of 'geometric reasoning')."""
    for c in claims.claims():
        if c.name != "geometric-similar":
            assert not {"mmr-lattice", "mmc-geometric", "meanfield"} & set(c.models), c.name


FOLLOWS = (
    "(Spearman rho over every N above 0, bootstrap over runs; a reference flat within the "
    "tolerance gives no direction)"
)
WITHIN = "(each N's bootstrap interval inside the band)"
# The text cells of each claim's row in results/summary.md: the section its sentence stands in,
# the sentence as the paper prints it (its math as text, µM-A for $\mu M-A$), the models by
# their labels and the two criteria.
CLAIM_TEXT = {
    "kinematics-significant": (
        "3.2",
        "“the impact of accurately simulating kinematics for this case study is statistically "
        "significant, [...] even though the discrepancy between the submicroscopic model and µM-A "
        "is larger than this difference”",
        "µM-A, µM-A (no kin), sub-µM",
        "µM-A with vs without kinematics: Mann-Whitney p < alpha on M_c at one N at least",
        "|µM-A - sub-µM| - |µM-A (no kin) - µM-A| on M_c, its bootstrap interval above 0, for "
        "most N",
    ),
    "kinematics-cost": (
        "3.2",
        "“the kinematics could be omitted, resulting in a ~25% reduction of the computational "
        "cost in our implementation”",
        "µM-A, µM-A (no kin)",
        "mean over N of 1 - t(no kin)/t(kin) above 0, its timing spread included",
        "that mean's interval within 15-35 %",
    ),
    "nonlinear-in-n": (
        "4.2.1",
        "“given the spatiality, respectively, non well-mixedness of the system, the transition "
        "probabilities change non-linearly with the number of robots N, as illustrated by Table 1”",
        "µM-A, µM-C (recorded)",
        "each row of our Table 1 bends over N: the curvature |s_lo - s_hi| / (|s_lo| + |s_hi|) of "
        "its slopes over the smaller and the larger N above 1/3 (slopes differing by a factor of "
        "2), interval included, for most transitions",
        "– (a shape, not a size)",
    ),
    "table1-trends": (
        "4.2",
        "“Table 1 reports the probabilities obtained for different numbers of robots”",
        "µM-A, µM-C (recorded)",
        "each row of our Table 1 ranks over N as the paper's: Spearman's rho above the value "
        "unrelated orders reach with probability alpha (0.829 at six N), interval included, for "
        "most transitions",
        "– (ratios ours / paper's are shown, not judged: two implementations)",
    ),
    "mma-matches": (
        "6",
        "“the µM-A matches well with the submicroscopic simulator for both metrics”",
        "µM-A, sub-µM",
        f"on M_c and M_d, µM-A's means rank over N as sub-µM's {FOLLOWS}",
        f"(µM-A - sub-µM) / sub-µM within the tolerance at every N, on M_c and M_d {WITHIN}",
    ),
    "calibrated-match": (
        "6",
        "“both calibrated models, µM-R and µM-C, closely match the calibration baseline”",
        "µM-R (GMM), µM-C (recorded), µM-A",
        "µM-R (GMM) on M_c and M_d, µM-C (recorded) on M_d: means rank over N as µM-A's " + FOLLOWS,
        f"(model - µM-A) / µM-A within the tolerance at every N {WITHIN}",
    ),
    "geometric-similar": (
        "4.2.1, 5.2.2, 6",
        "“using geometrical reasoning results in similar performances”",
        "µM-R (lattice), µM-C (geometric), µM-A",
        "µM-R (lattice) on M_c (Figure 13), µM-C (geometric) on M_d (Figure 8): means rank over "
        f"N as µM-A's {FOLLOWS}",
        f"(model - µM-A) / µM-A within the tolerance at every N {WITHIN}",
    ),
    "mmr-precision": (
        "6",
        "“µM-R includes a significant standard deviation” … "
        "“µM-R has the highest standard deviation”",
        "µM-R (GMM), sub-µM, µM-A, µM-C (recorded)",
        "µM-R (GMM)'s std over runs above that of one robot of sub-µM and of µM-A (scored as eq. "
        "14 scores µM-R's robot; µM-C has none): the std ratio's bootstrap interval above 1 "
        "against the widest, in most (N, metric) cases",
        "its variance above that one's, one-sided F-test p < alpha, in most cases",
    ),
    "submicro-scales-badly": (
        "6",
        "“as soon as robot numbers increase, a submicroscopic simulation cannot provide a high "
        "amount of speedup”",
        "sub-µM",
        "sub-µM's speed-up falls at each step to a larger N (the ratio's spread below 1), at "
        "most steps",
        "below x 10 (one order of magnitude) for most N above the smallest",
    ),
    "kinematic-mode-gain": (
        "6",
        "“When using kinematic mode instead of full physics, a slight computational gain can be "
        "observed.”",
        "sub-µM (kin), sub-µM",
        "sub-µM (kin) faster than sub-µM for most N",
        "less than 1.5x faster for most N",
    ),
    "mma-one-order": (
        "6",
        "“Using a custom µM-A results in an increased speedup by one order of magnitude”",
        "µM-A, sub-µM",
        "µM-A faster than sub-µM for most N",
        "µM-A / sub-µM speed-up in 10^0.5-10^1.5 for most N",
    ),
    "mmr-further": (
        "6",
        "“with µM-R increasing it further with an even more significant impact for larger "
        "numbers of robots”",
        "µM-R (GMM), µM-A",
        "µM-R (GMM) faster than µM-A for most N",
        "µM-R (GMM) / µM-A speed-up grows from the smallest to the largest N by 10^0.5 (x 3.16) "
        "at least (Table 3: x 17)",
    ),
    "mmc-four-orders": (
        "6",
        "“The most extreme speedups of four orders of magnitude are achieved by the µM-C.”",
        "µM-C (recorded), sub-µM, sub-µM (kin), µM-A, µM-R (GMM)",
        "µM-C (recorded) has the largest speed-up of Table 3's models for most N",
        "its speed-up in 10^3.5-10^4.5 for most N",
    ),
    "k-sensitivity": (
        "6",
        "“No significant impact on the accuracy of the modeling can be observed, with the "
        "exception of µM-R.”",
        "µM-R (GMM), µM-A, µM-C (recorded)",
        "at the sensitivity N, µM-R (GMM)'s |relative error| grows from the smallest to the "
        "largest k more than µM-A's and µM-C (recorded)'s (interval of the difference above 0), "
        "in most (N, metric) cases",
        "µM-A's and µM-C (recorded)'s growth below the tolerance, µM-R (GMM)'s above it, in most "
        "cases",
    ),
    "meanfield": (
        "6 (not derived there)",
        "“Given the linearity of the µM-C model in our scenario, a macroscopic version of it can "
        "be derived easily.”",
        "mean field, µM-C (recorded)",
        f"on M_d, the mean field's means rank over N as µM-C (recorded)'s {FOLLOWS}",
        "(mean field - µM-C (recorded)) / µM-C (recorded) within the tolerance at every N",
    ),
    "lattice-md": (
        "5.2.2 (M_c only there)",
        "“Figure 13 shows the resulting performance for µM-R using a Gaussian noise with σ = 0.2 "
        "in comparison to µM-A”",
        "µM-R (lattice), µM-A",
        f"on M_d, µM-R (lattice)'s means rank over N as µM-A's {FOLLOWS}",
        "(µM-R (lattice) - µM-A) / µM-A within the tolerance at every N",
    ),
}
TEXT_COLUMNS = ["section", "the paper says", "models", "direction test", "magnitude test"]


@pytest.mark.parametrize("name", CLAIM_NAMES + BEYOND_NAMES)
def test_a_claims_row_states_its_section_sentence_models_and_criteria(name):
    """The section, the quoted sentence, the models and both criteria of a claim's row (in
    results/summary.md, whatever its verdict) are the ones of CLAIM_TEXT."""
    r = row(inputs(), name)
    assert r["claim"] == name
    assert tuple(r[TEXT_COLUMNS]) == CLAIM_TEXT[name]


def test_the_criteria_state_the_thresholds_their_tests_use():
    """The numbers in the criteria text are the constants the measures compare with."""
    text = {c.name: f"{c.direction} / {c.magnitude}" for c in claims.claims()}
    low, high = cost.SAVING_WITHOUT_KINEMATICS
    assert f"within {100 * low:.0f}-{100 * high:.0f} %" in text["kinematics-cost"]
    assert f"below x {cost.HIGH_SPEEDUP:.0f} " in text["submicro-scales-badly"]
    assert f"(x {cost.MMR_GAIN_GROWTH:.3g})" in text["mmr-further"]
    for name, orders in (("mma-one-order", 1), ("mmc-four-orders", 4)):
        lo, hi = (f"10^{np.log10(b):g}" for b in cost.orders_of_magnitude(orders))
        assert f"in {lo}-{hi} for most N" in text[name]


# --- a verdict from its two tests --------------------------------------------------------------


def stub_claim(direction, magnitude):
    """A claim whose measure returns findings that hold as ``direction`` and ``magnitude`` say
    (True, False or None), each with its cause and interval."""

    def measure(inp):
        return (
            verdicts.Finding(direction, "d-evidence", "d-cause", "d-interval"),
            verdicts.Finding(magnitude, "m-evidence", "m-cause", "m-interval"),
        )

    return verdicts.Claim("stub", "6", ("a sentence of the paper",), ("mma",), "d", "m", measure)


@pytest.mark.parametrize(
    "direction, magnitude, expected",
    [
        (True, True, (REPRODUCED, "–", "m-interval")),
        (True, False, (DIFFERS, "m-cause", "m-interval")),
        (True, None, (UNDECIDED, "magnitude undecided: m-cause", "m-interval")),
        (False, True, (NOT_REPRODUCED, "d-cause", "d-interval")),
        (False, None, (NOT_REPRODUCED, "d-cause", "d-interval")),
        (None, True, (UNDECIDED, "direction undecided: d-cause", "d-interval")),
        (None, False, (UNDECIDED, "direction undecided: d-cause", "d-interval")),
    ],
)
def test_the_direction_decides_first_an_undecided_test_is_undecided(direction, magnitude, expected):
    """A failing direction is not reproduced whatever the magnitude; an undecided direction is
    undecided at these runs whatever the magnitude; then the magnitude decides."""
    v = stub_claim(direction, magnitude).judge(inputs())
    assert (v.status, v.cause, v.interval) == expected
    assert v.evidence == "direction: d-evidence; magnitude: m-evidence"


def test_a_missing_input_is_not_available_and_a_not_comparable_claim_is_not_measured():
    def missing(inp):
        raise Missing("needs the moon")

    claim = replace(stub_claim(True, True), measure=missing)
    assert claim.judge(inputs()) == verdicts.Verdict(NOT_AVAILABLE, "needs the moon", "–")
    odd = replace(claim, not_comparable="not comparable: apples and pears")
    assert odd.judge(inputs()) == verdicts.Verdict(
        NOT_COMPARABLE, "not comparable: apples and pears", "–"
    )


def test_the_kinematic_mode_claim_is_not_comparable():
    """Whatever the timings (here a gain of 30x, then none): the reason names the simulator."""
    for kin in (30.0, 1.0):
        speed = {("submicro", n): 1.0 for n in NS} | {("submicro-kin", n): kin for n in NS}
        r = row(inputs(speed=speed), "kinematic-mode-gain")
        assert r["verdict"] == NOT_COMPARABLE
        assert r["cause"] == claims.KINEMATIC_MODE_NOT_COMPARABLE
        assert r["at ½ / 2x tolerance"] == f"{NOT_COMPARABLE} / {NOT_COMPARABLE}"
        assert (r["interval"], r["evidence"]) == ("–", "–")
    assert "without MuJoCo" in claims.KINEMATIC_MODE_NOT_COMPARABLE


# --- Section 6: accuracy ---------------------------------------------------------------------


def wide(rel_spread):
    """A half-width per N of ``rel_spread`` times the references' means."""
    return {n: rel_spread * m for n, m in REF_MEANS.items()}


@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_match_reproduced(claim, model, ref, metric):
    """Every model 5 % off its reference at every N, rising with it: reproduced, at half and
    twice the tolerance too; the far-off rows of another trajectory and another k are not
    read."""
    inp = match_inputs(claim)
    assert verdict(inp, claim) == (REPRODUCED, "–")
    assert at_scales(inp, claim) == f"{REPRODUCED} / {REPRODUCED}"


@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_match_direction_fails_when_the_model_runs_the_other_way(claim, model, ref, metric):
    """Direction: the model's means fall over N while its reference's rise (rho = -1)."""
    falling = off_by(MATCH_REL, dict(zip(NS, [REF_MEANS[n] for n in NS][::-1], strict=True)))
    inp = match_inputs(claim, (model, ref, metric), falling)
    m = METRICS[metric].name
    assert verdict(inp, claim) == (
        NOT_REPRODUCED,
        f"{label(model)}'s {m} does not rank over N as {label(ref)}'s (Spearman rho -1 [-1, -1], "
        "95 % bootstrap over runs)",
    )


@pytest.mark.parametrize(
    "rel, spread, status, word",
    [(0.5, 0.01, DIFFERS, "misses"), (0.15, 0.25, UNDECIDED, "undecided")],
    ids=["misses", "straddles"],
)
@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_match_magnitude_off_the_band(claim, model, ref, metric, rel, spread, status, word):
    """Magnitude: 50 % off at every N with tight runs misses the 20 % band at every N (the
    magnitude differs); 15 % off with runs spread +-25 % straddles it at every N (undecided)."""
    inp = match_inputs(claim, (model, ref, metric), off_by(rel), wide(spread))
    per_n = ", ".join(
        f"N = {n} {word} by {markdown.pct(rel)} […] ({markdown.fmt(m * (1 + rel))} vs "
        f"{markdown.fmt(m)})"
        for n, m in REF_MEANS.items()
    )
    undecided = "magnitude undecided: " if status == UNDECIDED else ""
    m, a, b = METRICS[metric].name, label(model), label(ref)
    status_, cause = verdict(inp, claim)
    assert status_ == status
    assert shape(cause) == f"{undecided}{a} vs {b} on {m} (tolerance +-20 %): {per_n}"
    if status == DIFFERS:
        assert "(1.5 vs 1), N = 10 misses by 50 % [" in cause


def test_match_undecided_direction_when_the_model_is_flat_within_its_spread():
    """Direction: uM-A's M_c nearly flat over N (1.5, 1.52, 1.48) with runs +-0.5 while sub-uM's
    rises: rho is -0.5 and its interval over runs covers every order."""
    inp = match_inputs("mma-matches", ("mma", "submicro", "mc"), {4: 1.5, 10: 1.52, 20: 1.48}, 0.5)
    assert verdict(inp, "mma-matches") == (
        UNDECIDED,
        "direction undecided: µM-A's M_c does not rank over N as sub-µM's (Spearman rho -0.5 "
        "[-1, 1], 95 % bootstrap over runs)",
    )


@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_a_15_percent_error_matches_at_20_and_40_percent_not_at_10(claim, model, ref, metric):
    """The tolerance column: 15 % off (tight runs) reproduces at the tolerance 0.2 and at twice
    it, and differs in magnitude at half of it."""
    inp = match_inputs(claim, (model, ref, metric), off_by(0.15))
    assert verdict(inp, claim) == (REPRODUCED, "–")
    assert at_scales(inp, claim) == f"{DIFFERS} / {REPRODUCED}"
    assert verdict(replace(inp, tolerance=0.1), claim)[0] == DIFFERS
    assert verdict(replace(inp, tolerance=0.4), claim)[0] == REPRODUCED


def test_a_reference_flat_within_the_tolerance_gives_no_direction():
    """sub-uM's M_c moving over N by 0.15 around 1.08 (within 20 % of its mean, not within 10 %):
    uM-A running the other way is not held to follow it at the tolerance 0.2, but is at 0.1."""
    flat = {4: 1.0, 10: 1.15, 20: 1.1}
    against = {4: 1.1, 10: 1.0, 20: 1.05}
    inp = match_inputs("mma-matches", ("mma", "submicro", "mc"), against, ref_means=flat)
    assert verdict(inp, "mma-matches") == (REPRODUCED, "–")
    assert "sub-µM flat within the tolerance" in judge(inp, "mma-matches").evidence
    half = replace(inp, tolerance=0.1)
    assert verdict(half, "mma-matches")[0] == NOT_REPRODUCED


def test_match_needs_two_n_for_a_trend():
    one_n = [block(m, 4, mc=spaced(1.0), md=spaced(2.0)) for m in ("mma", "submicro")]
    assert verdict(inputs(one_n), "mma-matches") == (
        NOT_AVAILABLE,
        "needs µM-A and sub-µM at two N at least",
    )


def test_match_not_available_without_a_common_n():
    apart = [block("mmr-lattice", 4, md=spaced(1.0)), block("mma", 10, md=spaced(1.0))]
    assert verdict(inputs(apart), "lattice-md") == (
        NOT_AVAILABLE,
        "no N with both µM-R (lattice) and µM-A",
    )


def test_match_not_available_names_every_missing_model():
    """Each pair without per-run values is named, '; '-joined; a model with runs at another k
    only is named with the trajectory and k looked for."""
    runs = [block("mmr-gmm", n, mc=spaced(1.0), md=spaced(1.0)) for n in NS]
    runs += [block("mma", n, k=5, mc=spaced(1.0), md=spaced(1.0)) for n in NS]
    assert verdict(inputs(runs), "calibrated-match") == (
        NOT_AVAILABLE,
        "no per-run µM-A results on M_c (eight, k = 3); "
        "no per-run µM-A results on M_d (eight, k = 3); "
        "no per-run µM-C (recorded) results on M_d",
    )


# --- Section 3.2: kinematics -----------------------------------------------------------------


def test_kinematics_significant_reproduced():
    """uM-A moves by 0.02 without kinematics (runs apart: p = 1.83e-4 at each N) and misses
    sub-uM by 0.5: significant, and smaller than the miss."""
    inp = kinematics_inputs()
    assert verdict(inp, "kinematics-significant") == (REPRODUCED, "–")
    assert at_scales(inp, "kinematics-significant") == f"{REPRODUCED} / {REPRODUCED}"


def test_kinematics_not_significant():
    """Direction: the same runs with and without kinematics give p = 1 at every N."""
    per_n = ", ".join(
        f"N = {n}: p = 1, no kin - kin 0 m = 0 std over runs (10 and 10 runs)" for n in NS
    )
    assert verdict(kinematics_inputs(kin=0.0), "kinematics-significant") == (
        NOT_REPRODUCED,
        f"µM-A with and without kinematics do not differ significantly on M_c at any N: {per_n}",
    )


def test_kinematics_read_on_the_main_trajectory_and_k():
    """Significant shifts on another trajectory and at another k (their rows first) do not make
    the main one's significant."""
    inp = kinematics_inputs(kin=0.0)
    kin = inp.kinematics
    other = [kin.assign(traj="static", p=1e-4), kin.assign(k=5, p=1e-4), kin]
    wider = replace(inp, kinematics=pd.concat(other, ignore_index=True))
    assert verdict(wider, "kinematics-significant")[0] == NOT_REPRODUCED


def test_kinematics_significant_at_one_n_is_enough():
    """A shift at N = 10 only (none at N = 4, 20): significant at one N, the direction holds."""
    inp = kinematics_inputs(kin={4: 0.0, 10: 0.02, 20: 0.0})
    assert verdict(inp, "kinematics-significant") == (REPRODUCED, "–")
    assert "p(M_c) < 0.05 at 1 of 3 N" in judge(inp, "kinematics-significant").evidence


def test_kinematics_larger_than_the_model_gap():
    """Magnitude: the kinematics' 0.02 exceeds uM-A's miss of sub-uM (0.01) at every N."""
    assert verdict(kinematics_inputs(gap=0.01), "kinematics-significant") == (
        DIFFERS,
        "the kinematics change M_c by no less than µM-A misses sub-µM at N = 4, N = 10, N = 20 "
        "(0 hold, 3 fail, 0 undecided of 3)",
    )


def test_kinematics_smaller_than_the_gap_for_most_n():
    """Magnitude 'for most N': smaller at N = 4 and 10, larger at N = 20: it holds."""
    inp = kinematics_inputs(gap={4: 0.5, 10: 0.5, 20: 0.01})
    assert verdict(inp, "kinematics-significant") == (REPRODUCED, "–")


def test_kinematics_undecided_when_the_gap_is_as_large_within_its_spread():
    """Magnitude: uM-A misses sub-uM by 0.02, as much as the kinematics move it, with sub-uM's
    runs +-0.1: every N's interval of the difference straddles 0."""
    inp = kinematics_inputs(gap=0.02, gap_spread=0.1)
    assert verdict(inp, "kinematics-significant") == (
        UNDECIDED,
        "magnitude undecided: the kinematics change M_c by no less than µM-A misses sub-µM at "
        "N = 4, N = 10, N = 20 (0 hold, 0 fail, 3 undecided of 3)",
    )


@pytest.mark.parametrize(
    "blocks, cause",
    [
        ([], "needs µM-A with and without kinematics"),
        (
            [block(m, 4, mc=spaced(1.0)) for m in ("mma", "mma-nokin")],
            "no per-run sub-µM results on M_c",
        ),
        (
            [block(m, 4, mc=spaced(1.0)) for m in ("mma", "mma-nokin")]
            + [block("submicro", 10, mc=spaced(1.0)), block("mma", 10, mc=spaced(1.0))],
            "needs µM-A with and without kinematics and sub-µM at a common N",
        ),
    ],
    ids=["no-kinematics", "no-sub-uM", "no-common-n"],
)
def test_kinematics_not_available(blocks, cause):
    assert verdict(inputs(blocks), "kinematics-significant") == (NOT_AVAILABLE, cause)


# --- Section 3.2: the cost of kinematics -----------------------------------------------------


def test_omitting_kinematics_saves_25_percent():
    """uM-A at x 750 with, x 1000 without kinematics (timings +-1 %): 25 % saved."""
    inp = saving_inputs(750.0)
    assert verdict(inp, "kinematics-cost") == (REPRODUCED, "–")
    assert judge(inp, "kinematics-cost").interval == "mean saving 25 % [23.5 %, 26.5 %]"


def test_omitting_kinematics_costs_more():
    """Direction: x 1100 with kinematics against x 1000 without: 10 % dearer without."""
    assert verdict(saving_inputs(1100.0), "kinematics-cost") == (
        NOT_REPRODUCED,
        "omitting kinematics does not make µM-A cheaper on average: mean saving -10 % "
        "[-12.2 %, -7.82 %]",
    )


def test_omitting_kinematics_saves_too_much():
    """Magnitude: 50 % saved is not ~25 %."""
    assert verdict(saving_inputs(500.0), "kinematics-cost") == (
        DIFFERS,
        "omitting kinematics saves 50 % [49 %, 51 %] on average, against the paper's ~25 % "
        "(15 %-35 %)",
    )


@pytest.mark.parametrize(
    "kin, cause",
    [
        # 75 % of the time, but the timings with kinematics spread from x 500 to x 1000
        (
            (750.0, 500.0, 1000.0),
            "direction undecided: omitting kinematics does not make µM-A cheaper on average: "
            "mean saving 25 % [-1.01 %, 50.5 %]",
        ),
        # the direction holds, but the saving's spread straddles 35 %
        (
            (750.0, 600.0, 800.0),
            "magnitude undecided: omitting kinematics saves 25 % [19.2 %, 40.6 %] on average, "
            "against the paper's ~25 % (15 %-35 %)",
        ),
        # timed once: no spread, no interval
        (
            (750.0, None, None),
            "direction undecided: omitting kinematics does not make µM-A cheaper on average: "
            "mean saving 25 % [–, –]",
        ),
    ],
    ids=["direction", "magnitude", "timed-once"],
)
def test_the_saving_is_undecided_within_the_timings_spread(kin, cause):
    assert verdict(saving_inputs(kin), "kinematics-cost") == (UNDECIDED, cause)


def test_the_saving_is_judged_from_the_interleaved_batches_where_they_exist():
    """Table 3's separate jobs say omitting kinematics costs 10 % more; the batches of one job,
    A B alternating, say it saves 25 % +- 1 %: the batches decide, and the evidence says so."""
    inp = saving_inputs(1100.0)
    rows = [
        {"model": m, "n": n, "batch": b, "order": 0, "runs": 4, "cpu_s": t * (1 + 0.01 * (-1) ** b),
         "wall_s": t}
        for n in (4, 10)
        for m, t in (("mma", 1.0), ("mma-nokin", 0.75))
        for b in range(6)
    ]  # fmt: skip
    inp = replace(inp, kinematics_timing=pd.DataFrame(rows))
    assert verdict(inp, "kinematics-cost") == (REPRODUCED, "–")
    assert judge(inp, "kinematics-cost").interval.startswith("mean saving 25 % [")
    assert "one job, alternating batches" in judge(inp, "kinematics-cost").evidence
    one_batch = replace(inp, kinematics_timing=pd.DataFrame(rows).query("batch == 0"))
    assert verdict(one_batch, "kinematics-cost")[0] == NOT_REPRODUCED  # falls back to Table 3


def test_the_saving_needs_both_timings():
    assert verdict(inputs(speed={("mma", 4): 1.0}), "kinematics-cost") == (
        NOT_AVAILABLE,
        "needs the speed-ups of µM-A (no kin)",
    )


# --- Section 6: precision --------------------------------------------------------------------


def test_mmr_spreads_most():
    """uM-R (GMM)'s runs spread 10x one robot's of sub-uM and uM-A at every (N, metric): wider
    and significantly so (uM-C (recorded), wider still, is not compared)."""
    inp = precision_inputs(0.5, 0.05)
    assert verdict(inp, "mmr-precision") == (REPRODUCED, "–")
    assert judge(inp, "mmr-precision").evidence.count("= 10 [") == 6


def test_mmr_spreads_least():
    """Direction: uM-R (GMM)'s runs spread a tenth of one robot's."""
    assert verdict(precision_inputs(0.05, 0.5), "mmr-precision") == (
        NOT_REPRODUCED,
        "µM-R (GMM) does not spread more than one robot of its rivals in most cases "
        "(0 hold, 6 fail, 0 undecided of 6)",
    )


def test_mmr_wider_but_not_significantly():
    """Magnitude: two-point runs (20 each) with a std ratio of 1.2: the bootstrap interval of
    the ratio lies above 1, the F-test's p (0.22) is not below alpha."""
    inp = precision_inputs(0.12, 0.1, alternating, n_runs=20)
    assert verdict(inp, "mmr-precision") == (
        DIFFERS,
        "µM-R (GMM)'s variance is not significantly above one robot's in most cases "
        "(0 hold, 6 fail, 0 undecided of 6)",
    )


def test_mmr_spread_undecided_when_as_wide_as_one_robot():
    """Direction: the same spread as one robot's: every case's std ratio interval straddles 1."""
    assert verdict(precision_inputs(0.1, 0.1), "mmr-precision") == (
        UNDECIDED,
        "direction undecided: µM-R (GMM) does not spread more than one robot of its rivals in "
        "most cases (0 hold, 0 fail, 6 undecided of 6)",
    )


def test_mmr_is_compared_with_the_widest_robot():
    """Against one robot of sub-uM spread as wide as uM-R (GMM) and one of uM-A far narrower,
    the wider one decides: undecided, not reproduced against uM-A alone."""
    inp = precision_inputs(0.1, 0.1, rivals=("submicro",))
    narrow = precision_inputs(0.1, 0.01, rivals=("mma",))
    both = replace(inp, runs=pd.concat([inp.runs, narrow.runs[narrow.runs["model"] == "mma"]]))
    assert verdict(narrow, "mmr-precision")[0] == REPRODUCED
    assert verdict(both, "mmr-precision")[0] == UNDECIDED
    assert "one robot of sub-µM" in judge(both, "mmr-precision").evidence


def test_precision_needs_one_robot_of_a_rival():
    """Without the one-robot columns (mc_robot, md_robot) of sub-uM or uM-A, no case."""
    runs = [block("mmr-gmm", n, mc=spaced(1.0, 0.5), md=spaced(1.0, 0.5)) for n in NS]
    runs += [block("mma", n, mc=spaced(1.0), md=spaced(1.0)) for n in NS]
    runs += [block("mmc-recorded", n, md=spaced(1.0)) for n in NS]
    assert verdict(inputs(runs), "mmr-precision") == (
        NOT_AVAILABLE,
        "needs µM-R (GMM) and one robot of sub-µM or µM-A (mc_robot, md_robot)",
    )
    without_columns = inputs(runs)
    without_columns = replace(
        without_columns, runs=without_columns.runs.drop(columns=["mc_robot", "md_robot"])
    )
    assert verdict(without_columns, "mmr-precision")[0] == NOT_AVAILABLE


# --- Section 6: sensitivity to k -------------------------------------------------------------

UNAFFECTED = {"mma": 0.02, "mmc-recorded": 0.02}


def test_sensitivity_reproduced():
    """uM-R (GMM) 50 % off uM-A at k = 19 (on it at k = 3), uM-A and uM-C (recorded) 2 % off
    their references: only uM-R (GMM) degrades, beyond the tolerance."""
    inp = sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED)
    assert verdict(inp, "k-sensitivity") == (REPRODUCED, "–")
    assert at_scales(inp, "k-sensitivity") == f"{REPRODUCED} / {REPRODUCED}"


def test_sensitivity_another_model_degrades_most():
    """Direction: uM-A's error grows by 50 %, uM-R (GMM)'s by 2 %."""
    inp = sensitivity_inputs({"mmr-gmm": 0.02, "mma": 0.5, "mmc-recorded": 0.02})
    assert verdict(inp, "k-sensitivity") == (
        NOT_REPRODUCED,
        "µM-R (GMM)'s error does not grow with k more than the others' (0 hold, 2 fail, "
        "0 undecided of 2; at N = 20 M_c, N = 20 M_d)",
    )


def test_sensitivity_mmr_degrades_most_but_within_the_tolerance():
    """Magnitude: uM-R (GMM)'s error grows by 15 %, the others' by 2 %: within the tolerance
    0.2 and twice it (magnitude differs), beyond half of it (reproduced)."""
    inp = sensitivity_inputs({"mmr-gmm": 0.15} | UNAFFECTED)
    assert verdict(inp, "k-sensitivity") == (
        DIFFERS,
        "the growths do not separate at the tolerance +-20 % (0 hold, 2 fail, 0 undecided of 2; "
        "at N = 20 M_c, N = 20 M_d)",
    )
    assert at_scales(inp, "k-sensitivity") == f"{REPRODUCED} / {DIFFERS}"


def test_sensitivity_undecided_within_the_spread_of_the_runs():
    """Direction: uM-R (GMM)'s runs at k = 19 spread +-50 % around a growth of 2 %, as much as
    the others': the difference of the growths straddles 0."""
    inp = sensitivity_inputs({"mmr-gmm": 0.02} | UNAFFECTED, spread={("mmr-gmm", 19): 0.5})
    assert verdict(inp, "k-sensitivity") == (
        UNDECIDED,
        "direction undecided: µM-R (GMM)'s error does not grow with k more than the others' "
        "(0 hold, 0 fail, 2 undecided of 2; at N = 20 M_c, N = 20 M_d)",
    )


def test_sensitivity_reads_the_figure15_models_only():
    """uM-R (lattice) degrading more than uM-R (GMM) is no Section 6 model: not looked at."""
    inp = sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED)
    lattice = pd.concat(
        [
            block("mmr-lattice", 20, k=k, mc=spaced(1.0 + (k == 19) * 5.0), md=spaced(2.0))
            for k in (3, 19)
        ],
        ignore_index=True,
    )
    runs = pd.concat([inp.runs, lattice], ignore_index=True)
    errors = stats.model_errors(runs)
    wider = replace(inp, runs=runs, sensitivity=stats.sensitivity(errors, 20, [3, 19]))
    assert "mmr-lattice" in set(wider.sensitivity["model"])
    assert verdict(wider, "k-sensitivity") == (REPRODUCED, "–")


@pytest.mark.parametrize(
    "models, cause",
    [
        ((), "needs the sensitivity comparisons of µM-R (GMM)"),
        (("mmr-gmm",), "needs the sensitivity comparisons of µM-A or µM-C (recorded)"),
    ],
    ids=["empty", "mmr-only"],
)
def test_sensitivity_not_available(models, cause):
    inp = sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED)
    keep = inp.sensitivity[inp.sensitivity["model"].isin(models)]
    assert verdict(replace(inp, sensitivity=keep), "k-sensitivity") == (NOT_AVAILABLE, cause)


def test_sensitivity_needs_two_k():
    inp = sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED)
    one_k = inp.sensitivity[(inp.sensitivity["k"] == 3) | (inp.sensitivity["model"] != "mma")]
    assert verdict(replace(inp, sensitivity=one_k), "k-sensitivity") == (
        NOT_AVAILABLE,
        "needs µM-A at two k at least",
    )


# --- Section 6: speed-ups --------------------------------------------------------------------


def ratio_speed(fast, slow, ratios, spread=0.01):
    """Speed-ups of ``slow`` 1 and of ``fast`` ``ratios[N]``, each timed within +-``spread``."""
    speed = {}
    for n, r in ratios.items():
        speed[slow, n] = (1.0, 1 - spread, 1 + spread)
        speed[fast, n] = (float(r), r * (1 - spread), r * (1 + spread))
    return speed


SPEED_CASES = {
    # claim: (reproduces, fails its direction, fails its magnitude, straddles a threshold)
    "submicro-scales-badly": [
        {("submicro", n): v for n, v in zip(NS, (25.0, 8.0, 2.0), strict=True)},
        {("submicro", n): v for n, v in zip(NS, (2.0, 8.0, 25.0), strict=True)},
        {("submicro", n): v for n, v in zip(NS, (1000.0, 500.0, 200.0), strict=True)},
        {("submicro", 4): (25.0, 5.0, 50.0), ("submicro", 10): (8.0, 2.0, 30.0)}
        | {("submicro", 20): (2.0, 0.5, 10.0)},
    ],
    "mma-one-order": [
        ratio_speed("mma", "submicro", dict.fromkeys(NS, 10.0)),
        ratio_speed("mma", "submicro", dict.fromkeys(NS, 0.5)),
        ratio_speed("mma", "submicro", dict.fromkeys(NS, 100.0)),
        ratio_speed("mma", "submicro", dict.fromkeys(NS, 3.0), spread=0.2),
    ],
    "mmr-further": [
        ratio_speed("mmr-gmm", "mma", {4: 1.2, 10: 3.0, 20: 20.0}),
        ratio_speed("mmr-gmm", "mma", dict.fromkeys(NS, 0.5)),
        ratio_speed("mmr-gmm", "mma", {4: 2.0, 10: 2.5, 20: 3.0}),
        ratio_speed("mmr-gmm", "mma", {4: 2.0, 10: 4.0, 20: 6.4}, spread=0.2),
    ],
    "mmc-four-orders": [
        ratio_speed("mmc-recorded", "mma", dict.fromkeys(NS, 1e4)),
        ratio_speed("mmc-recorded", "mma", dict.fromkeys(NS, 0.5)),
        ratio_speed("mmc-recorded", "mma", dict.fromkeys(NS, 1e6)),
        ratio_speed("mmc-recorded", "mma", dict.fromkeys(NS, 3000.0), spread=0.2),
    ],
}
SPEED_STATUS = [REPRODUCED, NOT_REPRODUCED, DIFFERS, UNDECIDED]


@pytest.mark.parametrize(
    "name, case, status",
    [(name, i, s) for name in SPEED_CASES for i, s in enumerate(SPEED_STATUS)],
)
def test_speed_claims_on_either_side_and_straddling(name, case, status):
    """Each speed claim on timings that reproduce it, that fail its direction, that fail its
    magnitude, and whose spread straddles a threshold (the causes: test_summary_evidence)."""
    assert verdict(inputs(speed=SPEED_CASES[name][case]), name)[0] == status


@pytest.mark.parametrize("name", list(SPEED_CASES))
def test_a_speed_claim_timed_once_is_undecided(name):
    """The speed-ups that reproduce a claim, without the spread of repeated timings (NaN, or
    no columns speedup_lo, speedup_hi at all, as a table of single timings has)."""
    once = {
        key: (v if np.isscalar(v) else v[0], None, None) for key, v in SPEED_CASES[name][0].items()
    }
    assert verdict(inputs(speed=once), name)[0] == UNDECIDED
    inp = inputs(speed=SPEED_CASES[name][0])
    no_spread = replace(inp, speedups=inp.speedups.drop(columns=["speedup_lo", "speedup_hi"]))
    assert verdict(no_spread, name)[0] == UNDECIDED


MOST_N_CASES = {
    # one N (or step) of three on the wrong side of each criterion
    "submicro-scales-badly": {
        ("submicro", n): v for n, v in zip((4, 10, 20, 40), (25.0, 30.0, 2.0, 0.5), strict=True)
    },
    "mma-one-order": ratio_speed("mma", "submicro", {4: 10.0, 10: 100.0, 20: 10.0}),
    "mmr-further": ratio_speed("mmr-gmm", "mma", {4: 1.2, 10: 0.5, 20: 20.0}),
    "mmc-four-orders": ratio_speed("mmc-recorded", "mma", {4: 1e4, 10: 0.5, 20: 1e4}),
}


@pytest.mark.parametrize("name", list(MOST_N_CASES))
def test_speed_claims_hold_for_most_n_not_every_n(name):
    """One N of three on the wrong side of a criterion does not change the verdict."""
    assert verdict(inputs(speed=MOST_N_CASES[name]), name) == (REPRODUCED, "–")


SPEED_CLAIMS = [
    "submicro-scales-badly",
    "kinematic-mode-gain",
    "mma-one-order",
    "mmr-further",
    "mmc-four-orders",
]


@pytest.mark.parametrize("name", SPEED_CLAIMS)
def test_the_papers_table3_reproduces_every_speedup_claim(name):
    """Table 3 of the paper, taken as our speed-ups timed within +-1 %, passes every speed-up
    claim but the kinematic mode's, which is not comparable: the paper does not find every
    effect at every N (uM-A is 200x faster than sub-uM at N = 100; uM-C's x 3000 at N = 100 is
    short of four orders), and the criteria say 'for most N'."""
    table3 = {(m, n): float(v) for m, by_n in paper_speedups().items() for n, v in by_n.items()}
    expected = NOT_COMPARABLE if name == "kinematic-mode-gain" else REPRODUCED
    assert verdict(inputs(speed=table3), name)[0] == expected
    if expected == REPRODUCED:
        assert verdict(inputs(speed=table3), name) == (REPRODUCED, "–")


def test_mmr_gain_grows_from_the_smallest_to_the_largest_n():
    """Magnitude: the gain over uM-A growing 2x to 20x from N = 4 to 20 (whatever the row order)
    holds; shrinking 20x to 2x, uM-R still faster, it does not."""
    grows = ratio_speed("mmr-gmm", "mma", {20: 20.0, 10: 5.0, 4: 2.0})
    shrinks = ratio_speed("mmr-gmm", "mma", {20: 2.0, 10: 5.0, 4: 20.0})
    assert verdict(inputs(speed=grows), "mmr-further") == (REPRODUCED, "–")
    assert verdict(inputs(speed=shrinks), "mmr-further")[0] == DIFFERS


def test_mmc_must_beat_every_rival():
    """Direction: uM-C (recorded) at x 10,000 but uM-R (GMM) at x 20,000 at two N of three."""
    speed = ratio_speed("mmc-recorded", "mma", dict.fromkeys(NS, 1e4))
    speed |= {("submicro", n): 1.0 for n in NS} | {("mmr-gmm", n): 2e4 for n in (4, 10)}
    speed[("mmr-gmm", 20)] = 100.0
    assert verdict(inputs(speed=speed), "mmc-four-orders")[0] == NOT_REPRODUCED


# --- the document ----------------------------------------------------------------------------


def test_conclusions_table_has_a_row_per_claim():
    """On runs of every model: a row per claim with the columns of CLAIM_COLUMNS; none not
    available, the kinematic mode's not comparable; a reproduced claim's cause a dash."""
    concl = document.conclusions(every_model_inputs())
    assert list(concl.columns) == list(document.CLAIM_COLUMNS)
    assert list(concl["claim"]) == CLAIM_NAMES
    assert set(concl["verdict"]) <= set(verdicts.VERDICTS)
    assert not (concl["verdict"] == NOT_AVAILABLE).any(), concl[["claim", "verdict", "cause"]]
    assert concl.set_index("claim").loc["kinematic-mode-gain", "verdict"] == NOT_COMPARABLE
    assert concl["the paper says"].str.startswith("“").all()
    assert (concl.loc[concl["verdict"] == REPRODUCED, "cause"] == "–").all()
    assert (concl.loc[concl["verdict"] != REPRODUCED, "cause"].str.len() > 20).all()
    scales = concl["at ½ / 2x tolerance"].str.split(" / ")
    assert all(len(s) == 2 and set(s) <= set(verdicts.VERDICTS) for s in scales)


def test_the_summary_states_the_versions_of_its_inputs_under_its_title():
    sentence = "Made with Python 3.11.7, numpy 2.4.6 (as the 3 input artifacts record)."
    text = document.build_summary(replace(every_model_inputs(), versions=sentence))
    head = text.split("## Conclusions of the paper")[0]
    assert sentence in head
    assert "Made with" not in document.build_summary(every_model_inputs())


def test_summary_markdown_has_every_section():
    inp = every_model_inputs(
        extra_tables={"Table 1: test": pd.DataFrame({"p": [0.1, 0.2]})},
        sections={"The paper's numbers beside ours": "Some text.\n"},
        cost_accuracy="## Cost and accuracy\n\nA map.\n",
    )
    text = document.build_summary(inp)
    for heading in (
        "## Conclusions of the paper",
        "## Beyond the paper (not counted)",
        "## The paper's numbers beside ours",
        "## Models",
        "## Section 3.2",
        "## Table 3",
        "## Cost and accuracy",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 20)",
        "## Model errors",
        "## The evidence of each claim",
        "### Beyond the paper",
        "## Design with the models",
    ):
        assert heading in text, heading
    for name in CLAIM_NAMES + BEYOND_NAMES:
        assert f"### {name} (Section " in text, name
    assert "`snakemake -j2 design`" in text and "results/design/summary.md" in text
    assert "| meanfield | mean field | available |" in text
    assert "| mma | µM-A | available |" in text
    assert "| 4 | x 200 (198–202) |" in text  # uM-A at N = 4 in Table 3
    assert "bootstrap: 300 resamples, seed 2023" in text
    tables = markdown_tables(text)
    assert len(tables) == 8  # conclusions, beyond, models, 3.2, Table 3, Table 1, 6, errors
    assert_well_formed(tables)
    assert tables[0][0] == list(document.GLANCE_COLUMNS)
    assert len(tables[0]) == 2 + len(CLAIM_NAMES)
    assert len(tables[1]) == 2 + len(BEYOND_NAMES)


def test_beyond_the_paper_is_not_counted():
    """A reproduced mean field adds nothing to 'N of M reproduced', and no row of the paper's
    conclusions is about it."""
    inp = match_inputs("meanfield")
    assert verdict(inp, "meanfield") == (REPRODUCED, "–")
    text = document.build_summary(inp)
    assert f"## Conclusions of the paper (0 of {len(CLAIM_NAMES)} reproduced)" in text
    beyond = document.judged(inp, claims.beyond_the_paper())
    assert list(beyond["verdict"]) == [REPRODUCED, NOT_AVAILABLE]
    assert "mean field" not in " ".join(document.conclusions(inp)["models"])


def test_summary_builds_when_nothing_is_available():
    """Empty comparison and speed-up tables, no per-run table: every claim not available but the
    kinematic mode's (not comparable), and the document's tables well formed."""
    empty = comparisons()
    inp = Inputs(
        errors=empty, kinematics=empty, sensitivity=empty, speedups=speedups({}), models=[]
    )
    text = document.build_summary(inp)
    concl = document.conclusions(inp)
    assert set(concl.loc[concl["claim"] != "kinematic-mode-gain", "verdict"]) == {NOT_AVAILABLE}
    assert f"0 of {len(CLAIM_NAMES)} reproduced" in text
    assert_well_formed(markdown_tables(text))


def test_measured_causes_explain_a_miss_but_not_a_missing_input():
    """A claim's entry of ``causes`` (the ablation's conclusion) is its cause when it is not
    reproduced; the computed cause stays in its own column; a claim not available keeps the
    reason."""
    causes = {"mma-matches": "uM-A's turning rate is calibrated on sub-uM's mean (ablation)"}
    off = match_inputs("mma-matches", ("mma", "submicro", "mc"), off_by(0.5), causes=causes)
    r = row(off, "mma-matches")
    assert (r["verdict"], r["cause"]) == (DIFFERS, causes["mma-matches"])
    assert r["computed cause"].startswith("µM-A vs sub-µM on M_c (tolerance +-20 %): N = 4 misses")
    assert row(match_inputs("mma-matches", causes=causes), "mma-matches")["cause"] == "–"
    absent = row(inputs(causes=causes), "mma-matches")
    assert absent["cause"] == absent["computed cause"] != causes["mma-matches"]


def test_markdown_table_formats_numbers():
    df = pd.DataFrame({"a": [1, 2], "b": [0.000012345, np.nan], "c": ["x", "y"]})
    text = markdown.markdown_table(df)
    assert text.splitlines()[0] == "| a | b | c |"
    assert "1.23e-05" in text and "| 2 | – | y |" in text
    assert markdown.markdown_table(df.iloc[:0]) == "_(empty)_\n"


def test_table3_markdown_puts_the_paper_beside_ours():
    df = speedups({("mma", 4): (240.0, None, None)}, paper={("mma", 4): 200.0})
    assert "| 4 | x 240 (paper x 200) |" in document.table3_markdown(df)
    spread = speedups({("mma", 4): (240.0, 230.0, 250.0)}, paper={("mma", 4): 200.0})
    spread["repeats"] = 5
    assert "| 4 | x 240 (230–250, 5 runs; paper x 200) |" in document.table3_markdown(spread)


def test_pipes_inside_cells_are_escaped():
    text = markdown.markdown_table(pd.DataFrame({"criterion": ["|a - b| < 1"]}))
    assert text.splitlines()[2] == "| \\|a - b\\| < 1 |"


def test_a_csv_table_gets_headers_and_4_significant_digits():
    """Table 1 as read from its CSV: the blank header of the row labels ('Unnamed: 0') becomes
    'quantity', numbers read as text (the column mixes them with counts) get 4 significant
    digits, the counts stay as they are."""
    csv = pd.DataFrame(
        {
            "Unnamed: 0": ["p_R-F", "count_R-F", "V [m/s]"],
            "N=4": [np.nan, "0/0", "0.15702648449445025"],
            "N=10": ["0.48677248677248675", "368/756", "0.180975494628373"],
        }
    )
    table = markdown.markdown_table(markdown.tidy_table(csv))
    assert table == (
        "| quantity | N=4 | N=10 |\n"
        "|---|---|---|\n"
        "| p_R-F | – | 0.4868 |\n"
        "| count_R-F | 0/0 | 368/756 |\n"
        "| V [m/s] | 0.157 | 0.181 |\n"
    )


def test_a_table_indexed_by_its_row_labels_keeps_them():
    indexed = pd.DataFrame({"N=4": [0.123456]}, index=pd.Index(["p_F-R"], name="p"))
    assert markdown.markdown_table(markdown.tidy_table(indexed)).splitlines() == [
        "| p | N=4 |",
        "|---|---|",
        "| p_F-R | 0.1235 |",
    ]
    unnamed = pd.DataFrame({"N=4": [1.0]}, index=["p_F-R"])
    assert markdown.markdown_table(markdown.tidy_table(unnamed)).splitlines()[0] == (
        "| quantity | N=4 |"
    )
    blank = pd.DataFrame({"N=4": [1.0]}, index=pd.Index(["p_F-R"], name=""))
    assert markdown.markdown_table(markdown.tidy_table(blank)).splitlines()[0] == (
        "| quantity | N=4 |"
    )


# --- Markdown tables: every row has as many cells as its header ------------------------------


def markdown_tables(text):
    """Each block of consecutive lines starting with '|', as lists of cells per line (a cell
    boundary is a '|' not escaped by a backslash)."""
    tables, lines = [], []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            assert line.endswith("|") and not line.endswith("\\|"), line
            lines.append([c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]])
        elif lines:
            tables.append(lines)
            lines = []
    return tables


def assert_well_formed(tables):
    for table in tables:
        header, rule, *rows = table
        assert len(header) >= 1 and rule == ["---"] * len(header), (header, rule)
        assert all(header), header  # every column has a header
        assert not any(h.startswith("Unnamed") for h in header), header
        assert rows, header
        for r in rows:
            assert len(r) == len(header), (header, r)


def test_markdown_table_cells_are_counted_with_escaped_pipes():
    tables = markdown_tables(markdown.markdown_table(pd.DataFrame({"a": ["|x| < 1"], "b": [2]})))
    assert tables == [[["a", "b"], ["---", "---"], ["\\|x\\| < 1", "2"]]]
    with pytest.raises(AssertionError):
        assert_well_formed([[["a", "b"], ["---", "---"], ["1", "2", "3"]]])


def test_no_table_cell_has_more_than_4_significant_digits():
    """Every number in every table of a full summary, Table 1 from its CSV included, has at most
    4 significant digits (integers such as N, k and counts excepted)."""
    csv = pd.DataFrame({"Unnamed: 0": ["p"], "N=4": ["0.48677248677248675"]})
    text = document.build_summary(every_model_inputs(extra_tables={"Table 1": csv}))
    for table in markdown_tables(text):
        for cells in table[2:]:
            for cell in cells:
                for number in re.findall(r"\d[\d,]*\.\d+(?:e[+-]\d+)?", cell):
                    digits = re.sub(r"e.*", "", number).replace(",", "").replace(".", "")
                    assert len(digits.lstrip("0")) <= 4, (cell, number)


def test_uncertainty_is_what_the_summary_decides_with():
    """The match's interval of a pair is flockpipe.analysis.uncertainty's relative difference of the
    per-run values, seeded with the inputs' seed plus N."""
    inp = match_inputs("mma-matches", ("mma", "submicro", "mc"), off_by(0.15), wide(0.25))
    want = uncertainty.relative_difference(
        spaced(1.15 * REF_MEANS[10], 0.25 * REF_MEANS[10]),
        spaced(REF_MEANS[10], TIGHT),
        seed=inp.seed + 10,
        resamples=inp.resamples,
    )
    assert f"N = 10: {want}" in judge(inp, "mma-matches").evidence
    assert set(MATCH_CLAIMS) == {c for c, *_ in MATCH_CASES}


# --- Section 4.2: Table 1's claims -----------------------------------------------------------


def table1_claims(name, intervals, threshold=0.5):
    """A paper_claims table: ``name``'s (point, lo, hi) per transition, one threshold, and the
    row 'all' (medians) that the summary must not judge."""
    rows = [
        {
            "claim": name,
            "section": "4.2",
            "transition": t,
            "statistic": "x",
            "point": p,
            "lo": lo,
            "hi": hi,
            "threshold": threshold,
            "side": "",
        }
        for t, (p, lo, hi) in zip(("R-F", "F-R", "F-A", "A-F"), intervals, strict=True)
    ]
    rows.append({**rows[0], "transition": "all", "point": -9.0, "lo": -9.0, "hi": -9.0})
    return pd.DataFrame(rows)


@pytest.mark.parametrize(
    ("name", "statistic"), [("nonlinear-in-n", "curvature"), ("table1-trends", "Spearman rho")]
)
def test_table1_claims_decide_from_their_intervals(name, statistic):
    """Three of four rows above the threshold reproduce the claim, whatever the row 'all' says;
    three below fail it; two above and two straddling leave it undecided."""
    above, below, across = (0.8, 0.6, 0.9), (0.2, 0.1, 0.3), (0.5, 0.3, 0.7)
    cases = {
        REPRODUCED: [above, above, above, below],
        NOT_REPRODUCED: [below, below, below, above],
        UNDECIDED: [above, above, across, across],
    }
    for status, intervals in cases.items():
        inp = inputs(paper_claims=table1_claims(name, intervals))
        got, cause = verdict(inp, name)
        assert got == status, (status, cause)
        if status != REPRODUCED:
            assert f"{statistic} not above its threshold" in cause


def test_table1_claims_need_the_comparison_and_a_threshold():
    """Without compare_paper's table, or at too few N for a threshold (NaN), not available."""
    assert verdict(inputs(), "nonlinear-in-n")[0] == NOT_AVAILABLE
    nan = table1_claims("table1-trends", [(0.9, 0.8, 1.0)] * 4, threshold=float("nan"))
    assert verdict(inputs(paper_claims=nan), "table1-trends")[0] == NOT_AVAILABLE
