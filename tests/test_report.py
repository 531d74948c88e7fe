"""The Snakemake report of a finished run: `snakemake --report results/report.html` (README) on
the small test-config run builds, and embeds the summary, a table and the figures."""

import base64

import pytest
from conftest import snakemake_on_small_run

pytestmark = pytest.mark.workflow

# Some of the report's entries: the summary, a table, a figure of the paper and one beyond it.
ENTRIES = (
    "results/summary.md",
    "results/tables/split_time.csv",
    "results/figures/fig14a_models_mc.png",
    "results/figures/cost_accuracy.png",
)


def test_the_report_of_the_small_run_embeds_the_summary_and_the_figures(small_run, tmp_path):
    """The single-file HTML report exists and embeds each entry whole (base64, as Snakemake
    stores every file it shows), under its file name."""
    html = tmp_path / "report.html"
    snakemake_on_small_run(small_run, "--report", str(html))
    text = html.read_text()
    assert text.lstrip().lower().startswith("<!doctype html")
    for entry in ENTRIES:
        assert entry.rsplit("/", 1)[-1] in text, entry
        assert base64.b64encode((small_run / entry).read_bytes()).decode() in text, entry
