"""results/summary.md, word for word: the headings and their order, the tables' headers and
number formats, and the exact evidence and 'not available' phrases of each claim.

The conclusions table is what a reader checks a claim against, so its evidence strings are
asserted whole (labels, separators, numbers as formatted), not by a keyword. The claims table is
built by ``summary.claims()`` at each call, so these tests see the code as it stands (mutmut's
active mutant included) without reloading the module.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
from test_summary import (
    CLAIM_NAMES,
    PAPER_MMC_10,
    claim_inputs,
    comparison_row,
    judge,
    kinematics_inputs,
    markdown_tables,
    match_row,
    mmc_inputs,
    precision_inputs,
    ratio_inputs,
    saving_inputs,
    sensitivity_rows,
    speedups,
    submicro_inputs,
)

from flockpipe import summary
from flockpipe.summary import DIFFERS, NOT_AVAILABLE, NOT_REPRODUCED, REPRODUCED


def evidence(inp, name):
    """(status, cause, evidence) of the claim called ``name``."""
    v = judge(inp, name)
    return v.status, v.cause, v.evidence


# --- numbers in table cells ----------------------------------------------------------------


@pytest.mark.parametrize(
    "value, cell",
    [
        (0.0, "0"),  # zero is not written in scientific notation
        (-0.0, "0"),
        (1.0, "1"),
        (0.5, "0.5"),
        (0.001, "0.001"),  # the smallest plain number
        (0.000999, "9.99e-04"),
        (-0.000999, "-9.99e-04"),
        (0.00099996, "0.001"),  # rounds to 4 digits first: a plain number
        (1234.5678, "1235"),  # 4 significant digits
        (9999.0, "9999"),
        (9999.6, "10,000"),  # rounds up into the separated range
        (10000.0, "10,000"),  # from 1e4 on: 4 significant digits with thousands separators
        (12345.6, "12,350"),
        (-309449.0, "-309,400"),
        (999_949_999.0, "999,900,000"),
        (999_999_999.0, "1.00e+09"),  # rounds to 1e9: scientific notation from there on
        (1e9, "1.00e+09"),
        (np.float32(0.25), "0.25"),  # numpy floats are numbers too
        (np.inf, "inf"),  # an infinite speed-up (zero wall time) is shown as such
        (-np.inf, "-inf"),
        (np.nan, "–"),  # a missing value is a dash
        (7, "7"),  # integers and text as they are
        (33048, "33048"),
        ("x", "x"),
    ],
)
def test_number_formats_in_cells(value, cell):
    text = summary.markdown_table(pd.DataFrame({"v": [value]}, dtype=object))
    assert text == f"| v |\n|---|\n| {cell} |\n"


@pytest.mark.parametrize(
    "fmt, value, shown",
    [
        (summary._times, 19.666, "19.7x"),
        (summary._times, 1000.4, "1000x"),  # no scientific notation for a 4-digit ratio
        (summary._times, 31622.8, "31,600x"),
        (summary._pct, 0.2512, "25.1 %"),
        (summary._pct, -0.1, "-10 %"),
        (summary._x, 217.49, "x 217.5"),
        (summary._signed, 0.02, "+0.02"),
        (summary._signed, -0.02, "-0.02"),
        (summary._signed, 0.0, "0"),
    ],
)
def test_number_formats_in_evidence(fmt, value, shown):
    assert fmt(value) == shown


def test_ratio_of_zero():
    """a / 0 is infinite with the sign of a, 0 / 0 NaN, without numpy's warning of inf * 0."""
    assert summary._ratio(1.0, 0.0) == np.inf
    assert summary._ratio(-1.0, 0.0) == -np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(summary._ratio(0.0, 0.0))
    assert summary._ratio(1.0, 4.0) == 0.25


# --- Table 3 ---------------------------------------------------------------------------------


def test_table3_without_speedups():
    assert summary.table3_markdown(speedups({})) == "_(no speed-ups measured)_\n"


def test_table3_rows_columns_and_missing_cells():
    """One row per N (sorted), one column per model in order of appearance, headed by its label
    (its id when it has none); an N a model was not timed at is a dash, and the model's later N
    are still filled in."""
    speed = {("mma", 20): 50.0, ("mma", 4): 100.0, ("custom", 10): 5.0, ("custom", 20): 2.5}
    text = summary.table3_markdown(speedups(speed))
    assert text == (
        "| N | µM-A | custom |\n"
        "|---|---|---|\n"
        "| 4 | x 100 | – |\n"
        "| 10 | – | x 5 |\n"
        "| 20 | x 50 | x 2.5 |\n"
    )


# --- each claim's evidence, word for word ----------------------------------------------------


def test_match_evidence():
    """Direction: each metric's means at the smallest and the largest N, model then reference;
    magnitude: the signed error per N and the tolerance; metrics joined by '; '."""
    rows = [
        match_row("mma", 4, "mc", 0.51, 0.5),
        match_row("mma", 10, "mc", 0.47, 0.5),
        match_row("mma", 4, "md", 0.5, 0.5),
        match_row("mma", 10, "md", 0.625, 0.5),
    ]
    assert evidence(claim_inputs(errors=rows), "mma-matches") == (
        REPRODUCED,
        "–",
        "direction: M_c from N = 4 to 10: µM-A 0.51 -> 0.47, sub-µM 0.5 -> 0.5; "
        "M_d from N = 4 to 10: µM-A 0.5 -> 0.625, sub-µM 0.5 -> 0.5; "
        "magnitude: µM-A - sub-µM on M_c: N = 4: 0.01, N = 10: -0.03 (tolerance 0.0625); "
        "µM-A - sub-µM on M_d: N = 4: 0, N = 10: 0.125 (tolerance 0.125)",
    )


def test_match_causes_name_every_metric_and_every_n_that_fails():
    """Direction: each metric the model does not follow, '; '-joined, with which way each mean
    moves (uM-A falls while sub-uM rises); magnitude: every N beyond the tolerance."""
    rows = [match_row("mma", n, "mc", a, b) for n, a, b in ((4, 0.5, 0.3), (10, 0.3, 0.5))]
    rows += [match_row("mma", n, "md", a, b) for n, a, b in ((4, 0.5, 0.2), (10, 0.2, 0.5))]
    assert evidence(claim_inputs(errors=rows), "mma-matches") == (
        NOT_REPRODUCED,
        "µM-A's M_c falls by 0.2 from N = 4 to 10 while sub-µM's rises by 0.2; "
        "µM-A's M_d falls by 0.3 from N = 4 to 10 while sub-µM's rises by 0.3",
        "direction: M_c from N = 4 to 10: µM-A 0.5 -> 0.3, sub-µM 0.3 -> 0.5; "
        "M_d from N = 4 to 10: µM-A 0.5 -> 0.2, sub-µM 0.2 -> 0.5; "
        "magnitude: µM-A - sub-µM on M_c: N = 4: 0.2, N = 10: -0.2 (tolerance 0.0625); "
        "µM-A - sub-µM on M_d: N = 4: 0.3, N = 10: -0.3 (tolerance 0.125)",
    )
    off = [match_row("mma", n, m, 0.5, 0.3) for n in (4, 10) for m in ("mc", "md")]
    assert judge(claim_inputs(errors=off), "mma-matches").cause == (
        "µM-A misses sub-µM on M_c beyond the tolerance 0.0625 at N = 4 by 0.2 (0.5 vs 0.3, "
        "3.2x), N = 10 by 0.2 (0.5 vs 0.3, 3.2x); µM-A misses sub-µM on M_d beyond the "
        "tolerance 0.125 at N = 4 by 0.2 (0.5 vs 0.3, 1.6x), N = 10 by 0.2 (0.5 vs 0.3, 1.6x)"
    )


def test_match_not_available_without_a_common_n():
    rows = [match_row("mmr-lattice", 4, "md", 0.5, 0.5), match_row("mma", 10, "md", 0.5, 0.5)]
    assert evidence(claim_inputs(errors=rows), "lattice-md") == (
        NOT_AVAILABLE,
        "no N with both µM-R (lattice) and µM-A",
        "–",
    )


def test_match_not_available_names_every_missing_comparison():
    rows = [match_row("mmr-gmm", 4, "mc", 0.5, 0.5)]
    assert evidence(claim_inputs(errors=rows), "calibrated-match") == (
        NOT_AVAILABLE,
        "no µM-R (GMM) comparison on M_d (eight, k = 3); "
        "no µM-C (recorded) comparison on M_d (eight, k = 3)",
        "–",
    )


def test_a_model_that_is_only_a_reference_is_read_from_its_comparisons():
    """uM-A's means come from its own rows (against sub-uM), not from the rows of the models
    compared with it; sub-uM's, which is only a reference, from the rows it is the reference of."""
    rows = [
        match_row("mmr-gmm", n, "mc", 0.5, 9.0)  # its reference mean is ignored
        for n in (4, 10)
    ] + [match_row("mma", n, "mc", 0.5, 0.25) for n in (4, 10)]
    inp = claim_inputs(errors=rows)
    assert list(summary._of_model(inp, "mma", "mc")) == [0.5, 0.5]
    assert list(summary._of_model(inp, "submicro", "mc")) == [0.25, 0.25]


def test_kinematics_evidence():
    """The p-value of M_c per N and alpha, then the kinematics' change against uM-A's miss."""
    assert evidence(kinematics_inputs(), "kinematics-significant")[2] == (
        "direction: p(M_c) < 0.05 at 2 of 3 N: N = 4: 0.5, N = 10: 0.001, N = 20: 0.001; "
        "magnitude: |µM-A (no kin) - µM-A| vs |µM-A - sub-µM| on M_c: N = 4: 0.02 vs 0.5, "
        "N = 10: 0.02 vs 0.5, N = 20: 0.02 vs 0.01; smaller at 2 of 3 N"
    )


@pytest.mark.parametrize(
    "inp, cause",
    [
        (claim_inputs(), "needs µM-A with and without kinematics"),
        (
            claim_inputs(kinematics=[comparison_row("mma-nokin", 4, "mc", reference="mma")]),
            "no µM-A comparison on M_c (eight, k = 3)",
        ),
        (
            claim_inputs(
                errors=[match_row("mma", 20, "mc", 0.5, 0.25)],
                kinematics=[comparison_row("mma-nokin", 4, "mc", reference="mma")],
            ),
            "needs µM-A with and without kinematics and sub-µM at a common N",
        ),
    ],
    ids=["no-kinematics-test", "no-sub-uM", "no-common-n"],
)
def test_kinematics_not_available(inp, cause):
    assert evidence(inp, "kinematics-significant") == (NOT_AVAILABLE, cause, "–")


def test_kinematics_are_weighed_against_the_distance_between_the_two_means():
    """The miss of uM-A is |mean(uM-A) - mean(sub-uM)|: 0.5 against 0.49 misses by 0.01, which
    the kinematics' 0.02 exceeds at every N."""
    kin = [comparison_row("mma-nokin", n, "mc", 0.02, reference="mma", p=0.001) for n in (4, 10)]
    misses = [match_row("mma", n, "mc", 0.5, 0.49) for n in (4, 10)]
    inp = claim_inputs(errors=misses, kinematics=kin)
    assert evidence(inp, "kinematics-significant")[:2] == (
        DIFFERS,
        "the kinematics change M_c by more than µM-A misses sub-µM at 2 of 2 N: "
        "N = 4: 0.02 vs 0.01 (2x), N = 10: 0.02 vs 0.01 (2x)",
    )


def test_kinematics_saving_evidence():
    """The saving 1 - t(no kin)/t(kin) per N and its mean, to 3 significant digits."""
    assert evidence(saving_inputs((800.0, 750.0)), "kinematics-cost") == (
        REPRODUCED,
        "–",
        "direction: cost saved without kinematics, 1 - t(no kin)/t(kin): N = 4: 20 %, "
        "N = 10: 25 %; mean 22.5 %; magnitude: mean 22.5 % against 15 %-35 %",
    )
    only_kin = claim_inputs(speed={("mma", 4): 1.0})
    assert evidence(only_kin, "kinematics-cost") == (
        NOT_AVAILABLE,
        "needs the speed-ups of µM-A, µM-A (no kin)",
        "–",
    )


def test_precision_evidence():
    assert evidence(precision_inputs(0.5, "mma"), "mmr-precision") == (
        REPRODUCED,
        "–",
        "direction: µM-R (GMM) has the largest std over runs in 2 of 3 cases; magnitude: "
        "F-test p of µM-R (GMM)'s variance against the widest rival's: N = 4 M_d: 6.62e-17, "
        "N = 10 M_d: 2.54e-05, N = 20 M_d: 1; p < 0.05 in 2 of 3 cases",
    )


def test_precision_cases_need_a_rival():
    """A (N, metric) case without any of Figure 14's other models is no case: only uM-R (GMM)
    and the lattice variant here."""
    rows = [comparison_row("mmr-gmm", 4, "md", std_model=0.5, reference="mmr-lattice")]
    rows.append(comparison_row("mmr-lattice", 4, "md", reference="none"))
    assert evidence(claim_inputs(errors=rows), "mmr-precision") == (
        NOT_AVAILABLE,
        "needs µM-R (GMM) and one of sub-µM, µM-A, µM-C (recorded) at a common N",
        "–",
    )


@pytest.mark.parametrize(
    "own, rival, p",
    [((0.2, 10), (0.0, 10), 0.0), ((0.0, 10), (0.0, 10), 1.0), ((0.1, 10), (0.1, 10), 0.5)],
)
def test_f_test_edge_cases(own, rival, p):
    """A rival without spread is beaten by any spread; two equal variances give p = 0.5."""
    got = summary._f_test(summary.Spread("mmr-gmm", *own), summary.Spread("mma", *rival))
    assert got == pytest.approx(p)


SPEED_EVIDENCE = [
    (
        ratio_inputs("submicro-kin", "submicro", {4: 1.2, 10: 30.0}),
        "kinematic-mode-gain",
        DIFFERS,
        "sub-µM (kin) is 30x faster than sub-µM, not slightly (< 1.5x): without MuJoCo and its "
        "contact dynamics, the kinematic mode skips the physics",
        "direction: sub-µM (kin) / sub-µM speed-up: N = 4: 1.2x, N = 10: 30x; "
        "magnitude: below 1.5x at 1 of 2 N",
    ),
    (
        ratio_inputs("mma", "submicro", {4: 100.0, 10: 200.0}),
        "mma-one-order",
        DIFFERS,
        "µM-A is 100x to 200x faster than sub-µM at N = 4, N = 10, 2 to 2.3 orders of "
        "magnitude, not 1",
        "direction: µM-A / sub-µM speed-up: N = 4: 100x, N = 10: 200x; "
        "magnitude: N = 4: 100x, N = 10: 200x; 10^1 (3.16x to 31.6x) at 0 of 2 N",
    ),
    (
        ratio_inputs("mmr-gmm", "mma", {4: 2.0, 10: 3.0}),
        "mmr-further",
        REPRODUCED,
        "–",
        "direction: µM-R (GMM) / µM-A speed-up: N = 4: 2x, N = 10: 3x; "
        "magnitude: µM-R (GMM)'s gain over µM-A: 2x at N = 4, 3x at N = 10",
    ),
    (
        mmc_inputs({4: 5000.0, 10: 300000.0}, paper={("mmc-recorded", 10): PAPER_MMC_10}),
        "mmc-four-orders",
        DIFFERS,
        "µM-C (recorded) runs x 300,000 at N = 10, 5.5 orders of magnitude, not 4; "
        "our µM-C (recorded) runs 35.3x as fast as the paper's (Table 3)",
        "direction: µM-C (recorded) fastest at 2 of 2 N; "
        "magnitude: N = 4: x 5000, N = 10: x 300,000; 10^4 (x 3162 to x 31,620) at 1 of 2 N",
    ),
    (
        submicro_inputs({4: 100.0, 10: 50.0}),
        "submicro-scales-badly",
        DIFFERS,
        "sub-µM still runs N = 10: x 50, not below x 10 (one order of magnitude)",
        "direction: sub-µM x 100 at N = 4, x 50 at N = 10; "
        "magnitude: below x 10 at 0 of 1 N above N = 4",
    ),
]


@pytest.mark.parametrize(
    "inp, name, status, cause, shown", SPEED_EVIDENCE, ids=[e[1] for e in SPEED_EVIDENCE]
)
def test_speedup_evidence(inp, name, status, cause, shown):
    assert evidence(inp, name) == (status, cause, shown)


def test_speedups_at_the_common_n_only():
    """A speed claim reads the N that all its models were timed at, sorted whatever the row
    order: N = 20 lacks sub-uM, N = 40 uM-A."""
    speed = {("submicro", 10): 2.0, ("mma", 10): 40.0, ("mma", 20): 30.0}
    speed |= {("submicro", 4): 1.0, ("mma", 4): 10.0, ("submicro", 40): 5.0}
    assert evidence(claim_inputs(speed=speed), "mma-one-order")[2] == (
        "direction: µM-A / sub-µM speed-up: N = 4: 10x, N = 10: 20x; "
        "magnitude: N = 4: 10x, N = 10: 20x; 10^1 (3.16x to 31.6x) at 2 of 2 N"
    )


def test_speedup_claims_not_available():
    """Without speed-ups every model the claim needs is named; with no N in common, so is that;
    uM-C needs one of Table 3's other models beside it."""
    assert judge(claim_inputs(), "mma-one-order").cause == "needs the speed-ups of sub-µM, µM-A"
    apart = claim_inputs(speed={("submicro", 4): 1.0, ("mma", 10): 10.0})
    assert judge(apart, "mma-one-order").cause == (
        "needs the speed-ups of sub-µM, µM-A at a common N"
    )
    alone = claim_inputs(speed={("mmc-recorded", 4): 1e4, ("mmc-geometric", 4): 1e5})
    assert judge(alone, "mmc-four-orders").cause == (
        "needs the speed-ups of µM-C (recorded) and of another model of Table 3"
    )
    one_n = claim_inputs(speed={("submicro", 4): 1.0})
    assert judge(one_n, "submicro-scales-badly").cause == (
        "needs the speed-ups of sub-µM at two N at least"
    )


def test_sensitivity_evidence():
    """|error| at the smallest and the largest k, and its change, per (N, metric) case and model
    of Figure 15; then the count of cases where only uM-R (GMM) goes beyond the tolerance."""
    growth = {("mma", "mc"): 0.0, ("mma", "md"): 0.01, ("mmc-recorded", "md"): 0.0}
    growth |= {("mmr-gmm", "mc"): 0.5, ("mmr-gmm", "md"): 0.25}
    assert evidence(claim_inputs(sensitivity=sensitivity_rows(growth)), "k-sensitivity") == (
        REPRODUCED,
        "–",
        "direction: N = 20 M_c |error|: µM-A 0 -> 0 from k = 3 to 19 (0), "
        "µM-R (GMM) 0 -> 0.5 from k = 3 to 19 (+0.5); N = 20 M_d |error|: "
        "µM-A 0 -> 0.01 from k = 3 to 19 (+0.01), µM-C (recorded) 0 -> 0 from k = 3 to 19 (0), "
        "µM-R (GMM) 0 -> 0.25 from k = 3 to 19 (+0.25); "
        "magnitude: within the tolerance but for µM-R (GMM) in 2 of 2 cases",
    )


def test_sensitivity_shrinking_error_is_said_so():
    """uM-R's |error| falling from 0.3 at k = 3 to 0.05 at k = 19 shrinks by 0.25."""
    rows = sensitivity_rows({("mma", "mc"): 0.01})
    rows += [comparison_row("mmr-gmm", 20, "mc", e, k=k) for k, e in ((3, 0.3), (19, -0.05))]
    assert judge(claim_inputs(sensitivity=rows), "k-sensitivity").cause == (
        "N = 20 M_c: µM-R (GMM)'s |error| shrinks by 0.25, not more than µM-A's 0.01"
    )


def error_at_k(model, n, metric, at_3, at_19):
    """Two sensitivity rows: ``model``'s |error| ``at_3`` at k = 3 and ``at_19`` at k = 19."""
    return [comparison_row(model, n, metric, e, k=k) for k, e in ((3, at_3), (19, at_19))]


def test_sensitivity_causes_name_every_case_in_order_of_n():
    """Each failing (N, metric) case in order of N (N = 4 before N = 20), each with every model
    that grows at least as much as uM-R (GMM); the magnitude's cause names each model off its
    side of the tolerance, a shrinking |error| as shrinking."""
    degrading = []
    for n in (4, 20):
        degrading += error_at_k("mma", n, "md", 0.0, 0.25) + error_at_k(
            "mmr-gmm", n, "md", 0.3, 0.2
        )
        degrading += error_at_k("mmc-recorded", n, "md", 0.0, 0.25)
    case = "µM-R (GMM)'s |error| shrinks by 0.1, not more than µM-A's 0.25, µM-C (recorded)'s 0.25"
    assert evidence(claim_inputs(sensitivity=degrading), "k-sensitivity")[:2] == (
        NOT_REPRODUCED,
        f"N = 4 M_d: {case}; N = 20 M_d: {case}",
    )
    shrinking = []
    for n in (4, 20):
        shrinking += error_at_k("mma", n, "md", 0.3, 0.1) + error_at_k("mmr-gmm", n, "md", 0.3, 0.2)
    case = "µM-R (GMM)'s |error| shrinks by 0.1 from k = 3 to 19, within the tolerance 0.125"
    assert evidence(claim_inputs(sensitivity=shrinking), "k-sensitivity")[:2] == (
        DIFFERS,
        f"N = 4 M_d: {case}; N = 20 M_d: {case}",
    )


@pytest.mark.parametrize(
    "rows, cause",
    [
        ([], "needs the sensitivity comparisons of µM-R (GMM)"),
        (
            # uM-R (lattice) is no Figure 15 model of Section 6
            sensitivity_rows({("mmr-gmm", "mc"): 0.5, ("mmr-lattice", "mc"): 0.0}),
            "needs the sensitivity comparisons of µM-A or µM-C (recorded)",
        ),
        (
            [comparison_row("mmr-gmm", 20, "mc", k=3), comparison_row("mma", 20, "mc", k=3)],
            "needs µM-A at two k at least",
        ),
        (
            sensitivity_rows({("mmr-gmm", "mc"): 0.5, ("mmc-recorded", "md"): 0.0}),
            "needs µM-R (GMM) and µM-A or µM-C (recorded) at a common N and metric",
        ),
    ],
    ids=["empty", "only-geometric", "one-k", "no-common-metric"],
)
def test_sensitivity_not_available(rows, cause):
    assert evidence(claim_inputs(sensitivity=rows), "k-sensitivity") == (NOT_AVAILABLE, cause, "–")


def test_every_claim_is_not_available_without_inputs():
    concl = summary.conclusions(claim_inputs())
    assert list(concl["verdict"]) == [NOT_AVAILABLE] * len(CLAIM_NAMES)
    assert (concl["evidence"] == "–").all()


def test_a_claims_row_quotes_its_sentences():
    """The paper's sentences in typographic quotes, two of them joined by ' … '; the models by
    their labels."""
    concl = summary.conclusions(claim_inputs()).set_index("section", append=True)
    row = concl.iloc[[c.name for c in summary.claims()].index("mmr-precision")]
    assert row["the paper says"] == (
        "“µM-R includes a significant standard deviation” … "
        "“µM-R has the highest standard deviation”"
    )
    assert row["models"] == "µM-R (GMM), sub-µM, µM-A, µM-C (recorded)"


# --- the document ----------------------------------------------------------------------------


def headings(text):
    return [line for line in text.splitlines() if line.startswith("#")]


def test_document_opening_and_headings_in_order():
    """The title, the paragraph that states the tolerances and alpha, and every heading in
    order: the count of reproduced conclusions (here only uM-A's match; the kinematics' p = 0.5
    is not significant), the sensitivity N."""
    sens = [comparison_row("mma", n, "mc", 0.0, k=k) for n in (20, 10) for k in (3, 19)]
    errors = [match_row("mma", n, m, 0.5, 0.5) for n in (4, 10) for m in ("mc", "md")]
    inp = claim_inputs(
        errors=errors,
        kinematics=[comparison_row("mma-nokin", 4, "mc", 0.02, reference="mma")],
        speed={("mma", 4): 100.0},
        sensitivity=sens,
        extra_tables={"Table 1: test": pd.DataFrame({"p": [0.1]})},
    )
    text = summary.build_summary(inp)
    lines = text.splitlines()
    assert lines[:3] == [
        "# flockpipe: the paper, reproduced (summary)",
        "",
        "Baumann & Martinoli (2023). Numbers are eq. 5 means over runs; errors are model minus "
        "reference; p-values are two-sided Mann-Whitney U tests. Tolerances: M_c 0.0625 m, "
        "M_d 0.125; alpha = 0.05.",
    ]
    assert headings(text) == [
        "# flockpipe: the paper, reproduced (summary)",
        "## Models",
        "## Conclusions of the paper (1 of 12 reproduced)",
        "## Beyond the paper (not counted)",
        "## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)",
        "## Table 3: speed-ups (one run, one thread, JIT excluded)",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 10, 20)",
        "## Model errors against their references (every N, metric, trajectory, k)",
        "## Design with the models",
    ]
    assert "| model | label | status |" in lines
    assert (
        "Results the paper does not claim, judged the same way; they are not among the "
        "conclusions counted above."
    ) in lines
    assert "| mmr-gmm | µM-R (GMM) | not available |" in lines
    counts = next(line for line in lines if "Verdicts:" in line)
    assert counts.endswith(
        "Verdicts: 1 reproduced, 0 reproduced in direction, magnitude differs, "
        "1 not reproduced, 10 not available."
    )


def test_document_with_nothing_available():
    """Each absent part is marked '_not available_' (not an empty table), Table 3 says no
    speed-ups were measured, and the sensitivity heading names no N; the two verdict tables are
    there, every row not available."""
    text = summary.build_summary(claim_inputs())
    blocks = text.split("\n## ")
    assert blocks[4:] == [
        "Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n\n_not available_\n",
        "Table 3: speed-ups (one run, one thread, JIT excluded)\n\n_(no speed-ups measured)_\n",
        "Section 6: sensitivity to k\n\n_not available_\n",
        "Model errors against their references (every N, metric, trajectory, k)\n\n"
        "_not available_\n",
        summary.DESIGN_POINTER.removeprefix("## "),
    ]
    conclusions, beyond = markdown_tables(text)[1:3]
    assert [row[5] for row in conclusions[2:]] == [NOT_AVAILABLE] * len(CLAIM_NAMES)
    assert [row[5] for row in beyond[2:]] == [NOT_AVAILABLE] * 2


def test_verdict_table_columns_and_cells():
    """The verdict, its cause (a dash when reproduced) and the evidence of a claim, in the order
    of CLAIM_COLUMNS; the criteria are the claim's own."""
    rows = [match_row("meanfield", n, "md", 0.5, 0.5) for n in (4, 10)]
    rows += [match_row("mmc-recorded", n, "md", 0.5, 0.5) for n in (4, 10)]
    beyond = summary.judged(claim_inputs(errors=rows), summary.beyond_the_paper())
    first = beyond.iloc[0]
    claim = summary.beyond_the_paper()[0]
    assert list(first) == [
        "6 (not derived there)",
        f"“{claim.quote[0]}”",
        "mean field, µM-C (recorded)",
        claim.direction,
        claim.magnitude,
        REPRODUCED,
        "–",
        "direction: M_d from N = 4 to 10: mean field 0.5 -> 0.5, µM-C (recorded) 0.5 -> 0.5; "
        "magnitude: mean field - µM-C (recorded) on M_d: N = 4: 0, N = 10: 0 (tolerance 0.125)",
    ]


def test_a_not_reproduced_claim_gives_the_direction_cause_first():
    """When the direction fails, the cause is the direction's, whatever the magnitude."""
    inp = ratio_inputs("submicro-kin", "submicro", {4: 0.5, 10: 30.0, 20: 0.9})
    assert judge(inp, "kinematic-mode-gain").status == NOT_REPRODUCED
    assert judge(inp, "kinematic-mode-gain").cause.startswith("sub-µM (kin) is not faster")
