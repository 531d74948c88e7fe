"""results/summary.md, word for word: the headings and their order, the tables' headers and
number formats, and the exact evidence and 'not available' phrases of each conclusion.

The conclusions table is what a reader checks a claim against, so its evidence strings are
asserted whole (labels, separators, numbers as formatted), not by a keyword.
"""

import importlib

import numpy as np
import pandas as pd
import pytest
from test_summary import claim_inputs, comparison_row, speedups

from flockpipe import summary


@pytest.fixture
def fresh():
    """The summary module with its claim table built now. ``CLAIMS`` is built once, when the
    module is first imported, and the speed-up claims are closures a factory made then; reloading
    rebuilds them from the code as it stands (under mutmut, with the active mutant, which a module
    imported before the mutant was chosen would never run)."""
    return importlib.reload(summary)


def evidence(module, inp, claim_start):
    """(status, evidence) of the one conclusion whose claim starts with ``claim_start``."""
    concl = module.conclusions(inp)
    row = concl[concl["claim"].str.startswith(claim_start)]
    assert len(row) == 1, claim_start
    return row["status"].iloc[0], row["evidence"].iloc[0]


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
        (1234.5678, "1235"),  # 4 significant digits
        (9999.0, "9999"),
        (0.00099996, "0.001"),  # rounds to 4 digits first: a plain number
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


# --- the conclusions' evidence, word for word ------------------------------------------------


def test_match_evidence_and_not_available_phrases(fresh):
    """Per model and metric: the largest |error| with its N and the tolerance, then the signed
    error per N; metrics joined by '; '. A missing comparison names the model and metric, and
    every missing model of a claim is named."""
    rows = [
        comparison_row("mma", 4, "mc", 0.01),
        comparison_row("mma", 10, "mc", 0.03, error=-0.03),
        comparison_row("mma", 4, "md", 0.0),
        comparison_row("mma", 10, "md", 0.125),
    ]
    inp = claim_inputs(errors=rows)
    assert evidence(fresh, inp, "uM-A matches the sub-uM") == (
        summary.REPRODUCED,
        "µM-A mc: max |error| 0.03 at N = 10 (tolerance 0.0625); per N 4: 0.01, 10: -0.03; "
        "µM-A md: max |error| 0.125 at N = 10 (tolerance 0.125); per N 4: 0, 10: 0.125",
    )
    assert evidence(fresh, inp, "Calibrated uM-R and uM-C") == (
        summary.NOT_AVAILABLE,
        "no mmr-gmm vs reference comparison on mc; no mmc-recorded vs reference comparison on md",
    )


def test_match_evidence_of_two_models(fresh):
    """A claim on two models joins their evidence with '; ', each under its label."""
    rows = [
        comparison_row("mmr-gmm", 4, "mc", 0.5),
        comparison_row("mmr-gmm", 4, "md", 0.0),
        comparison_row("mmc-recorded", 4, "md", 0.25),
    ]
    assert evidence(fresh, claim_inputs(errors=rows), "Calibrated uM-R and uM-C") == (
        summary.NOT_REPRODUCED,
        "µM-R (GMM) mc: max |error| 0.5 at N = 4 (tolerance 0.0625); per N 4: 0.5; "
        "µM-R (GMM) md: max |error| 0 at N = 4 (tolerance 0.125); per N 4: 0; "
        "µM-C (recorded) md: max |error| 0.25 at N = 4 (tolerance 0.125); per N 4: 0.25",
    )


def test_kinematics_evidence(fresh):
    """The p-value of M_c per N and alpha; without the comparison, what is missing."""
    kin = [
        comparison_row("mma-nokin", 4, "mc", 0.02, reference="mma", p=0.001),
        comparison_row("mma-nokin", 10, "mc", 0.02, reference="mma", p=0.0004),
    ]
    gap = [comparison_row("mma", 4, "mc", 0.5), comparison_row("mma", 10, "mc", 0.015)]
    inp = claim_inputs(errors=gap, kinematics=kin)
    assert evidence(fresh, inp, "Modelling kinematics") == (
        summary.REPRODUCED,
        "p(M_c) per N: 4: 0.001, 10: 4.00e-04 (alpha = 0.05)",
    )
    assert evidence(fresh, inp, "The sub-uM vs uM-A discrepancy") == (
        summary.NOT_REPRODUCED,
        "N=4: |sub-uM - uM-A| 0.5 vs |kin - nokin| 0.02, "
        "N=10: |sub-uM - uM-A| 0.015 vs |kin - nokin| 0.02",
    )
    empty = claim_inputs()
    assert evidence(fresh, empty, "Modelling kinematics") == (
        summary.NOT_AVAILABLE,
        "uM-A with or without kinematics missing",
    )
    assert evidence(fresh, empty, "The sub-uM vs uM-A discrepancy") == (
        summary.NOT_AVAILABLE,
        "needs sub-uM and uM-A with and without kinematics",
    )


ORDER = ["submicro", "mma", "mmr-gmm", "mmc-recorded"]


def test_speedup_evidence_at_the_common_n(fresh):
    """The speed-ups of every model of the claim per N, at the N all of them were timed at
    (sorted, whatever the row order): N = 20 lacks uM-A, N = 40 lacks sub-uM."""
    speed = {}
    for n, values in (
        (40, (None, 1e4, 1e5, 1e6)),
        (10, (2.0, 20.0, 200.0, 2000.0)),
        (20, (3.0, None, 300.0, 3000.0)),
        (4, (1.0, 10.0, 100.0, 1000.0)),
    ):
        speed |= {(m, n): v for m, v in zip(ORDER, values, strict=True) if v is not None}
    assert evidence(fresh, claim_inputs(speed=speed), "Speed-ups order") == (
        summary.REPRODUCED,
        "speed-ups: N=4: sub-µM x 1 / µM-A x 10 / µM-R (GMM) x 100 / µM-C (recorded) x 1000, "
        "N=10: sub-µM x 2 / µM-A x 20 / µM-R (GMM) x 200 / µM-C (recorded) x 2000",
    )


@pytest.mark.parametrize(
    "value, status, shown",
    [(12345.0, summary.REPRODUCED, "12,340"), (999.0, summary.NOT_REPRODUCED, "999")],
)
def test_speedup_evidence_of_a_single_model(fresh, value, status, shown):
    """One model's speed-up per N, with the verdict of its criterion (>= 1000)."""
    inp = claim_inputs(speed={("mmc-recorded", 4): value})
    expected = f"speed-ups: N=4: µM-C (recorded) x {shown}"
    assert evidence(fresh, inp, "uM-C reaches") == (status, expected)


def test_speedup_claims_not_available(fresh):
    """Without speed-ups, every model the claim needs is named; with no N in common, so is that."""
    assert evidence(fresh, claim_inputs(), "Speed-ups order") == (
        summary.NOT_AVAILABLE,
        "needs speed-ups of submicro, mma, mmr-gmm, mmc-recorded",
    )
    apart = claim_inputs(speed={("submicro", 4): 1.0, ("mma", 10): 10.0})
    assert evidence(fresh, apart, "uM-A is about one order") == (
        summary.NOT_AVAILABLE,
        "needs speed-ups of submicro, mma at a common N",
    )


# --- the document ----------------------------------------------------------------------------


def headings(text):
    return [line for line in text.splitlines() if line.startswith("#")]


def test_document_opening_and_headings_in_order():
    """The title, the paragraph that states the tolerances and alpha, and every heading in
    order: the count of reproduced conclusions (here only uM-A's match), the sensitivity N."""
    sens = [comparison_row("mma", n, "mc", 0.0, k=k) for n in (20, 10) for k in (3, 19)]
    inp = claim_inputs(
        errors=[comparison_row("mma", 4, "mc", 0.01), comparison_row("mma", 4, "md", 0.01)],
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
        "## Conclusions of the paper (1 of 14 reproduced)",
        "## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)",
        "## Table 3: speed-ups (one run, one thread, JIT excluded)",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 10, 20)",
        "## Model errors against their references (every N, metric, trajectory, k)",
    ]
    assert "| model | label | status |" in lines
    assert "| mmr-gmm | µM-R (GMM) | not available |" in lines


def test_document_with_nothing_available():
    """Each absent part is marked '_not available_' (not an empty table), Table 3 says no
    speed-ups were measured, and the sensitivity heading names no N."""
    text = summary.build_summary(claim_inputs())
    blocks = text.split("\n## ")
    assert blocks[3:] == [
        "Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n\n_not available_\n",
        "Table 3: speed-ups (one run, one thread, JIT excluded)\n\n_(no speed-ups measured)_\n",
        "Section 6: sensitivity to k\n\n_not available_\n",
        "Model errors against their references (every N, metric, trajectory, k)\n\n"
        "_not available_\n",
    ]


def test_widest_evidence_counts_only_the_cases_with_urm(fresh):
    """The (N, metric) cases without uM-R (GMM) are skipped, not an end to the count: here N = 4
    has uM-A only, and uM-R is widest at N = 10 on M_c but not on M_d."""
    rows = [
        comparison_row("mma", 4, "mc", std_model=0.5),
        comparison_row("mmr-gmm", 10, "mc", std_model=0.5, std_ref=0.01),
        comparison_row("mmr-gmm", 10, "md", std_model=0.01, std_ref=0.5),
    ]
    assert evidence(fresh, claim_inputs(errors=rows), "uM-R has the highest") == (
        summary.NOT_REPRODUCED,
        "uM-R (GMM) has the largest std over runs in 1 of 2 (N, metric) cases",
    )


def test_sensitivity_evidence(fresh):
    """|error| per k (sorted) for each model and metric, under its label (its id when it has
    none), joined by '; '."""
    rows = [
        comparison_row(model, 20, metric, e, k=k)
        for model, growth in (("mmr-gmm", 0.5), ("custom", 0.0))
        for metric in ("mc", "md")
        for k, e in ((19, growth), (3, 0.0), (5, growth / 2))
    ]
    assert evidence(fresh, claim_inputs(sensitivity=rows), "k in the metric") == (
        summary.REPRODUCED,
        "custom mc: k=3: 0, k=5: 0, k=19: 0; µM-R (GMM) mc: k=3: 0, k=5: 0.25, k=19: 0.5; "
        "custom md: k=3: 0, k=5: 0, k=19: 0; µM-R (GMM) md: k=3: 0, k=5: 0.25, k=19: 0.5",
    )


@pytest.mark.parametrize("rows", [[], [comparison_row("mma", 20, "mc", 0.0, k=3)]])
def test_sensitivity_needs_urm(fresh, rows):
    """No sensitivity table, or one without uM-R (GMM): not available, whatever the others."""
    assert evidence(fresh, claim_inputs(sensitivity=rows), "k in the metric") == (
        summary.NOT_AVAILABLE,
        "needs the sensitivity comparisons of uM-R (GMM)",
    )


def test_meanfield_evidence(fresh):
    """|M_d of the mean field - M_d of uM-C (recorded)| per N."""
    rows = [
        comparison_row(model, n, "md", mean_model=m)
        for model, means in (("mmc-recorded", (0.5, 0.5)), ("meanfield", (0.75, 0.5)))
        for n, m in zip((4, 10), means, strict=True)
    ]
    assert evidence(fresh, claim_inputs(errors=rows), "A macroscopic") == (
        summary.NOT_REPRODUCED,
        "|M_d mean field - M_d uM-C| per N: 4: 0.25, 10: 0",
    )


@pytest.mark.parametrize("present", ["meanfield", "mmc-recorded"])
def test_meanfield_needs_both_models(fresh, present):
    rows = [comparison_row(present, 4, "md", 0.0)]
    assert evidence(fresh, claim_inputs(errors=rows), "A macroscopic") == (
        summary.NOT_AVAILABLE,
        "needs the mean-field model and uM-C (recorded)",
    )


def test_kinematics_saving_evidence(fresh):
    """The saving 1 - t(nokin)/t(kin) per N and its mean, in whole percent; without both
    models, what is missing."""
    speed = {("mma", 4): 200.0, ("mma-nokin", 4): 1000.0}
    speed |= {("mma", 10): 100.0, ("mma-nokin", 10): 1000.0}
    assert evidence(fresh, claim_inputs(speed=speed), "Omitting kinematics") == (
        summary.NOT_REPRODUCED,
        "cost saved without kinematics: N=4: 80 %, N=10: 90 %; mean 85 %",
    )
    assert evidence(fresh, claim_inputs(speed={("mma", 4): 1.0}), "Omitting kinematics") == (
        summary.NOT_AVAILABLE,
        "needs speed-ups of uM-A with and without kinematics",
    )


def test_widest_claim_needs_urm(fresh):
    rows = [comparison_row("mma", 4, "mc", std_model=0.5)]
    assert evidence(fresh, claim_inputs(errors=rows), "uM-R has the highest") == (
        summary.NOT_AVAILABLE,
        "uM-R (GMM) missing",
    )
