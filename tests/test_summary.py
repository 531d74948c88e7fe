"""results/summary.md builds from small synthetic inputs, and judges each of the paper's claims
by its direction and magnitude tests: every claim is tried on one input just inside and one just
outside each of its two criteria, with the verdict and the cause asserted."""

import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import per_run_table

from flockpipe import registry, stats, summary
from flockpipe.speedups import PAPER_SPEEDUPS, SPEEDUP_COLUMNS
from flockpipe.summary import DIFFERS, NOT_AVAILABLE, NOT_REPRODUCED, REPRODUCED

SMALL = {"ns": (4, 10, 20), "sens_n": 20, "n_runs": 12, "sd": 0.005}


def speedups(values, paper=None):
    """A speed-up table: ``values`` and ``paper`` map (model, N) to our and the paper's figure."""
    rows = [
        {
            "model": m,
            "n": n,
            "steps": 2400,
            "warmup_s": 0.1,
            "wall_s": 120 / v,
            "cpu_s": 120 / v,
            "speedup": v,
            "paper_speedup": (paper or {}).get((m, n), np.nan),
        }
        for (m, n), v in values.items()
    ]
    return pd.DataFrame(rows, columns=list(SPEEDUP_COLUMNS))


def every_model_inputs(**kw):
    """Synthetic runs of every model (uM-R widest), with the paper's Table 3 as our speed-ups."""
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
    per_run = per_run_table(models, **SMALL, sd_of={"mmr-gmm": 0.05})
    errors = stats.model_errors(per_run)
    table3 = {(m, n): float(v) for m, by_n in PAPER_SPEEDUPS.items() for n, v in by_n.items()}
    table3 |= {("mma-nokin", n): v / 0.75 for (m, n), v in table3.items() if m == "mma"}
    return summary.Inputs(
        errors=errors,
        kinematics=stats.kinematics_test(per_run),
        speedups=speedups(table3),
        sensitivity=stats.sensitivity(errors, 20, [3, 5, 19]),
        models=list(models),
        **kw,
    )


CLAIM_NAMES = [
    "kinematics-significant",
    "kinematics-cost",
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


def test_claims_are_built_per_call_with_their_quotes_and_models():
    """claims() builds a new table at each call (no table at import), one claim per name; each
    quotes its sentence, names its models and states both criteria."""
    first, second = summary.claims(), summary.claims()
    assert [c.name for c in first] == CLAIM_NAMES
    assert [c.name for c in summary.beyond_the_paper()] == BEYOND_NAMES
    assert first[0] is not second[0]
    for c in first + summary.beyond_the_paper():
        assert c.quote and all(len(q) > 20 for q in c.quote), c.name
        assert c.models and c.direction and c.magnitude, c.name


def test_section6_claims_concern_the_gmm_and_recorded_variants():
    """Section 6's uM-R is the GMM variant and its uM-C the recorded one: the lattice and the
    geometric variants are rivals of no Section 6 claim (only of 'geometric reasoning')."""
    for c in summary.claims():
        if c.name != "geometric-similar":
            assert not {"mmr-lattice", "mmc-geometric", "meanfield"} & set(c.models), c.name


# The text cells of each claim's row in results/summary.md: the section its sentence stands in,
# the sentence as the paper prints it (its math as text, µM-A for $\mu M-A$), the models by
# their labels and the two criteria. docs/conclusions.md gives the same sections and sentences.
CLAIM_TEXT = {
    "kinematics-significant": (
        "3.2",
        "“the impact of accurately simulating kinematics for this case study is statistically "
        "significant, [...] even though the discrepancy between the submicroscopic model and µM-A "
        "is larger than this difference”",
        "µM-A, µM-A (no kin), sub-µM",
        "µM-A with vs without kinematics: Mann-Whitney p < alpha on M_c at one N at least",
        "|µM-A (no kin) - µM-A| < |µM-A - sub-µM| on M_c for most N",
    ),
    "kinematics-cost": (
        "3.2",
        "“the kinematics could be omitted, resulting in a ~25% reduction of the computational "
        "cost in our implementation”",
        "µM-A, µM-A (no kin)",
        "mean over N of 1 - t(no kin)/t(kin) > 0",
        "that mean within 15-35 %",
    ),
    "mma-matches": (
        "6",
        "“the µM-A matches well with the submicroscopic simulator for both metrics”",
        "µM-A, sub-µM",
        "on M_c and M_d, µM-A's mean moves from the smallest to the largest N as sub-µM's",
        "|µM-A - sub-µM| within the tolerance at every N, on M_c and M_d",
    ),
    "calibrated-match": (
        "6",
        "“both calibrated models, µM-R and µM-C, closely match the calibration baseline”",
        "µM-R (GMM), µM-C (recorded), µM-A",
        "µM-R (GMM) on M_c and M_d, µM-C (recorded) on M_d: mean moves from the smallest to the "
        "largest N as µM-A's",
        "|model - µM-A| within the tolerance at every N",
    ),
    "geometric-similar": (
        "4.2.1, 5.2.2, 6",
        "“using geometrical reasoning results in similar performances”",
        "µM-R (lattice), µM-C (geometric), µM-A",
        "µM-R (lattice) on M_c (Figure 13), µM-C (geometric) on M_d (Figure 8): mean moves from "
        "the smallest to the largest N as µM-A's",
        "|model - µM-A| within the tolerance at every N",
    ),
    "mmr-precision": (
        "6",
        "“µM-R includes a significant standard deviation” … "
        "“µM-R has the highest standard deviation”",
        "µM-R (GMM), sub-µM, µM-A, µM-C (recorded)",
        "µM-R (GMM)'s std over runs above each other Figure 14 model's in most (N, metric) cases",
        "its variance above the widest rival's, one-sided F-test p < alpha, in most cases",
    ),
    "submicro-scales-badly": (
        "6",
        "“as soon as robot numbers increase, a submicroscopic simulation cannot provide a high "
        "amount of speedup”",
        "sub-µM",
        "sub-µM's speed-up at the largest N below that at the smallest",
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
        "µM-R (GMM) / µM-A speed-up larger at the largest N than at the smallest",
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
        "at the sensitivity N, µM-R (GMM)'s |error| grows from the smallest to the largest k "
        "more than µM-A's and µM-C (recorded)'s, in most (N, metric) cases",
        "µM-A's and µM-C (recorded)'s growth within the tolerance, µM-R (GMM)'s beyond it, in "
        "most cases",
    ),
    "meanfield": (
        "6 (not derived there)",
        "“Given the linearity of the µM-C model in our scenario, a macroscopic version of it can "
        "be derived easily.”",
        "mean field, µM-C (recorded)",
        "on M_d, the mean field's mean moves from the smallest to the largest N as µM-C "
        "(recorded)'s",
        "|mean field - µM-C (recorded)| within the M_d tolerance at every N",
    ),
    "lattice-md": (
        "5.2.2 (M_c only there)",
        "“Figure 13 shows the resulting performance for µM-R using a Gaussian noise with σ = 0.2 "
        "in comparison to µM-A”",
        "µM-R (lattice), µM-A",
        "on M_d, µM-R (lattice)'s mean moves from the smallest to the largest N as µM-A's",
        "|µM-R (lattice) - µM-A| within the M_d tolerance at every N",
    ),
}


@pytest.mark.parametrize("name", CLAIM_NAMES + BEYOND_NAMES)
def test_a_claims_row_states_its_section_sentence_models_and_criteria(name):
    """The section, the quoted sentence, the models and both criteria of a claim's row (in
    results/summary.md, whatever its verdict) are the ones of CLAIM_TEXT."""
    claim_list = summary.claims() if name in CLAIM_NAMES else summary.beyond_the_paper()
    rows = summary.judged(claim_inputs(), claim_list)
    row = rows.iloc[[c.name for c in claim_list].index(name)]
    assert tuple(row[list(summary.CLAIM_COLUMNS[:5])]) == CLAIM_TEXT[name]


def test_the_criteria_state_the_thresholds_their_tests_use():
    """The numbers in the criteria text are the constants the measures compare with."""
    text = {c.name: f"{c.direction} / {c.magnitude}" for c in summary.claims()}
    low, high = summary.SAVING_WITHOUT_KINEMATICS
    assert f"within {100 * low:.0f}-{100 * high:.0f} %" in text["kinematics-cost"]
    assert f"less than {summary.SLIGHT_GAIN}x faster" in text["kinematic-mode-gain"]
    assert f"below x {summary.HIGH_SPEEDUP:.0f} " in text["submicro-scales-badly"]
    for name, orders in (("mma-one-order", 1), ("mmc-four-orders", 4)):
        lo, hi = (f"10^{np.log10(b):g}" for b in summary.orders_of_magnitude(orders))
        assert f"in {lo}-{hi} for most N" in text[name]


# --- the paper's own evidence passes each criterion it reports -------------------------------

SPEED_CLAIMS = [
    "submicro-scales-badly",
    "kinematic-mode-gain",
    "mma-one-order",
    "mmr-further",
    "mmc-four-orders",
]


# The paper's Table 3 entry of uM-C (recorded) at N = 10.
PAPER_MMC_10 = float(PAPER_SPEEDUPS["mmc-recorded"][10])


@pytest.mark.parametrize("name", SPEED_CLAIMS)
def test_the_papers_table3_reproduces_every_speedup_claim(name):
    """Table 3 of the paper, taken as our speed-ups, passes every speed-up claim: the paper does
    not find every effect at every N (the kinematic mode gains nothing at N = 40 and 100; uM-A is
    200x faster than sub-uM at N = 100), and the criteria say 'for most N'."""
    table3 = {(m, n): float(v) for m, by_n in PAPER_SPEEDUPS.items() for n, v in by_n.items()}
    assert verdict(claim_inputs(speed=table3), name) == (REPRODUCED, "–")


# --- the document ----------------------------------------------------------------------------


def test_conclusions_table_has_a_row_per_claim():
    concl = summary.conclusions(every_model_inputs())
    assert list(concl.columns) == list(summary.CLAIM_COLUMNS)
    assert len(concl) == len(CLAIM_NAMES)
    assert set(concl["verdict"]) <= set(summary.VERDICTS)
    assert not (concl["verdict"] == NOT_AVAILABLE).any(), concl
    assert concl["the paper says"].str.startswith("“").all()
    assert (concl.loc[concl["verdict"] == REPRODUCED, "cause"] == "–").all()
    assert (concl.loc[concl["verdict"] != REPRODUCED, "cause"].str.len() > 20).all()


def test_summary_markdown_has_every_section():
    inp = every_model_inputs(extra_tables={"Table 1: test": pd.DataFrame({"p": [0.1, 0.2]})})
    text = summary.build_summary(inp)
    for heading in (
        "## Models",
        "## Conclusions of the paper",
        "## Beyond the paper (not counted)",
        "## Section 3.2",
        "## Table 3",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 20)",
        "## Model errors",
        "## Design with the models",
    ):
        assert heading in text
    assert "`snakemake -j2 design`" in text and "results/design/summary.md" in text
    assert "| meanfield | mean field | available |" in text
    assert "| mma | µM-A | available |" in text
    assert f"x {PAPER_SPEEDUPS['mma'][4]:.0f} |" in text  # uM-A at N = 4 in Table 3
    tables = markdown_tables(text)
    assert len(tables) == 8  # models, conclusions, beyond, 3.2, Table 3, Table 1, 6, errors
    assert_well_formed(tables)
    assert tables[1][0] == list(summary.CLAIM_COLUMNS)
    assert len(tables[1]) == 2 + len(CLAIM_NAMES)
    assert len(tables[2]) == 2 + len(BEYOND_NAMES)


def test_beyond_the_paper_is_not_counted():
    """A reproduced mean field adds nothing to 'N of M reproduced', and no row of the paper's
    conclusions is about it."""
    rows = [match_row("meanfield", n, "md", 0.5, 0.5) for n in (4, 10)]
    rows += [match_row("mmc-recorded", n, "md", 0.5, 0.5) for n in (4, 10)]
    inp = claim_inputs(errors=rows)
    assert verdict(inp, "meanfield") == (REPRODUCED, "–")
    text = summary.build_summary(inp)
    assert f"## Conclusions of the paper (0 of {len(CLAIM_NAMES)} reproduced)" in text
    beyond = summary.judged(inp, summary.beyond_the_paper())
    assert list(beyond["verdict"]) == [REPRODUCED, NOT_AVAILABLE]
    assert "mean field" not in " ".join(summary.conclusions(inp)["models"])


def test_summary_builds_when_nothing_is_available():
    empty = pd.DataFrame(columns=list(stats.COMPARISON_COLUMNS))
    inp = summary.Inputs(
        errors=empty, kinematics=empty, sensitivity=empty, speedups=speedups({}), models=[]
    )
    text = summary.build_summary(inp)
    concl = summary.conclusions(inp)
    assert (concl["verdict"] == NOT_AVAILABLE).all()
    assert f"0 of {len(CLAIM_NAMES)} reproduced" in text
    assert_well_formed(markdown_tables(text))


def test_markdown_table_formats_numbers():
    df = pd.DataFrame({"a": [1, 2], "b": [0.000012345, np.nan], "c": ["x", "y"]})
    text = summary.markdown_table(df)
    assert text.splitlines()[0] == "| a | b | c |"
    assert "1.23e-05" in text and "| 2 | – | y |" in text
    assert summary.markdown_table(df.iloc[:0]) == "_(empty)_\n"


def test_table3_markdown_puts_the_paper_beside_ours():
    df = speedups({("mma", 4): 240.0}, paper={("mma", 4): 200.0})
    assert "| 4 | x 240 (paper x 200) |" in summary.table3_markdown(df)


def test_pipes_inside_cells_are_escaped():
    text = summary.markdown_table(pd.DataFrame({"criterion": ["|a - b| < 1"]}))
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
    table = summary.markdown_table(summary.tidy_table(csv))
    assert table == (
        "| quantity | N=4 | N=10 |\n"
        "|---|---|---|\n"
        "| p_R-F | – | 0.4868 |\n"
        "| count_R-F | 0/0 | 368/756 |\n"
        "| V [m/s] | 0.157 | 0.181 |\n"
    )


def test_a_table_indexed_by_its_row_labels_keeps_them():
    indexed = pd.DataFrame({"N=4": [0.123456]}, index=pd.Index(["p_F-R"], name="p"))
    assert summary.markdown_table(summary.tidy_table(indexed)).splitlines() == [
        "| p | N=4 |",
        "|---|---|",
        "| p_F-R | 0.1235 |",
    ]
    unnamed = pd.DataFrame({"N=4": [1.0]}, index=["p_F-R"])
    assert summary.markdown_table(summary.tidy_table(unnamed)).splitlines()[0] == (
        "| quantity | N=4 |"
    )
    blank = pd.DataFrame({"N=4": [1.0]}, index=pd.Index(["p_F-R"], name=""))
    assert summary.markdown_table(summary.tidy_table(blank)).splitlines()[0] == (
        "| quantity | N=4 |"
    )


# --- Markdown tables: every row has as many cells as its header ------------------------------


def markdown_tables(text):
    """Each block of consecutive lines starting with '|', as lists of cells per line (a cell
    boundary is a '|' not escaped by a backslash)."""
    tables, block = [], []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            assert line.endswith("|") and not line.endswith("\\|"), line
            block.append([c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]])
        elif block:
            tables.append(block)
            block = []
    return tables


def assert_well_formed(tables):
    for table in tables:
        header, rule, *rows = table
        assert len(header) >= 1 and rule == ["---"] * len(header), (header, rule)
        assert all(header), header  # every column has a header
        assert not any(h.startswith("Unnamed") for h in header), header
        assert rows, header
        for row in rows:
            assert len(row) == len(header), (header, row)


def test_markdown_table_cells_are_counted_with_escaped_pipes():
    tables = markdown_tables(summary.markdown_table(pd.DataFrame({"a": ["|x| < 1"], "b": [2]})))
    assert tables == [[["a", "b"], ["---", "---"], ["\\|x\\| < 1", "2"]]]
    with pytest.raises(AssertionError):
        assert_well_formed([[["a", "b"], ["---", "---"], ["1", "2", "3"]]])


def test_no_table_cell_has_more_than_4_significant_digits():
    """Every number in every table of a full summary, Table 1 from its CSV included, has at most
    4 significant digits (integers such as N, k and counts excepted)."""
    csv = pd.DataFrame({"Unnamed: 0": ["p"], "N=4": ["0.48677248677248675"]})
    text = summary.build_summary(every_model_inputs(extra_tables={"Table 1": csv}))
    for table in markdown_tables(text):
        for row in table[2:]:
            for cell in row:
                for number in re.findall(r"\d[\d,]*\.\d+(?:e[+-]\d+)?", cell):
                    digits = re.sub(r"e.*", "", number).replace(",", "").replace(".", "")
                    assert len(digits.lstrip("0")) <= 4, (cell, number)


# --- each claim at the boundary of its criteria ----------------------------------------------

TOL = {"mc": 0.0625, "md": 0.125}  # binary fractions: a boundary value is exactly the tolerance
COLUMNS = list(stats.COMPARISON_COLUMNS)


def up(x):
    """The next float above x."""
    return float(np.nextafter(x, np.inf))


def down(x):
    """The next float below x."""
    return float(np.nextafter(x, -np.inf))


def comparison_row(model, n, metric, error=0.0, **fields):
    """One row of a comparison table (stats.compare): ``model`` against its reference."""
    mean_model = fields.pop("mean_model", 0.5)
    mean_ref = mean_model - error
    row = {
        "model": model,
        "reference": stats.REFERENCES.get(model, "submicro"),
        "traj": "eight",
        "n": n,
        "k": 3,
        "metric": metric,
        "n_model": 10,
        "n_ref": 10,
        "mean_model": mean_model,
        "std_model": 0.01,
        "mean_ref": mean_ref,
        "std_ref": 0.01,
        "error": error,
        "abs_error": abs(error),
        "rel_error": error / abs(mean_ref) if mean_ref else np.nan,
        "u": 50.0,
        "p": 0.5,
    }
    row.update(fields)
    return row


def match_row(model, n, metric, mean_model, mean_ref, **fields):
    """A comparison row with the two means given (error = their difference)."""
    return comparison_row(model, n, metric, mean_model - mean_ref, mean_model=mean_model, **fields)


def table(rows):
    return pd.DataFrame(rows, columns=COLUMNS)


def claim_inputs(errors=(), kinematics=(), speed=None, sensitivity=(), paper=None, **kw):
    return summary.Inputs(
        errors=table(list(errors)),
        kinematics=table(list(kinematics)),
        speedups=speedups(speed or {}, paper),
        sensitivity=table(list(sensitivity)),
        models=[],
        tol=TOL,
        **kw,
    )


def judge(inp, name):
    """The verdict of the claim (or result beyond the paper) called ``name``."""
    (claim,) = [c for c in summary.claims() + summary.beyond_the_paper() if c.name == name]
    return claim.judge(inp)


def verdict(inp, name):
    """(status, cause) of the claim called ``name``."""
    v = judge(inp, name)
    return v.status, v.cause


def flips(name, make, inside, outside, expected, inside_status=REPRODUCED):
    """Just inside the criterion, ``make(inside)`` gets ``inside_status`` (reproduced, or
    differing in magnitude where the other test cannot hold at the same boundary); just outside,
    ``make(outside)`` gets ``expected``: (status, cause)."""
    assert judge(make(inside), name).status == inside_status, inside
    assert verdict(make(outside), name) == expected, outside


# --- Section 3.2 -----------------------------------------------------------------------------


def kinematics_inputs(p=(0.5, 0.001, 0.001), gap=(0.5, 0.5, 0.01)):
    """uM-A without vs with kinematics at N = 4, 10, 20 (shift 0.02 on M_c, p-values ``p``) and
    uM-A against sub-uM (misses ``gap``); M_d's p-value is 0.9 and not looked at."""
    ns = (4, 10, 20)
    kin = [
        comparison_row("mma-nokin", n, "mc", 0.02, reference="mma", p=pn)
        for n, pn in zip(ns, p, strict=True)
    ]
    kin.append(comparison_row("mma-nokin", 10, "md", 0.0, reference="mma", p=0.9))
    misses = [match_row("mma", n, "mc", g, 0.0) for n, g in zip(ns, gap, strict=True)]
    return claim_inputs(errors=misses, kinematics=kin, alpha=0.05)


def test_kinematics_significant_at_one_n_at_least():
    """Direction: p < alpha on M_c at one N at least (p = alpha is not significant)."""
    flips(
        "kinematics-significant",
        lambda p: kinematics_inputs(p=(0.5, p, 0.5)),
        down(0.05),
        0.05,
        (
            NOT_REPRODUCED,
            "µM-A with and without kinematics do not differ significantly on M_c at any N: "
            "N = 4: p = 0.5, no kin - kin 0.02 m = 2 std over runs (10 and 10 runs), "
            "N = 10: p = 0.05, no kin - kin 0.02 m = 2 std over runs (10 and 10 runs), "
            "N = 20: p = 0.5, no kin - kin 0.02 m = 2 std over runs (10 and 10 runs)",
        ),
    )


def test_kinematics_smaller_than_the_model_gap_at_most_n():
    """Magnitude: |no kin - kin| < |uM-A - sub-uM| for most N: smaller at N = 4 (0.02 vs 0.5),
    not at N = 20 (0.02 vs 0.01); equal at N = 10 is not smaller."""
    flips(
        "kinematics-significant",
        lambda g: kinematics_inputs(gap=(0.5, g, 0.01)),
        up(0.02),
        0.02,
        (
            DIFFERS,
            "the kinematics change M_c by more than µM-A misses sub-µM at 2 of 3 N: "
            "N = 10: 0.02 vs 0.02 (1x), N = 20: 0.02 vs 0.01 (2x)",
        ),
    )


def saving_inputs(kin, nokin=1000.0, ns=(4, 10)):
    """uM-A timed at ``kin`` with and ``nokin`` without kinematics at each N of ``ns``."""
    speed = {}
    for n, k in zip(ns, np.broadcast_to(kin, len(ns)), strict=True):
        speed |= {("mma", n): float(k), ("mma-nokin", n): nokin}
    return claim_inputs(speed=speed)


def test_omitting_kinematics_saves_cost():
    """Direction: the mean saving 1 - t(no kin)/t(kin) is above 0 (none is no saving)."""
    assert verdict(saving_inputs(down(1000.0)), "kinematics-cost")[0] == DIFFERS
    assert verdict(saving_inputs(1000.0), "kinematics-cost") == (
        NOT_REPRODUCED,
        "omitting kinematics makes µM-A 0 % slower on average, not cheaper "
        "(N = 4: 0 %, N = 10: 0 %)",
    )
    assert verdict(saving_inputs(1100.0), "kinematics-cost")[1] == (
        "omitting kinematics makes µM-A 10 % slower on average, not cheaper "
        "(N = 4: -10 %, N = 10: -10 %)"
    )


@pytest.mark.parametrize(
    "inside, outside, cause",
    [
        (849.0, 851.0, "14.9 % on average, 10.1 points below"),  # savings 15.1 % | 14.9 %
        (651.0, 649.0, "35.1 % on average, 10.1 points above"),  # 34.9 % | 35.1 %
    ],
    ids=["lower-15%", "upper-35%"],
)
def test_kinematics_saving_within_15_to_35_percent(inside, outside, cause):
    """Magnitude: "~25%" is a mean saving within 15-35 %."""
    flips(
        "kinematics-cost",
        saving_inputs,
        inside,
        outside,
        (DIFFERS, f"omitting kinematics saves {cause} the paper's ~25 % (15 %-35 %)"),
    )


@pytest.mark.parametrize(
    "kin",
    [
        # 1 - kin / 1000 averages to exactly 0.15 (the float nearest 15 %) over these N = 4, 10, 20
        (849.9999999999993, 850.0000000000001, 850.0000000000007),
        # 1 - 650 / 1000 is the float nearest 35 %, and so is its mean over N = 4, 10 (over
        # three N the mean of it is one float below)
        (650.0, 650.0),
    ],
    ids=["exactly-15%", "exactly-35%"],
)
def test_kinematics_saving_bounds_are_inclusive(kin):
    """A mean saving of exactly 15 % or exactly 35 % is within the 15-35 % criterion."""
    inp = saving_inputs(kin, ns=(4, 10, 20)[: len(kin)])
    speed = inp.speedups.set_index(["model", "n"])["speedup"]
    saving = (1 - speed["mma"] / speed["mma-nokin"]).mean()
    assert saving in summary.SAVING_WITHOUT_KINEMATICS
    assert verdict(inp, "kinematics-cost") == (REPRODUCED, "–")


# --- Section 6: accuracy ---------------------------------------------------------------------

MATCH_CLAIMS = {
    "mma-matches": [("mma", "submicro", "mc"), ("mma", "submicro", "md")],
    "calibrated-match": [("mmr-gmm", "mma", "mc"), ("mmr-gmm", "mma", "md")]
    + [("mmc-recorded", "mma", "md")],
    "geometric-similar": [("mmr-lattice", "mma", "mc"), ("mmc-geometric", "mma", "md")],
    "meanfield": [("meanfield", "mmc-recorded", "md")],
    "lattice-md": [("mmr-lattice", "mma", "md")],
}
MATCH_CASES = [(c, *pair) for c, pairs in MATCH_CLAIMS.items() for pair in pairs]


def match_inputs(claim, changed, model_at_10=None, ref_at_10=0.0):
    """Every pair of ``claim`` at N = 4 and 10 with means 0, but: the reference of the pair
    ``changed`` is ``ref_at_10`` at N = 10 (the models compared with it follow it) and its model
    ``model_at_10`` (None: it follows too). A reference that is itself a model of the paper gets
    its own rows; rows of the other trajectory and another k are far off, and come first."""
    model_c, ref_c, metric_c = changed

    def ref_mean(ref, metric, n):
        return ref_at_10 if (ref, metric, n) == (ref_c, metric_c, 10) else 0.0

    def model_mean(model, ref, metric, n):
        moved = (model, metric, n) == (model_c, metric_c, 10) and model_at_10 is not None
        return model_at_10 if moved else ref_mean(ref, metric, n)

    pairs = MATCH_CLAIMS[claim]
    rows = []
    for model, ref, metric in pairs:
        for n in (4, 10):
            rows.append(match_row(model, n, metric, 1.0, 0.0, traj="static"))
            rows.append(match_row(model, n, metric, 1.0, 0.0, k=5))
            rows.append(
                match_row(
                    model, n, metric, model_mean(model, ref, metric, n), ref_mean(ref, metric, n)
                )
            )
    for ref, metric in sorted({(r, m) for _, r, m in pairs if r != "submicro"}):
        rows += [match_row(ref, n, metric, ref_mean(ref, metric, n), 0.0) for n in (4, 10)]
    return claim_inputs(errors=rows)


def label(model):
    return registry.MODELS[model].label


@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_match_follows_the_reference_over_n(claim, model, ref, metric):
    """Direction: from the smallest to the largest N the model moves the way its reference does
    (the reference rises by twice the tolerance: the model rising by the least float follows it,
    staying put does not; it then misses by about twice the tolerance, so the magnitude differs)."""
    m, rise = summary.METRICS[metric], 2 * TOL[metric]
    flips(
        claim,
        lambda v: match_inputs(claim, (model, ref, metric), v, rise),
        up(0.0),
        0.0,
        (
            NOT_REPRODUCED,
            f"{label(model)}'s {m} stays put from N = 4 to 10 while {label(ref)}'s rises by {rise}",
        ),
        inside_status=DIFFERS,
    )


def test_a_reference_moving_by_the_tolerance_gives_no_direction():
    """A reference that moves by the tolerance or less has no direction to follow: uM-A staying
    put while sub-uM's M_c rises by the tolerance is reproduced, by the next float above not."""
    pair = ("mma", "submicro", "mc")
    flips(
        "mma-matches",
        lambda r: match_inputs("mma-matches", pair, 0.0, r),
        TOL["mc"],
        up(TOL["mc"]),
        (NOT_REPRODUCED, "µM-A's M_c stays put from N = 4 to 10 while sub-µM's rises by 0.0625"),
    )


@pytest.mark.parametrize("claim, model, ref, metric", MATCH_CASES)
def test_match_within_the_tolerance_at_every_n(claim, model, ref, metric):
    """Magnitude: |model - reference| <= tol at every N: = tol matches, the next float above
    does not; rows of the other trajectory or another k are not looked at."""
    m, tol = summary.METRICS[metric], TOL[metric]
    flips(
        claim,
        lambda e: match_inputs(claim, (model, ref, metric), e),
        tol,
        up(tol),
        (
            DIFFERS,
            f"{label(model)} misses {label(ref)} on {m} beyond the tolerance {tol} at "
            f"N = 10 by {tol} ({tol} vs 0, 1x)",
        ),
    )


def test_match_needs_two_n_for_a_trend():
    rows = [match_row("mma", 4, metric, 0.0, 0.0) for metric in ("mc", "md")]
    assert verdict(claim_inputs(errors=rows), "mma-matches") == (
        NOT_AVAILABLE,
        "needs µM-A and sub-µM at two N at least",
    )


# --- Section 6: precision --------------------------------------------------------------------


def precision_inputs(mmr_std_at_10, rival, rival_std=0.1):
    """uM-R (GMM) and uM-C (recorded) against uM-A, uM-A against sub-uM, on M_d at N = 4, 10, 20,
    10 runs each: uM-R is far widest at N = 4, ``mmr_std_at_10`` at N = 10 against ``rival``'s
    ``rival_std`` (the others 0.01), and narrowest at N = 20."""
    std = {"submicro": 0.01, "mma": 0.01, "mmc-recorded": 0.01}
    rows = []
    for n, mmr in ((4, 1.0), (10, mmr_std_at_10), (20, 0.001)):
        at_n = std | ({rival: rival_std} if n == 10 else {})
        rows += [
            comparison_row("mma", n, "md", std_model=at_n["mma"], std_ref=at_n["submicro"]),
            comparison_row("mmc-recorded", n, "md", std_model=at_n["mmc-recorded"]),
            comparison_row("mmr-gmm", n, "md", std_model=mmr, std_ref=at_n["mma"]),
            comparison_row("mmr-lattice", n, "md", std_model=10.0),  # not a rival
            comparison_row("mmr-gmm", n, "md", std_model=0.0, traj="static"),
        ]
    return claim_inputs(errors=rows)


@pytest.mark.parametrize("rival", ["submicro", "mma", "mmc-recorded"])
def test_mmr_widest_in_most_cases(rival):
    """Direction: uM-R (GMM) has the largest std in most (N, metric) cases, against Figure 14's
    models (a reference included); the lattice variant and the other trajectory do not count.
    Just inside, its std at N = 10 is not significantly larger: the magnitude differs."""
    flips(
        "mmr-precision",
        lambda s: precision_inputs(s, rival),
        up(0.1),
        0.1,
        (
            NOT_REPRODUCED,
            "µM-R (GMM) has the largest std over runs in 1 of 3 cases; "
            f"N = 10 M_d: {label(rival)} 0.1 vs 0.1 (1x), N = 20 M_d: sub-µM 0.01 vs 0.001 (10x)",
        ),
        inside_status=DIFFERS,
    )


def test_mmr_significantly_wider_in_most_cases():
    """Magnitude: uM-R's variance is above the widest rival's with a one-sided F-test p < alpha
    in most cases; at N = 10 the std ratio is set just above and just below p = alpha."""
    from scipy.stats import f

    critical = float(np.sqrt(f.isf(0.05, 9, 9)))  # std ratio with p = 0.05 at 10 vs 10 runs
    flips(
        "mmr-precision",
        lambda ratio: precision_inputs(0.1 * ratio, "mma"),
        critical * (1 + 1e-9),
        critical * (1 - 1e-9),
        (
            DIFFERS,
            "µM-R (GMM)'s std is not significantly above the widest rival's in 2 of 3 cases: "
            f"N = 10 M_d: {0.1 * critical:.4g} vs µM-A 0.1 ({critical:.3g}x, 10 vs 10 runs), "
            "p = 0.05, N = 20 M_d: 0.001 vs sub-µM 0.01 (0.1x, 10 vs 10 runs), p = 1",
        ),
    )


def test_mmr_variance_with_p_equal_to_alpha_is_not_significant():
    """p = alpha is not p < alpha: alpha set to the very p-value of the case at N = 10."""
    inp = precision_inputs(0.2, "mma")
    own, rival = summary.Spread("mmr-gmm", 0.2, 10), summary.Spread("mma", 0.1, 10)
    p = summary._f_test(own, rival)
    assert judge(replace(inp, alpha=p), "mmr-precision").status == DIFFERS
    assert judge(replace(inp, alpha=up(p)), "mmr-precision").status == REPRODUCED


# --- Section 6: speed-ups --------------------------------------------------------------------


def ratio_inputs(fast, slow, ratios, paper=None):
    """Speed-ups of ``slow`` 1 and of ``fast`` ``ratios[N]`` (so that their ratio is exact)."""
    speed = {(slow, n): 1.0 for n in ratios} | {(fast, n): float(r) for n, r in ratios.items()}
    return claim_inputs(speed=speed, paper=paper)


def submicro_inputs(values, paper=None):
    return claim_inputs(speed={("submicro", n): v for n, v in values.items()}, paper=paper)


def test_submicro_speedup_falls_with_n():
    """Direction: sub-uM's speed-up at the largest N is below that at the smallest."""
    flips(
        "submicro-scales-badly",
        lambda v: submicro_inputs({4: 9.0, 10: 2.0, 20: v}),
        down(9.0),
        9.0,
        (
            NOT_REPRODUCED,
            "sub-µM's speed-up does not fall with N: sub-µM x 9 at N = 4, x 9 at N = 20",
        ),
    )


def test_submicro_speedup_low_above_the_smallest_n():
    """Magnitude: below x 10 for most N above the smallest (x 10 is one order of magnitude); the
    cause compares with the paper's Table 3."""
    flips(
        "submicro-scales-badly",
        lambda v: submicro_inputs({4: 100.0, 10: 5.0, 20: v, 40: 50.0}, {("submicro", 40): 0.5}),
        down(10.0),
        10.0,
        (
            DIFFERS,
            "sub-µM still runs N = 20: x 10, N = 40: x 50, not below x 10 (one order of "
            "magnitude); our sub-µM runs 100x as fast as the paper's (Table 3)",
        ),
    )


def test_kinematic_mode_gain_at_most_n():
    """Direction: sub-uM (kin) faster than sub-uM for most N (equal is no gain)."""
    flips(
        "kinematic-mode-gain",
        lambda r: ratio_inputs("submicro-kin", "submicro", {4: 1.2, 10: r, 20: 1.0}),
        up(1.0),
        1.0,
        (
            NOT_REPRODUCED,
            "sub-µM (kin) is not faster than sub-µM for most N: "
            "N = 4: 1.2x, N = 10: 1x, N = 20: 1x",
        ),
    )


def test_kinematic_mode_gain_is_slight():
    """Magnitude: less than 1.5x faster for most N; the cause names the mechanism."""
    flips(
        "kinematic-mode-gain",
        lambda r: ratio_inputs("submicro-kin", "submicro", {4: 1.2, 10: r, 20: 25.0}),
        down(1.5),
        1.5,
        (
            DIFFERS,
            "sub-µM (kin) is 1.5x to 25x faster than sub-µM, not slightly (< 1.5x): without MuJoCo "
            "and its contact dynamics, the kinematic mode skips the physics",
        ),
    )


@pytest.mark.parametrize(
    "name, fast, slow, inside_status",
    [
        # just inside, the ratio at N = 10 is about 1: not one order of magnitude
        ("mma-one-order", "mma", "submicro", DIFFERS),
        ("mmr-further", "mmr-gmm", "mma", REPRODUCED),
    ],
)
def test_faster_at_most_n(name, fast, slow, inside_status):
    """Direction of uM-A over sub-uM and of uM-R over uM-A: faster for most N."""
    flips(
        name,
        lambda r: ratio_inputs(fast, slow, {4: 0.5, 10: r, 20: 5.0}),
        up(1.0),
        1.0,
        (
            NOT_REPRODUCED,
            f"{label(fast)} is not faster than {label(slow)} for most N: N = 4: 0.5x, "
            "N = 10: 1x, N = 20: 5x",
        ),
        inside_status,
    )


@pytest.mark.parametrize(
    "inside, outside, shown, orders",
    [(10**0.5, down(10**0.5), "3.16x", "0.5"), (down(10**1.5), 10**1.5, "31.6x", "1.5")],
    ids=["lower", "upper"],
)
def test_mma_one_order_of_magnitude_over_submicro(inside, outside, shown, orders):
    """Magnitude: the uM-A / sub-uM ratio rounds to one order of magnitude (10^0.5 included,
    10^1.5 not) for most N; the cause compares both models with the paper's Table 3."""
    paper = {("mma", 20): 26.0, ("submicro", 20): 2.0}
    flips(
        "mma-one-order",
        lambda r: ratio_inputs("mma", "submicro", {4: 10.0, 10: r, 20: 1000.0}, paper),
        inside,
        outside,
        (
            DIFFERS,
            f"µM-A is {shown} to 1000x faster than sub-µM at N = 10, N = 20, "
            f"{orders} to 3 orders of magnitude, not 1; our µM-A runs 38.5x as fast as the "
            "paper's (Table 3), our sub-µM runs 0.5x as fast as the paper's (Table 3)",
        ),
    )


def test_mmr_gain_grows_from_the_smallest_to_the_largest_n():
    """Magnitude: uM-R / uM-A larger at the largest N than at the smallest; the N between do not
    count, whatever the order of the rows."""
    flips(
        "mmr-further",
        lambda r: ratio_inputs("mmr-gmm", "mma", {20: r, 10: 0.5, 4: 2.0}),
        up(2.0),
        2.0,
        (DIFFERS, "µM-R (GMM)'s gain over µM-A does not grow with N: 2x at N = 4, 2x at N = 20"),
    )


def test_mmr_gain_needs_two_n():
    assert verdict(ratio_inputs("mmr-gmm", "mma", {4: 2.0}), "mmr-further") == (
        NOT_AVAILABLE,
        "needs the speed-ups of µM-A and µM-R (GMM) at two N at least",
    )


def mmc_inputs(mmc, mmr_at_10=10.0, paper=None):
    """uM-C (recorded) timed at ``mmc[N]``; Table 3's other models slower (x 1 to x 200), but
    uM-R (GMM) at N = 10, ``mmr_at_10``."""
    speed = {("mmc-recorded", n): v for n, v in mmc.items()}
    for n in mmc:
        speed |= {("submicro", n): 1.0, ("submicro-kin", n): 1.1, ("mma", n): 10.0}
        speed |= {("mmr-gmm", n): mmr_at_10 if n == 10 else 200.0}
    return claim_inputs(speed=speed, paper=paper)


def test_mmc_fastest_at_most_n():
    """Direction: uM-C (recorded) has Table 3's largest speed-up for most N."""
    flips(
        "mmc-four-orders",
        lambda v: mmc_inputs({4: 5000.0, 10: v, 20: 100.0}, mmr_at_10=4000.0),
        up(4000.0),
        4000.0,
        (
            NOT_REPRODUCED,
            "µM-C (recorded) is not the fastest for most N: N = 10: µM-R (GMM) x 4000 vs x 4000, "
            "N = 20: µM-R (GMM) x 200 vs x 100",
        ),
    )


@pytest.mark.parametrize(
    "inside, outside, shown, orders, ours",
    [
        (down(10**4.5), 10**4.5, "x 31,620", "4.5", "3.72x"),
        (10**3.5, down(10**3.5), "x 3162", "3.5", "0.372x"),
    ],
    ids=["upper", "lower"],
)
def test_mmc_four_orders_of_magnitude(inside, outside, shown, orders, ours):
    """Magnitude: uM-C's speed-up rounds to four orders of magnitude (10^3.5 included, 10^4.5
    not) for most N; the cause compares it with the paper's Table 3."""
    flips(
        "mmc-four-orders",
        lambda v: mmc_inputs(
            {4: 5000.0, 10: v, 20: 300.0}, paper={("mmc-recorded", 10): PAPER_MMC_10}
        ),
        inside,
        outside,
        (
            DIFFERS,
            f"µM-C (recorded) runs x 300 to {shown} at N = 10, N = 20, 2.5 to {orders} orders of "
            f"magnitude, not 4; our µM-C (recorded) runs {ours} as fast as the paper's (Table 3)",
        ),
    )


# --- Section 6: sensitivity to k -------------------------------------------------------------


def sensitivity_rows(growth):
    """Sensitivity rows at N = 20, k = 19, 5, 3 (unsorted): |error| 0 at k = 3, growth[model,
    metric] at k = 19 and half of it at k = 5."""
    rows = []
    for (model, metric), g in growth.items():
        for k, e in ((19, g), (5, g / 2), (3, 0.0)):
            rows.append(comparison_row(model, 20, metric, e, k=k))
    return rows


IGNORED_VARIANTS = {  # Section 6 does not discuss these: their growth is not looked at
    ("mmr-lattice", "mc"): 5.0,
    ("mmc-geometric", "md"): 5.0,
    ("mma-nokin", "mc"): 5.0,
}


def test_sensitivity_mmr_degrades_most():
    """Direction: uM-R (GMM)'s |error| grows from the smallest to the largest k more than uM-A's
    and uM-C (recorded)'s, in most (N, metric) cases (here both): equal is not more."""

    def make(g):
        growth = {("mma", "mc"): 0.0, ("mma", "md"): 0.0, ("mmc-recorded", "md"): 0.125}
        growth |= {("mmr-gmm", "mc"): 0.5, ("mmr-gmm", "md"): g} | IGNORED_VARIANTS
        return claim_inputs(sensitivity=sensitivity_rows(growth))

    flips(
        "k-sensitivity",
        make,
        up(0.125),
        0.125,
        (
            NOT_REPRODUCED,
            "N = 20 M_d: µM-R (GMM)'s |error| grows by 0.125, not more than "
            "µM-C (recorded)'s 0.125",
        ),
    )


def test_sensitivity_others_within_the_tolerance():
    """Magnitude: uM-A's and uM-C (recorded)'s growth within the tolerance ('no significant
    impact'), uM-R (GMM)'s beyond it, in most cases: uM-A's M_c growth = tol passes, the next
    float above does not."""

    def make(g):
        growth = {("mma", "mc"): g, ("mma", "md"): 0.0, ("mmc-recorded", "md"): 0.0}
        growth |= {("mmr-gmm", "mc"): 0.5, ("mmr-gmm", "md"): 0.5} | IGNORED_VARIANTS
        return claim_inputs(sensitivity=sensitivity_rows(growth))

    flips(
        "k-sensitivity",
        make,
        TOL["mc"],
        up(TOL["mc"]),
        (
            DIFFERS,
            "N = 20 M_c: µM-A's |error| grows by 0.0625 from k = 3 to 19, beyond the tolerance "
            "0.0625",
        ),
    )


def test_sensitivity_the_exception_must_exceed_the_tolerance():
    """Magnitude: uM-R (GMM)'s growth beyond the tolerance, in most cases."""

    def make(g):
        growth = {("mma", "mc"): 0.0, ("mma", "md"): 0.0}
        growth |= {("mmr-gmm", "mc"): g, ("mmr-gmm", "md"): 0.5}
        return claim_inputs(sensitivity=sensitivity_rows(growth))

    flips(
        "k-sensitivity",
        make,
        up(TOL["mc"]),
        TOL["mc"],
        (
            DIFFERS,
            "N = 20 M_c: µM-R (GMM)'s |error| grows by 0.0625 from k = 3 to 19, within the "
            "tolerance 0.0625",
        ),
    )
