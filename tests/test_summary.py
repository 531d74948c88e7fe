"""results/summary.md builds from small synthetic inputs, and marks each conclusion correctly."""

import re

import numpy as np
import pandas as pd
import pytest
from synthetic_runs import per_run_table

from flockpipe import stats, summary
from flockpipe.speedups import SPEEDUP_COLUMNS

SMALL = {"ns": (4, 10, 20), "sens_n": 20, "n_runs": 12, "sd": 0.005}


def speedups(values):
    rows = [
        {
            "model": m,
            "n": n,
            "steps": 2400,
            "warmup_s": 0.1,
            "wall_s": 120 / v,
            "speedup": v,
            "paper_speedup": np.nan,
        }
        for (m, n), v in values.items()
    ]
    return pd.DataFrame(rows, columns=list(SPEEDUP_COLUMNS))


@pytest.fixture(scope="module")
def inputs():
    # uM-A within 0.01 of sub-uM; nokin clearly shifted from uM-A; uM-R far off and widest
    per_run = per_run_table(
        {"submicro": 0.0, "mma": 0.01, "mma-nokin": 0.03, "mmr-gmm": 0.2},
        **SMALL,
        sd_of={"mmr-gmm": 0.05},
    )
    errors = stats.model_errors(per_run)
    speed = {}
    for n in (4, 10, 20):
        speed |= {
            ("submicro", n): 20 / n,
            ("mma", n): 400 / n,
            ("mma-nokin", n): 530 / n,
            ("mmr-gmm", n): 1000.0,
        }
    return summary.Inputs(
        errors=errors,
        kinematics=stats.kinematics_test(per_run),
        speedups=speedups(speed),
        sensitivity=stats.sensitivity(errors, 20, [3, 5, 19]),
        models=["submicro", "mma", "mma-nokin", "mmr-gmm"],
        extra_tables={"Table 1: test": pd.DataFrame({"p": [0.1, 0.2]})},
    )


def status_of(concl, claim_start):
    row = concl[concl["claim"].str.startswith(claim_start)]
    assert len(row) == 1, claim_start
    return row["status"].iloc[0]


def test_conclusions_are_marked_from_the_numbers(inputs):
    concl = summary.conclusions(inputs)
    assert len(concl) == len(summary.CLAIMS)
    assert status_of(concl, "Modelling kinematics") == summary.REPRODUCED
    assert status_of(concl, "uM-A matches the sub-uM") == summary.REPRODUCED
    assert status_of(concl, "The sub-uM vs uM-A discrepancy") == summary.NOT_REPRODUCED
    assert status_of(concl, "Omitting kinematics") == summary.REPRODUCED  # 1 - 400/530 = 25 %
    assert status_of(concl, "uM-R has the highest") == summary.REPRODUCED
    assert status_of(concl, "uM-A is about one order") == summary.REPRODUCED
    assert status_of(concl, "uM-R's gain over uM-A grows") == summary.REPRODUCED
    # uM-C and the mean field were not run
    assert status_of(concl, "Calibrated uM-R and uM-C") == summary.NOT_AVAILABLE
    assert status_of(concl, "Speed-ups order") == summary.NOT_AVAILABLE
    assert status_of(concl, "A macroscopic") == summary.NOT_AVAILABLE
    # every conclusion carries the numbers behind it
    assert concl["evidence"].str.len().min() > 10


def test_a_far_off_model_is_not_reproduced(inputs):
    per_run = per_run_table({"mma": 0.0, "mmr-gmm": 0.2, "mmc-recorded": 0.0}, **SMALL)
    inp = summary.Inputs(
        errors=stats.model_errors(per_run),
        kinematics=inputs.kinematics,
        speedups=inputs.speedups,
        sensitivity=inputs.sensitivity,
        models=["mma", "mmr-gmm", "mmc-recorded"],
    )
    concl = summary.conclusions(inp)
    assert status_of(concl, "Calibrated uM-R and uM-C") == summary.NOT_REPRODUCED


def test_summary_markdown_has_every_section(inputs):
    text = summary.build_summary(inputs)
    for heading in (
        "## Models",
        "## Conclusions of the paper",
        "## Section 3.2",
        "## Table 3",
        "## Table 1: test",
        "## Section 6: sensitivity to k (N = 20)",
        "## Model errors",
    ):
        assert heading in text
    assert "| meanfield | mean field | not available |" in text
    assert "| mma | µM-A | available |" in text
    assert "x 100 |" in text  # uM-A at N = 4: 400 / 4
    tables = markdown_tables(text)
    assert len(tables) == 7  # models, conclusions, 3.2, Table 3, Table 1: test, 6, errors
    assert_well_formed(tables)


def test_summary_builds_when_nothing_is_available():
    empty = pd.DataFrame(columns=list(stats.COMPARISON_COLUMNS))
    inp = summary.Inputs(
        errors=empty, kinematics=empty, sensitivity=empty, speedups=speedups({}), models=[]
    )
    text = summary.build_summary(inp)
    concl = summary.conclusions(inp)
    assert (concl["status"] == summary.NOT_AVAILABLE).all()
    assert "0 of" in text


def test_markdown_table_formats_numbers():
    df = pd.DataFrame({"a": [1, 2], "b": [0.000012345, np.nan], "c": ["x", "y"]})
    text = summary.markdown_table(df)
    assert text.splitlines()[0] == "| a | b | c |"
    assert "1.23e-05" in text and "| 2 | – | y |" in text
    assert summary.markdown_table(df.iloc[:0]) == "_(empty)_\n"


def test_table3_markdown_puts_the_paper_beside_ours():
    df = pd.DataFrame(
        {
            "model": ["mma"],
            "n": [4],
            "steps": [2400],
            "warmup_s": [0.1],
            "wall_s": [0.5],
            "speedup": [240.0],
            "paper_speedup": [200.0],
        }
    )
    assert "| 4 | x 240 (paper x 200) |" in summary.table3_markdown(df)


def test_sensitivity_claim_needs_urm_to_degrade_most_with_k():
    per_run = per_run_table({"submicro": 0.0, "mma": 0.01, "mmr-gmm": 0.3}, **SMALL)
    is_mmr = per_run["model"] == "mmr-gmm"
    models = ["submicro", "mma", "mmr-gmm"]

    def inputs_with_mmr_trend(slope):
        runs = per_run.copy()
        for metric in ("mc", "md"):
            runs.loc[is_mmr, metric] += slope * runs.loc[is_mmr, "k"]
        errors = stats.model_errors(runs)
        return summary.Inputs(
            errors=errors,
            kinematics=errors.iloc[:0],
            speedups=speedups({}),
            sensitivity=stats.sensitivity(errors, 20, [3, 5, 19]),
            models=models,
        )

    grows, shrinks = inputs_with_mmr_trend(0.01), inputs_with_mmr_trend(-0.01)
    assert status_of(summary.conclusions(grows), "k in the metric") == summary.REPRODUCED
    assert status_of(summary.conclusions(shrinks), "k in the metric") == summary.NOT_REPRODUCED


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


def test_pipes_inside_cells_are_escaped():
    text = summary.markdown_table(pd.DataFrame({"criterion": ["|a - b| < 1"]}))
    assert text.splitlines()[2] == "| \\|a - b\\| < 1 |"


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


def test_summary_of_every_model_has_well_formed_tables():
    """With every model present, every claim's evidence is written (pipes included), and every
    table row still has its header's cell count."""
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
    speed = {(m, n): (i + 1) * 100.0 / n for i, m in enumerate(models) for n in SMALL["ns"]}
    inp = summary.Inputs(
        errors=errors,
        kinematics=stats.kinematics_test(per_run),
        speedups=speedups(speed),
        sensitivity=stats.sensitivity(errors, 20, [3, 5, 19]),
        models=list(models),
        extra_tables={
            "Table 1: test": pd.DataFrame(
                {"Unnamed: 0": ["x", "y"], "p": ["0.123456789", "0.2"], "q": ["a|b", "c"]}
            )
        },
    )
    concl = summary.conclusions(inp)
    assert not (concl["status"] == summary.NOT_AVAILABLE).any(), concl
    text = summary.build_summary(inp)
    assert "\\|sub-uM - uM-A\\|" in text  # evidence with pipes, escaped
    tables = markdown_tables(text)
    assert len(tables) == 7
    assert_well_formed(tables)
    conclusions_table = tables[1]
    assert conclusions_table[0] == ["section", "claim", "criterion", "status", "evidence"]
    assert len(conclusions_table) == 2 + len(summary.CLAIMS)


# --- each claim at the boundary of its criterion: one input just inside, one just outside ----

TOL = {"mc": 0.0625, "md": 0.125}  # binary fractions: a boundary value is exactly the tolerance
COLUMNS = list(stats.COMPARISON_COLUMNS)


def up(x):
    """The next float above x."""
    return float(np.nextafter(x, np.inf))


def down(x):
    """The next float below x."""
    return float(np.nextafter(x, -np.inf))


def comparison_row(model, n, metric, abs_error=0.0, **fields):
    """One row of a comparison table (stats.compare): ``model`` against its reference."""
    mean_model = fields.pop("mean_model", 0.5)
    mean_ref = mean_model - abs_error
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
        "error": abs_error,
        "abs_error": abs_error,
        "rel_error": abs_error / abs(mean_ref) if mean_ref else np.nan,
        "u": 50.0,
        "p": 0.5,
    }
    row.update(fields)
    return row


def table(rows):
    return pd.DataFrame(rows, columns=COLUMNS)


def claim_inputs(errors=(), kinematics=(), speed=None, sensitivity=(), **kw):
    return summary.Inputs(
        errors=table(list(errors)),
        kinematics=table(list(kinematics)),
        speedups=speedups(speed or {}),
        sensitivity=table(list(sensitivity)),
        models=[],
        tol=TOL,
        **kw,
    )


def verdict(inp, claim_start):
    return status_of(summary.conclusions(inp), claim_start)


def flips(claim_start, make, inside, outside):
    """The claim is reproduced on make(inside) and not reproduced on make(outside)."""
    assert verdict(make(inside), claim_start) == summary.REPRODUCED, inside
    assert verdict(make(outside), claim_start) == summary.NOT_REPRODUCED, outside


def test_every_claim_has_a_boundary_test():
    tested = {
        "Modelling kinematics",
        "The sub-uM vs uM-A discrepancy",
        "Omitting kinematics",
        "uM-A matches the sub-uM",
        "Calibrated uM-R and uM-C",
        "Geometric reasoning",
        "uM-R has the highest",
        "Speed-ups order",
        "sub-uM kinematic mode",
        "uM-A is about one order",
        "uM-R's gain over uM-A grows",
        "uM-C reaches speed-ups",
        "k in the metric",
        "A macroscopic",
    }
    claims = [c[1] for c in summary.CLAIMS]
    assert len(claims) == len(tested)
    for start in tested:
        assert sum(c.startswith(start) for c in claims) == 1, start


def test_kinematics_significance_at_alpha():
    """p < alpha on M_c at every N; p = alpha is not significant; M_d's p is not looked at."""

    def make(p):
        rows = [
            comparison_row("mma-nokin", 4, "mc", p=0.001, reference="mma"),
            comparison_row("mma-nokin", 10, "mc", p=p, reference="mma"),
            comparison_row("mma-nokin", 10, "md", p=0.9, reference="mma"),
        ]
        return claim_inputs(kinematics=rows, alpha=0.05)

    flips("Modelling kinematics", make, down(0.05), 0.05)


def test_discrepancy_larger_than_kinematics_difference():
    """|sub-uM - uM-A| > |kin - nokin| on M_c at every N: equality is not larger."""

    def make(gap):
        kin = [comparison_row("mma-nokin", n, "mc", 0.02, reference="mma") for n in (4, 10)]
        errors = [comparison_row("mma", 4, "mc", 0.5), comparison_row("mma", 10, "mc", gap)]
        return claim_inputs(errors=errors, kinematics=kin)

    flips("The sub-uM vs uM-A discrepancy", make, up(0.02), 0.02)


@pytest.mark.parametrize(
    "inside, outside",
    [(849.0, 851.0), (651.0, 649.0)],  # savings 15.1 % | 14.9 %, and 34.9 % | 35.1 %
    ids=["lower-15%", "upper-35%"],
)
def test_kinematics_saving_within_15_to_35_percent(inside, outside):
    def make(kin):
        speed = {}
        for n in (4, 10):
            speed |= {("mma", n): kin, ("mma-nokin", n): 1000.0}
        return claim_inputs(speed=speed)

    flips("Omitting kinematics", make, inside, outside)


@pytest.mark.parametrize(
    "kin",
    [
        # 1 - kin / 1000 averages to exactly 0.15 (the float nearest 15 %) over these N = 4, 10, 20
        (849.9999999999993, 850.0000000000001, 850.0000000000007),
        (650.0, 650.0),  # exactly 0.35 at two N
    ],
    ids=["exactly-15%", "exactly-35%"],
)
def test_kinematics_saving_bounds_are_inclusive(kin):
    """A mean saving of exactly 15 % or exactly 35 % is within the 15-35 % criterion."""
    speed = {}
    for n, k in zip((4, 10, 20), kin, strict=False):
        speed |= {("mma", n): k, ("mma-nokin", n): 1000.0}
    assert verdict(claim_inputs(speed=speed), "Omitting kinematics") == summary.REPRODUCED


MATCH_CLAIMS = {
    "uM-A matches the sub-uM": [("mma", "mc"), ("mma", "md")],
    "Calibrated uM-R and uM-C": [("mmr-gmm", "mc"), ("mmr-gmm", "md"), ("mmc-recorded", "md")],
    "Geometric reasoning": [("mmr-lattice", "mc"), ("mmr-lattice", "md"), ("mmc-geometric", "md")],
}


@pytest.mark.parametrize(
    "claim, model, metric",
    [(c, m, met) for c, parts in MATCH_CLAIMS.items() for m, met in parts],
)
def test_match_claims_at_their_tolerance(claim, model, metric):
    """|error| <= tol at every N on each metric of each model: |error| = tol matches, the next
    float above does not; rows of the other trajectory or another k are not looked at."""

    def make(err):
        rows = []
        for m, met in MATCH_CLAIMS[claim]:
            for n in (4, 10):
                rows.append(
                    comparison_row(m, n, met, err if (m, met, n) == (model, metric, 10) else 0)
                )
                rows.append(comparison_row(m, n, met, 1.0, traj="static"))
                rows.append(comparison_row(m, n, met, 1.0, k=5))
        return claim_inputs(errors=rows)

    flips(claim, make, TOL[metric], up(TOL[metric]))


@pytest.mark.parametrize("rival", ["submicro", "mma", "mmc-recorded"])
def test_urm_widest_at_every_n_and_metric(rival):
    """uM-R (GMM) has the largest std over runs in every (N, metric) of the main trajectory and
    k, among models and references alike: one rival just above it in one case is enough to fail
    (a reference of another model, uM-R's own reference, or another model)."""
    std = {"submicro": 0.01, "mma": 0.02, "mmc-recorded": 0.03}
    std[rival] = 0.1

    def make(s):
        rows = [
            comparison_row("mma", 4, "md", std_model=std["mma"], std_ref=std["submicro"]),
            comparison_row("mmr-gmm", 4, "md", std_model=s, std_ref=std["mma"]),
            comparison_row(
                "mmc-recorded", 4, "md", std_model=std["mmc-recorded"], std_ref=std["mma"]
            ),
            comparison_row("mma", 4, "mc", std_model=0.05, std_ref=0.03),
            comparison_row("mmr-gmm", 4, "mc", std_model=0.2, std_ref=0.05),
            comparison_row("mmr-gmm", 4, "mc", std_model=0.0, std_ref=0.05, traj="static"),
            comparison_row("mmr-gmm", 4, "mc", std_model=0.0, std_ref=0.05, k=5),
        ]
        return claim_inputs(errors=rows)

    flips("uM-R has the highest", make, up(0.1), down(0.1))


ORDER = ["submicro", "mma", "mmr-gmm", "mmc-recorded"]


@pytest.mark.parametrize("pair", [0, 1, 2], ids=["subuM<uMA", "uMA<uMR", "uMR<uMC"])
def test_speedups_order_is_strict(pair):
    """sub-uM < uM-A < uM-R < uM-C at every N: one pair equal at one N breaks the order."""

    def make(value):
        speed = {(m, 4): v for m, v in zip(ORDER, (1.0, 10.0, 100.0, 1000.0), strict=True)}
        vals = [1.0, 10.0, 100.0, 1000.0]
        vals[pair + 1] = value
        speed |= {(m, 10): v for m, v in zip(ORDER, vals, strict=True)}
        return claim_inputs(speed=speed)

    base = [1.0, 10.0, 100.0, 1000.0][pair]
    flips("Speed-ups order", make, up(base), base)


def test_speedups_order_reversed_is_not_reproduced():
    reversed_order = (1000.0, 100.0, 10.0, 1.0)
    speed = {(m, n): v for n in (4, 10) for m, v in zip(ORDER, reversed_order, strict=True)}
    assert verdict(claim_inputs(speed=speed), "Speed-ups order") == summary.NOT_REPRODUCED


def test_submicro_kinematic_mode_gain():
    """speed-up of sub-uM (kin) > sub-uM at every N: equal is no gain."""

    def make(kin):
        speed = {("submicro", 4): 10.0, ("submicro", 10): 10.0}
        speed |= {("submicro-kin", 4): 12.0, ("submicro-kin", 10): kin}
        return claim_inputs(speed=speed)

    flips("sub-uM kinematic mode", make, up(10.0), 10.0)


def test_uma_order_of_magnitude_at_ratio_5():
    """uM-A / sub-uM >= 5 at every N: exactly 5 passes, just under 5 does not."""

    def make(mma):
        speed = {("submicro", 4): 2.0, ("submicro", 10): 2.0}
        speed |= {("mma", 4): 100.0, ("mma", 10): mma}
        return claim_inputs(speed=speed)

    flips("uM-A is about one order", make, 10.0, down(10.0))


def test_urm_gain_grows_from_smallest_to_largest_n():
    """uM-R / uM-A at the largest N > at the smallest; the N between do not count."""

    def make(mmr_at_20):
        speed = {("mma", n): 100.0 for n in (4, 10, 20)}
        speed |= {("mmr-gmm", 4): 200.0, ("mmr-gmm", 10): 50.0, ("mmr-gmm", 20): mmr_at_20}
        return claim_inputs(speed=speed)

    flips("uM-R's gain over uM-A grows", make, up(200.0), 200.0)


def test_urm_gain_claim_does_not_depend_on_row_order():
    """The claim compares the smallest and the largest N, not the table's first and last rows."""
    speed = {("mma", 20): 10.0, ("mma", 4): 100.0, ("mmr-gmm", 20): 30.0, ("mmr-gmm", 4): 100.0}
    # ratio 1 at N = 4, 3 at N = 20: the gain grows, whatever order the rows come in
    assert verdict(claim_inputs(speed=speed), "uM-R's gain over uM-A grows") == summary.REPRODUCED


def test_umc_speedups_of_thousands():
    """uM-C (recorded) >= 1000 at every N: exactly 1000 passes."""

    def make(v):
        return claim_inputs(speed={("mmc-recorded", 4): 5000.0, ("mmc-recorded", 10): v})

    flips("uM-C reaches speed-ups", make, 1000.0, down(1000.0))


def sensitivity_rows(growth):
    """Sensitivity rows at N = 20, k = 19, 5, 3 (unsorted): |error| 0 at k = 3, growth[model,
    metric] at k = 19 and half of it at k = 5."""
    rows = []
    for (model, metric), g in growth.items():
        for k, e in ((19, g), (5, g / 2), (3, 0.0)):
            rows.append(comparison_row(model, 20, metric, e, k=k))
    return rows


def test_sensitivity_other_models_grow_at_most_the_tolerance():
    """Every model but uM-R: growth of |error| from the smallest to the largest k <= tol; uM-R
    (lattice) may exceed it (it is excepted), as long as uM-R (GMM) grows most."""

    def make(g):
        growth = {
            ("mma", "mc"): g,
            ("mma", "md"): 0.0,
            ("mmr-lattice", "mc"): 0.25,
            ("mmr-gmm", "mc"): 0.5,
            ("mmr-gmm", "md"): 0.5,
        }
        return claim_inputs(sensitivity=sensitivity_rows(growth))

    flips("k in the metric", make, TOL["mc"], up(TOL["mc"]))


def test_sensitivity_urm_must_grow_most():
    """uM-R (GMM) grows at least as much as every other model on every metric: equal is enough,
    the next float below is not."""

    def make(g):
        growth = {("mma", "mc"): 0.0, ("mma", "md"): 0.03125, ("mmr-gmm", "mc"): 0.5}
        growth[("mmr-gmm", "md")] = g
        return claim_inputs(sensitivity=sensitivity_rows(growth))

    flips("k in the metric", make, 0.03125, down(0.03125))


def test_meanfield_within_the_md_tolerance_of_umc():
    """|mean field - uM-C (recorded)| on M_d <= tol at every N: = tol passes, above does not."""

    def make(mf):
        rows = [
            comparison_row("mmc-recorded", 4, "md", mean_model=0.5),
            comparison_row("mmc-recorded", 10, "md", mean_model=0.5),
            comparison_row("meanfield", 4, "md", mean_model=0.5),
            comparison_row("meanfield", 10, "md", mean_model=mf),
            comparison_row("meanfield", 10, "md", mean_model=0.0, traj="static"),
            comparison_row("meanfield", 10, "md", mean_model=0.0, k=5),
        ]
        return claim_inputs(errors=rows)

    flips("A macroscopic", make, 0.625, up(0.625))
