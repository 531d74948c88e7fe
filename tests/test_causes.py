"""flockpipe.analysis.causes: the one-line conclusions of docs/why-models-miss.md, quoted by the
summary."""

from pathlib import Path

import pytest

from flockpipe.analysis import causes
from flockpipe.analysis.summary import claims

ROOT = Path(__file__).resolve().parents[1]

PAGE = """# Why

## Table of ablations

| a | b |

## Model X misses at N = 100

Hypothesis ...

**Conclusion:** X's neighbourhood is too sparse | measured.

**Conclusion:** a second line does not count.

## Model Y misses

No conclusion yet.
"""


def test_conclusions_are_read_per_section():
    """Only sections with a Conclusion line, the first such line each."""
    assert causes.conclusions(PAGE) == {
        "Model X misses at N = 100": "X's neighbourhood is too sparse | measured."
    }


def test_claim_causes_name_the_section_and_refuse_a_missing_one():
    got = causes.claim_causes(PAGE, {"c": ("Model X misses at N = 100",)})
    where = f"({causes.WHY_DOC}: Model X misses at N = 100)"
    assert got == {"c": f"X's neighbourhood is too sparse | measured. {where}"}
    with pytest.raises(ValueError, match="'Model Y misses'.*claim 'c'"):
        causes.claim_causes(PAGE, {"c": ("Model Y misses",)})


def test_conclusions_markdown_escapes_pipes():
    table = causes.conclusions_markdown(PAGE)
    assert "| Model X misses at N = 100 | X's neighbourhood is too sparse \\| measured. |" in table


def test_every_explained_claim_is_a_claim_and_its_sections_exist():
    """EXPLAINED_BY names claims of the summary, and docs/why-models-miss.md has each section
    it names with a conclusion (the summary job would stop otherwise)."""
    names = {c.name for c in claims.claims()}
    assert set(causes.EXPLAINED_BY) <= names
    page = (ROOT / causes.WHY_DOC).read_text()
    got = causes.claim_causes(page)
    assert set(got) == set(causes.EXPLAINED_BY)
    assert all(len(v) > 20 for v in got.values())
