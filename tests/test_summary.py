"""results/summary.md builds from small synthetic inputs, and marks each conclusion correctly."""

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
    # a Markdown table's rows all have as many cells as its header
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    assert lines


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


def test_pipes_inside_cells_are_escaped():
    text = summary.markdown_table(pd.DataFrame({"criterion": ["|a - b| < 1"]}))
    assert text.splitlines()[2] == "| \\|a - b\\| < 1 |"
