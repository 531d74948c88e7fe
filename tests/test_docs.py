"""The documentation holds: the small-study overlay of the README is a valid config whose DAG
builds with the documented command, every relative link of README.md and docs/*.md leads to a
file (and heading) that exists, the repository points at nothing outside itself, and
docs/conclusions.md quotes the sentences and sections that results/summary.md judges."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
from smk_helpers import load_yaml, merge

from flockpipe.configcheck import check_config, validate_config

ROOT = Path(__file__).resolve().parents[1]
OVERLAY = ROOT / "config" / "examples" / "small-study.yaml"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
# Built from parts, so that this file does not contain what it looks for.
FOREIGN = ("../" + "shared", "DESIGN" + ".md", "SCENARIO" + ".md")


def overlay_config() -> dict:
    return merge(load_yaml(ROOT / "config" / "config.yaml"), load_yaml(OVERLAY))


def test_the_small_study_overlay_is_a_valid_config():
    """Schema and cross-key rules, as the Snakefile checks them before any job runs."""
    config = overlay_config()
    validate_config(config)
    check_config(config)


def test_the_small_study_overlay_changes_what_the_readme_says_it_changes():
    over = load_yaml(OVERLAY)
    assert over["controller"] == {"k_nav": 0.2}
    assert over["experiment"]["n_robots"] == [4, 20]
    assert "small-study.yaml" in (ROOT / "README.md").read_text()


@pytest.mark.workflow
def test_the_documented_small_study_command_builds_its_dag(tmp_path):
    """`snakemake -n all --configfile OVERLAY --directory DIR`: the target before the option."""
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "all", "-s", str(ROOT / "Snakefile")]
        + ["--configfile", str(OVERLAY), "--directory", str(tmp_path), "--nocolor"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text[-3000:]
    assert "results/sim/mma/eight/N20.metrics.parquet" in text
    assert "N100" not in text


def slug(heading: str) -> str:
    """The anchor GitHub gives a Markdown heading."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    lines = path.read_text().splitlines()
    return {slug(line.lstrip("#")) for line in lines if re.match(r"#{1,6} ", line)}


def relative_links(path: Path):
    for target in LINK.findall(path.read_text()):
        if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
            continue
        yield target


@pytest.mark.parametrize("doc", DOCS, ids=[str(d.relative_to(ROOT)) for d in DOCS])
def test_every_relative_link_leads_to_a_file_that_exists(doc):
    broken = []
    for target in relative_links(doc):
        file, _, anchor = target.partition("#")
        dest = (doc.parent / file).resolve() if file else doc
        if not dest.exists():
            broken.append(f"{target} (no such file)")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target} (no such heading)")
    assert not broken, f"{doc.relative_to(ROOT)}: broken links {broken}"


def test_the_docs_the_readme_names_are_linked():
    readme = set(relative_links(ROOT / "README.md"))
    for doc in ("docs/design.md", "docs/scenario.md", "docs/artifacts.md"):
        assert doc in readme, f"README.md does not link {doc}"


def test_no_tracked_file_points_outside_the_repository():
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    found = []
    for name in filter(None, listed.split("\0")):
        path = ROOT / name
        if not path.is_file():
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        found += [f"{name}: {word}" for word in FOREIGN if word in text]
    assert not found, found


def doc_table_rows(path: Path, first_cell: str) -> dict[str, list[str]]:
    """The rows of the Markdown tables of ``path`` whose header starts with ``first_cell``,
    keyed by their first cell (a cell boundary is a '|' not escaped by a backslash)."""
    rows, inside = {}, False
    for line in path.read_text().splitlines():
        if not line.startswith("|"):
            inside = False
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        if cells[0] == first_cell:
            inside = True
        elif inside and set(cells[0]) != {"-"}:
            rows[cells[0]] = cells
    return rows


def test_docs_conclusions_quote_the_claims_the_summary_judges():
    """docs/conclusions.md lists every claim of claims.claims() (and every result beyond the
    paper) with the section and the sentences that the summary quotes."""
    from flockpipe.analysis.summary import claims as summary_claims

    def quoted(claim) -> str:
        return " … ".join(f'"{q}"' for q in claim.quote)

    doc = ROOT / "docs" / "conclusions.md"
    claims = doc_table_rows(doc, "claim")
    assert list(claims) == [c.name for c in summary_claims.claims()]
    for c in summary_claims.claims():
        assert claims[c.name][1:3] == [c.section, quoted(c)], c.name
    beyond = doc_table_rows(doc, "result")
    assert list(beyond) == [c.name for c in summary_claims.beyond_the_paper()]
    for c in summary_claims.beyond_the_paper():
        assert beyond[c.name][1].startswith(quoted(c)), c.name
