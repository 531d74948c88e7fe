"""results/summary.md, word for word: the headings and their order, the tables' headers and
number formats, and the exact evidence, interval and 'not available' phrases of each claim.

The conclusions table is what a reader checks a claim against, so its strings are asserted
whole (labels, separators, numbers as formatted); the bounds of a bootstrap interval are written
'[…]' (:func:`test_summary.shape`), its point and words kept, and the timings' spreads, which
are exact, are asserted as they print. The claims table is built by ``claims.claims()`` at each
call, so these tests see the code as it stands (mutmut's active mutant included) without
reloading the module.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
from summary_inputs import (
    NS,
    TIGHT,
    block,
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
from test_summary import (
    CLAIM_NAMES,
    SPEED_CASES,
    SPEED_STATUS,
    UNAFFECTED,
    markdown_tables,
    shape,
)

from flockpipe.analysis import markdown, uncertainty
from flockpipe.analysis.summary import accuracy, claims, cost, document, verdicts
from flockpipe.analysis.summary.inputs import Inputs
from flockpipe.analysis.summary.verdicts import NOT_AVAILABLE, NOT_COMPARABLE, REPRODUCED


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
    text = markdown.markdown_table(pd.DataFrame({"v": [value]}, dtype=object))
    assert text == f"| v |\n|---|\n| {cell} |\n"


@pytest.mark.parametrize(
    "fmt, value, shown",
    [
        (markdown.times, 19.666, "19.7x"),
        (markdown.times, 1000.4, "1000x"),  # no scientific notation for a 4-digit ratio
        (markdown.times, 31622.8, "31,600x"),
        (markdown.pct, 0.2512, "25.1 %"),
        (markdown.pct, -0.1, "-10 %"),
        (markdown.pct, np.nan, "–"),
        (cost._x, 217.49, "x 217.5"),
    ],
)
def test_number_formats_in_evidence(fmt, value, shown):
    assert fmt(value) == shown


def test_intervals_as_evidence_prints_them():
    """A point and its bounds to 3 significant digits; a percentage interval; no interval as
    dashes."""
    assert str(uncertainty.Interval(0.123456, 0.1, 0.15)) == "0.123 [0.1, 0.15]"
    assert (
        markdown.pct_interval(uncertainty.Interval(0.25, 0.235, 0.2649)) == "25 % [23.5 %, 26.5 %]"
    )
    assert markdown.pct_interval(uncertainty.Interval(0.25, np.nan, np.nan)) == "25 % [–, –]"


def test_ratio_of_zero():
    """a / 0 is infinite with the sign of a, 0 / 0 NaN, without numpy's warning of inf * 0."""
    assert accuracy._quotient(1.0, 0.0) == np.inf
    assert accuracy._quotient(-1.0, 0.0) == -np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(accuracy._quotient(0.0, 0.0))
    assert accuracy._quotient(1.0, 4.0) == 0.25


# --- Table 3 ---------------------------------------------------------------------------------


def test_table3_without_speedups():
    assert document.table3_markdown(speedups({})) == "_(no speed-ups measured)_\n"


def test_table3_rows_columns_and_missing_cells():
    """One row per N (sorted), one column per model in order of appearance, headed by its label
    (its id when it has none); an N a model was not timed at is a dash, and the model's later N
    are still filled in. The cells are the median speed-ups with the range of the repeats."""
    speed = {("mma", 20): (50.0, None, None), ("mma", 4): (100.0, 10.0, 1000.0)}
    speed |= {("custom", 10): (5.0, 4.0, 6.0), ("custom", 20): (2.5, None, None)}
    table = speedups(speed).assign(repeats=[3, 5, 7, 1])
    text = document.table3_markdown(table)
    assert text == (
        "| N | µM-A | custom |\n"
        "|---|---|---|\n"
        "| 4 | x 100 (10–1000, 5 runs) | – |\n"
        "| 10 | – | x 5 (4–6, 7 runs) |\n"
        "| 20 | x 50 | x 2.5 |\n"
    )


# --- each claim's evidence, word for word ----------------------------------------------------


def test_match_evidence():
    """Direction: each metric's means over N, model then reference, and Spearman's rho with its
    interval; magnitude: the relative error per N with its interval, and the tolerance; metrics
    joined by '; '. The interval column names the N farthest off."""
    inp = match_inputs("mma-matches", ("mma", "submicro", "mc"), {4: 1.1, 10: 1.5, 20: 1.9})
    v = judge(inp, "mma-matches")
    assert v.status == REPRODUCED
    assert shape(v.evidence) == (
        "direction: M_c over N = 4, 10, 20: µM-A 1.1 -> 1.5 -> 1.9, sub-µM 1 -> 1.5 -> 2; "
        "Spearman rho 1 […]; "
        "M_d over N = 4, 10, 20: µM-A 1.05 -> 1.575 -> 2.1, sub-µM 1 -> 1.5 -> 2; "
        "Spearman rho 1 […]; "
        "magnitude: (µM-A - sub-µM) / sub-µM on M_c: N = 4: 0.1 […], N = 10: 0 […], "
        "N = 20: -0.05 […] (tolerance +-20 %); "
        "(µM-A - sub-µM) / sub-µM on M_d: N = 4: 0.05 […], N = 10: 0.05 […], N = 20: 0.05 […] "
        "(tolerance +-20 %)"
    )
    assert "Spearman rho 1 [1, 1]" in v.evidence
    assert shape(v.interval) == "µM-A M_c N = 4: 10 % […]; µM-A M_d N = 4: 5 % […]"


def test_match_causes_name_every_metric_that_fails():
    """Direction: each metric the model does not follow, '; '-joined, with rho and its
    interval."""
    runs = [
        block("submicro", n, mc=spaced(m), md=spaced(m)) for n, m in zip(NS, (1, 2, 3), strict=True)
    ]
    runs += [
        block("mma", n, mc=spaced(m), md=spaced(m)) for n, m in zip(NS, (3, 2, 1), strict=True)
    ]
    assert judge(inputs(runs), "mma-matches").cause == (
        "µM-A's M_c does not rank over N as sub-µM's (Spearman rho -1 [-1, -1], 95 % bootstrap "
        "over runs); µM-A's M_d does not rank over N as sub-µM's (Spearman rho -1 [-1, -1], "
        "95 % bootstrap over runs)"
    )


def test_a_miss_and_an_undecided_n_in_one_cause():
    """At N = 4 a miss by 50 %, at N = 10 an interval straddling the band, at N = 20 a match:
    the magnitude fails (one N misses), and the cause names both N that do not match."""
    means = off_by(0.15) | {4: 1.5}
    spread = {4: TIGHT, 10: 0.4, 20: TIGHT}
    v = judge(match_inputs("mma-matches", ("mma", "submicro", "mc"), means, spread), "mma-matches")
    assert v.status == verdicts.DIFFERS
    assert shape(v.cause) == (
        "µM-A vs sub-µM on M_c (tolerance +-20 %): N = 4 misses by 50 % […] (1.5 vs 1), "
        "N = 10 undecided by 15 % […] (1.725 vs 1.5)"
    )
    assert shape(v.interval) == (
        "µM-A M_c N = 4: 50 % […], µM-A M_c N = 10: 15 % […]; µM-A M_d N = 4: 5 % […]"
    )


def test_kinematics_evidence():
    """The p-value of M_c per N and alpha, then per N the kinematics' change against uM-A's
    miss and the interval of their difference."""
    v = judge(kinematics_inputs(), "kinematics-significant")
    assert shape(v.evidence) == (
        "direction: p(M_c) < 0.05 at 3 of 3 N: N = 4: 1.83e-04, N = 10: 1.83e-04, "
        "N = 20: 1.83e-04; magnitude: |µM-A (no kin) - µM-A| vs |µM-A - sub-µM| on M_c, m "
        "(|gap| - |kinematics|, 95 % bootstrap): N = 4: 0.02 vs 0.5, difference 0.48 […], "
        "N = 10: 0.02 vs 0.5, difference 0.48 […], N = 20: 0.02 vs 0.5, difference 0.48 […]; "
        "3 hold, 0 fail, 0 undecided of 3"
    )
    assert shape(v.interval) == "N = 4: 0.48 […], N = 10: 0.48 […], N = 20: 0.48 […]"


def test_kinematics_not_significant_cause_sizes_the_shift_in_stds():
    """The shift no kin - kin in m and in std over runs (the root mean square of the two stds,
    0.00673 and 0.00135), with the run counts."""
    inp = kinematics_inputs(kin=0.002, kin_spread=0.01)
    kin = inp.kinematics.set_index(["n", "metric"]).loc[(4, "mc")]
    assert kin["p"] > 0.05
    assert judge(inp, "kinematics-significant").cause.startswith(
        "µM-A with and without kinematics do not differ significantly on M_c at any N: "
        f"N = 4: p = {markdown.fmt(kin['p'])}, no kin - kin 0.002 m = 0.4122 std over runs "
        "(10 and 10 runs), "
    )


def test_kinematics_saving_evidence():
    """The saving 1 - t(no kin)/t(kin) per N and its mean, each with the spread of the
    timings, to 3 significant digits."""
    assert evidence(saving_inputs(750.0), "kinematics-cost") == (
        REPRODUCED,
        "–",
        "direction: cost saved without kinematics, 1 - t(no kin)/t(kin), median [timing "
        "spread]: N = 4: 25 % [23.5 %, 26.5 %], N = 10: 25 % [23.5 %, 26.5 %]; mean 25 % "
        "[23.5 %, 26.5 %]; magnitude: mean 25 % [23.5 %, 26.5 %] against 15 %-35 %",
    )


def test_precision_evidence():
    """Per (N, metric): uM-R (GMM)'s std, the widest robot's, their ratio with its interval and
    the F-test's p; then the counts."""
    v = judge(precision_inputs(0.5, 0.05), "mmr-precision")
    case = "std µM-R (GMM) 0.3364 / one robot of sub-µM 0.03364 = 10 […], F-test p = 6.15e-08"
    cases = "; ".join(f"N = {n} {m}: {case}" for m in ("M_c", "M_d") for n in NS)
    assert shape(v.evidence) == (
        f"direction: {cases}; wider: 6 hold, 0 fail, 0 undecided of 6; "
        "magnitude: F-test p < 0.05: 6 hold, 0 fail, 0 undecided of 6"
    )
    assert shape(v.interval) == cases


def test_sensitivity_evidence():
    """Per (N, metric) case, each Figure 15 model's growth of |relative error| from the
    smallest to the largest k with its interval; then the counts."""
    v = judge(sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED), "k-sensitivity")
    growth = "growth of |relative error| from the smallest to the largest k"
    assert shape(v.evidence) == (
        f"direction: N = 20 M_c: {growth}: µM-A 2 % […], µM-R (GMM) 50 % […]; "
        f"N = 20 M_d: {growth}: µM-A 2 % […], µM-C (recorded) 2 % […], µM-R (GMM) 50 % […]; "
        "µM-R (GMM) grows most: 2 hold, 0 fail, 0 undecided of 2; "
        "magnitude: only µM-R (GMM) beyond the tolerance +-20 %: 2 hold, 0 fail, 0 undecided of 2"
    )


PAPER = {("mma", 10): 67.0, ("submicro", 10): 8.0, ("mmc-recorded", 10): 8500.0}
SPEED_CAUSES = {
    "submicro-scales-badly": [
        "–",
        "sub-µM's speed-up does not fall with N at most steps (0 hold, 2 fail, 0 undecided of 2)",
        "sub-µM still runs N = 10: x 500 [x 495, x 505], N = 20: x 200 [x 198, x 202], not below "
        "x 10 (one order of magnitude); our sub-µM runs 62.5x as fast as the paper's (Table 3)",
        "direction undecided: sub-µM's speed-up does not fall with N at most steps (0 hold, "
        "0 fail, 2 undecided of 2)",
    ],
    "mma-one-order": [
        "–",
        "µM-A is not faster than sub-µM for most N (0 hold, 3 fail, 0 undecided of 3)",
        "µM-A is N = 4: 100x [98x, 102x], N = 10: 100x [98x, 102x], N = 20: 100x [98x, 102x] "
        "faster than sub-µM: not 1 order of magnitude (3.16x to 31.6x) for most N (0 hold, "
        "3 fail, 0 undecided of 3); our µM-A runs 1.49x as fast as the paper's (Table 3), "
        "our sub-µM runs 0.125x as fast as the paper's (Table 3)",
        "magnitude undecided: µM-A is N = 4: 3x [2x, 4.5x], N = 10: 3x [2x, 4.5x], N = 20: 3x "
        "[2x, 4.5x] faster than sub-µM: not 1 order of magnitude (3.16x to 31.6x) for most N "
        "(0 hold, 0 fail, 3 undecided of 3); our µM-A runs 0.0448x as fast as the paper's "
        "(Table 3), our sub-µM runs 0.125x as fast as the paper's (Table 3)",
    ],
    "mmr-further": [
        "–",
        "µM-R (GMM) is not faster than µM-A for most N (0 hold, 3 fail, 0 undecided of 3)",
        "µM-R (GMM)'s gain over µM-A grows 1.5x [1.44x, 1.56x] from N = 4 to 20, less than half "
        "an order of magnitude (3.16x)",
        "magnitude undecided: µM-R (GMM)'s gain over µM-A grows 3.2x [1.42x, 7.2x] from N = 4 "
        "to 20, less than half an order of magnitude (3.16x)",
    ],
    "mmc-four-orders": [
        "–",
        "µM-C (recorded) is not the fastest of Table 3's models for most N (0 hold, 3 fail, "
        "0 undecided of 3: N = 4: 0.5x [0.49x, 0.51x], N = 10: 0.5x [0.49x, 0.51x], N = 20: "
        "0.5x [0.49x, 0.51x])",
        "µM-C (recorded) runs N = 4: x 1,000,000 [x 990,000, x 1,010,000], N = 10: x 1,000,000 "
        "[x 990,000, x 1,010,000], N = 20: x 1,000,000 [x 990,000, x 1,010,000]: not 4 orders "
        "of magnitude (x 3162 to x 31,620) for most N (0 hold, 3 fail, 0 undecided of 3); our "
        "µM-C (recorded) runs 118x as fast as the paper's (Table 3)",
        "magnitude undecided: µM-C (recorded) runs N = 4: x 3000 [x 2400, x 3600], N = 10: "
        "x 3000 [x 2400, x 3600], N = 20: x 3000 [x 2400, x 3600]: not 4 orders of magnitude "
        "(x 3162 to x 31,620) for most N (0 hold, 0 fail, 3 undecided of 3); our µM-C "
        "(recorded) runs 0.353x as fast as the paper's (Table 3)",
    ],
}


@pytest.mark.parametrize(
    "name, case", [(name, i) for name in SPEED_CAUSES for i in range(len(SPEED_STATUS))]
)
def test_speedup_causes(name, case):
    """The cause of each speed claim on test_summary's timings (reproduced, direction failing,
    magnitude failing, straddling), the medians and the spread carried through as printed; a
    magnitude's cause compares ours with the paper's Table 3 where it has a figure."""
    inp = inputs(speed=SPEED_CASES[name][case], paper=PAPER)
    assert (judge(inp, name).status, judge(inp, name).cause) == (
        SPEED_STATUS[case],
        SPEED_CAUSES[name][case],
    )


SPEED_EVIDENCE = {
    "submicro-scales-badly": (
        "direction: speed-up(N) / speed-up(previous N): N = 10: 0.32x [0.314x, 0.326x], "
        "N = 20: 0.25x [0.245x, 0.255x]; falls: 2 hold, 0 fail, 0 undecided of 2; "
        "magnitude: N = 10: x 8 [x 7.92, x 8.08], N = 20: x 2 [x 1.98, x 2.02]; below x 10: "
        "2 hold, 0 fail, 0 undecided of 2"
    ),
    "mma-one-order": (
        "direction: µM-A / sub-µM speed-up, median [spread]: N = 4: 10x [9.8x, 10.2x], "
        "N = 10: 10x [9.8x, 10.2x], N = 20: 10x [9.8x, 10.2x]; faster: 3 hold, 0 fail, "
        "0 undecided of 3; magnitude: N = 4: 10x [9.8x, 10.2x], N = 10: 10x [9.8x, 10.2x], "
        "N = 20: 10x [9.8x, 10.2x]; 10^1 (3.16x to 31.6x): 3 hold, 0 fail, 0 undecided of 3"
    ),
    "mmr-further": (
        "direction: µM-R (GMM) / µM-A speed-up, median [spread]: N = 4: 1.2x [1.18x, 1.22x], "
        "N = 10: 3x [2.94x, 3.06x], N = 20: 20x [19.6x, 20.4x]; faster: 3 hold, 0 fail, "
        "0 undecided of 3; magnitude: µM-R (GMM)'s gain over µM-A grows 16.7x [16x, 17.3x] "
        "from N = 4 to 20 (at least 3.16x)"
    ),
    "mmc-four-orders": (
        "direction: µM-C (recorded) over the fastest rival: N = 4: 10,000x [9800x, 10,200x], "
        "N = 10: 10,000x [9800x, 10,200x], N = 20: 10,000x [9800x, 10,200x]; fastest: 3 hold, "
        "0 fail, 0 undecided of 3; magnitude: N = 4: x 10,000 [x 9900, x 10,100], N = 10: "
        "x 10,000 [x 9900, x 10,100], N = 20: x 10,000 [x 9900, x 10,100]; 10^4 (x 3162 to "
        "x 31,620): 3 hold, 0 fail, 0 undecided of 3"
    ),
}


@pytest.mark.parametrize("name", list(SPEED_EVIDENCE))
def test_speedup_evidence(name):
    assert judge(inputs(speed=SPEED_CASES[name][0]), name).evidence == SPEED_EVIDENCE[name]


def test_speedups_at_the_common_n_only():
    """A speed claim reads the N that both its models were timed at, sorted whatever the row
    order: N = 20 lacks sub-uM, N = 40 uM-A."""
    speed = {("submicro", 10): 2.0, ("mma", 10): 40.0, ("mma", 20): 30.0}
    speed |= {("submicro", 4): 1.0, ("mma", 4): 10.0, ("submicro", 40): 5.0}
    assert judge(inputs(speed=speed), "mma-one-order").interval == (
        "N = 4: 10x [9.8x, 10.2x], N = 10: 20x [19.6x, 20.4x]"
    )


def test_speedup_claims_not_available():
    """Without speed-ups the model missing is named; with no N in common, so is that; uM-C
    needs one of Table 3's other models beside it; sub-uM's trend needs two N."""
    assert judge(inputs(), "mma-one-order").cause == "needs the speed-ups of µM-A"
    apart = inputs(speed={("submicro", 4): 1.0, ("mma", 10): 10.0})
    assert judge(apart, "mma-one-order").cause == (
        "needs the speed-ups of µM-A and sub-µM at a common N"
    )
    alone = inputs(speed={("mmc-recorded", 4): 1e4, ("mmc-geometric", 4): 1e5})
    assert judge(alone, "mmc-four-orders").cause == (
        "needs the speed-ups of µM-C (recorded) and of another model of Table 3"
    )
    # each rival beside uM-C at some N, but no N with all of them: no N to judge it at
    scattered = {("mmc-recorded", 4): 1e4, ("mmc-recorded", 10): 1e4}
    scattered |= {("submicro", 4): 1.0, ("mma", 10): 10.0}
    assert judge(inputs(speed=scattered), "mmc-four-orders").cause == (
        "needs the speed-ups of µM-C (recorded) and of sub-µM, µM-A at a common N"
    )
    one_n = inputs(speed={("submicro", 4): 1.0})
    assert judge(one_n, "submicro-scales-badly").cause == (
        "needs the speed-ups of sub-µM at two N at least"
    )
    mmr_one_n = inputs(speed={("mmr-gmm", 4): 2.0, ("mma", 4): 1.0})
    assert judge(mmr_one_n, "mmr-further").cause == (
        "needs the speed-ups of µM-A and µM-R (GMM) at two N at least"
    )


@pytest.mark.parametrize(
    "claim, blocks, cause",
    [
        (
            "mmr-precision",
            [block("mmr-gmm", 4, mc=spaced(1.0, 0.5), md=spaced(1.0, 0.5))],
            "needs µM-R (GMM) and one robot of sub-µM or µM-A (mc_robot, md_robot)",
        ),
        (
            "mmr-precision",
            [block("mma", 4, mc_robot=spaced(1.0), md_robot=spaced(1.0))],
            "no per-run µM-R (GMM) results on M_c",
        ),
        (
            "lattice-md",
            [block("mmr-lattice", 4, md=spaced(1.0)), block("mma", 10, md=spaced(1.0))],
            "no N with both µM-R (lattice) and µM-A",
        ),
    ],
    ids=["precision-no-rival", "precision-no-mmr", "match-no-common-n"],
)
def test_not_available_phrases(claim, blocks, cause):
    assert evidence(inputs(blocks), claim) == (NOT_AVAILABLE, cause, "–")


def test_every_claim_is_not_available_without_inputs():
    """Every claim but the kinematic mode's (not comparable); no evidence, no interval."""
    concl = document.conclusions(inputs())
    assert list(concl["verdict"]) == [
        NOT_COMPARABLE if name == "kinematic-mode-gain" else NOT_AVAILABLE for name in CLAIM_NAMES
    ]
    assert (concl["evidence"] == "–").all()
    assert (concl["interval"] == "–").all()


def test_a_claims_row_quotes_its_sentences():
    """The paper's sentences in typographic quotes, two of them joined by ' … '; the models by
    their labels."""
    r = row(inputs(), "mmr-precision")
    assert r["the paper says"] == (
        "“µM-R includes a significant standard deviation” … "
        "“µM-R has the highest standard deviation”"
    )
    assert r["models"] == "µM-R (GMM), sub-µM, µM-A, µM-C (recorded)"


# --- the document ----------------------------------------------------------------------------


def headings(text):
    return [line for line in text.splitlines() if line.startswith("#")]


def test_document_opening_and_headings_in_order():
    """The title, the paragraph that states the tolerance, alpha and the bootstrap, and every
    heading in order: the count of reproduced conclusions (here only uM-A's match), the further
    sections after the verdict tables, the sensitivity N, each claim's evidence, the design
    pointer last."""
    sens = sensitivity_inputs({"mmr-gmm": 0.5} | UNAFFECTED)
    inp = Inputs(
        errors=sens.errors,
        kinematics=sens.kinematics,
        speedups=speedups({("mma", 4): 100.0}),
        sensitivity=sens.sensitivity,
        models=["mma", "submicro"],
        runs=match_inputs("mma-matches").runs,
        tolerance=0.25,
        resamples=300,
        extra_tables={"Table 1: test": pd.DataFrame({"p": [0.1]})},
        sections={"Split time": "Split.\n"},
    )
    text = document.build_summary(inp)
    lines = text.splitlines()
    assert lines[:3] == [
        "# flockpipe: the paper, reproduced (summary)",
        "",
        "Baumann & Martinoli (2023). Numbers are eq. 5 means over runs; errors are model minus "
        "reference; p-values are two-sided Mann-Whitney U tests. A match allows a relative error "
        "of +-25 % (verdicts at +-12.5 % and +-50 % beside); alpha = 0.05; bootstrap: 300 "
        "resamples, seed 2023.",
    ]
    evidence_headings = [
        f"### {r.claim} (Section {r.section}): {r.verdict}"
        for r in document.conclusions(inp).itertuples()
    ]
    beyond_headings = [
        f"### {r.claim} (Section {r.section}): {r.verdict}"
        for r in document.judged(inp, claims.beyond_the_paper()).itertuples()
    ]
    assert headings(text) == [
        "# flockpipe: the paper, reproduced (summary)",
        "## Conclusions of the paper (1 of 14 reproduced)",
        "## Beyond the paper (not counted)",
        "## Split time",
        "## Models",
        "## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)",
        "## Table 3: speed-ups (median of repeated runs, one thread, JIT excluded)",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 20)",
        "## Model errors against their references (every N, metric, trajectory, k)",
        "## The evidence of each claim",
        *evidence_headings,
        "### Beyond the paper",
        *beyond_headings,
        "## Design with the models",
    ]
    assert "### mma-matches (Section 6): reproduced" in evidence_headings
    assert "| model | label | status |" in lines
    assert (
        "Results the paper does not claim, judged the same way; they are not among the "
        "conclusions counted above."
    ) in lines
    assert "| mmr-gmm | µM-R (GMM) | not available |" in lines
    counts = next(line for line in lines if "Verdicts:" in line)
    assert counts.endswith("Verdicts: 1 reproduced, 1 not comparable, 12 not available.")


def test_document_with_nothing_available():
    """Each absent part is marked '_not available_' (not an empty table), Table 3 says no
    speed-ups were measured, and the sensitivity heading names no N; the two verdict tables are
    there, every row not available but the kinematic mode's."""
    text = document.build_summary(inputs())
    blocks = text.split("\n## ")
    start = next(i for i, b in enumerate(blocks) if b.startswith("Section 3.2"))
    assert blocks[start : start + 4] == [
        "Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n\n_not available_\n",
        "Table 3: speed-ups (median of repeated runs, one thread, JIT excluded)\n\n"
        "_(no speed-ups measured)_\n",
        "Section 6: sensitivity to k\n\n_not available_\n",
        "Model errors against their references (every N, metric, trajectory, k)\n\n"
        "_not available_\n",
    ]
    assert blocks[-1] == document.DESIGN_POINTER.removeprefix("## ")
    conclusions, beyond = markdown_tables(text)[:2]
    assert conclusions[0] == list(document.GLANCE_COLUMNS)
    assert [r[2] for r in conclusions[2:]] == [
        NOT_COMPARABLE if name == "kinematic-mode-gain" else NOT_AVAILABLE for name in CLAIM_NAMES
    ]
    assert [r[2] for r in beyond[2:]] == [NOT_AVAILABLE] * 2


def test_verdict_table_columns_and_cells():
    """The claim, its section, verdict, cause (a dash when reproduced), deciding interval and
    verdicts at half and twice the tolerance, then the sentence, the models, the criteria, the
    computed cause and the evidence, in the order of CLAIM_COLUMNS."""
    inp = match_inputs("meanfield")
    first = document.judged(inp, claims.beyond_the_paper()).iloc[0]
    claim = claims.beyond_the_paper()[0]
    v = claim.judge(inp)
    assert list(first) == [
        "meanfield",
        "6 (not derived there)",
        REPRODUCED,
        "–",
        v.interval,
        f"{REPRODUCED} / {REPRODUCED}",
        f"“{claim.quote[0]}”",
        "mean field, µM-C (recorded)",
        claim.direction,
        claim.magnitude,
        "–",
        v.evidence,
    ]
    assert shape(v.interval) == "mean field M_d N = 4: 5 % […]"
    assert shape(v.evidence) == (
        "direction: M_d over N = 4, 10, 20: mean field 1.05 -> 1.575 -> 2.1, µM-C (recorded) "
        "1 -> 1.5 -> 2; Spearman rho 1 […]; magnitude: (mean field - µM-C (recorded)) / µM-C "
        "(recorded) on M_d: N = 4: 0.05 […], N = 10: 0.05 […], N = 20: 0.05 […] (tolerance "
        "+-20 %)"
    )


def test_each_claims_evidence_section():
    """The sentence, the models, both tests, the verdicts at half and twice the tolerance, the
    computed cause and the evidence, as a list under the claim's heading."""
    inp = match_inputs("meanfield")
    text = document.build_summary(inp)
    claim = claims.beyond_the_paper()[0]
    v = claim.judge(inp)
    assert (
        "### meanfield (Section 6 (not derived there)): reproduced\n\n"
        f"- The paper says: “{claim.quote[0]}”\n- Models: mean field, µM-C (recorded)\n"
        f"- Direction test: {claim.direction}\n- Magnitude test: {claim.magnitude}\n"
        "- Verdict at half / twice the tolerance: reproduced / reproduced\n"
        f"- Computed cause: –\n- Evidence: {v.evidence}\n"
    ) in text
