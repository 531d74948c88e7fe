"""The measured explanation of each miss, as ``docs/why-models-miss.md`` concludes it.

Each section (``## title``) of that page is one miss: a hypothesis, a one-change ablation, its
numbers, and a closing line ``**Conclusion:** ...``. ``results/summary.md`` quotes those lines:
in the cause column of the claims whose verdict the miss explains (:data:`EXPLAINED_BY`), and in
its section "Why our numbers differ", every one of them. The page is an input of the summary
rule, so an edited conclusion reruns the summary.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

WHY_DOC = "docs/why-models-miss.md"

EXPLAINED_BY: dict[str, tuple[str, ...]] = {
    "calibrated-match": (
        "uM-R (GMM) overestimates M_d at N = 40 and 100",
        "uM-C (recorded) falls short of uM-A at N = 100",
    ),
    "geometric-similar": ("uM-C (geometric) gives the same M_d at N = 40 and 100",),
    "table1-trends": ("Table 1: p_A-F rises with N where the paper's falls",),
    "kinematics-significant": ("Section 3.2: the kinematics p-values at N = 20 and 100",),
    "kinematics-cost": ("The kinematics cost",),
}
"""Per claim, the titles of the sections of :data:`WHY_DOC` that explain its miss."""

_CONCLUSION = re.compile(r"^\*\*Conclusion:\*\*\s*(.+)$")


def conclusions(markdown: str) -> dict[str, str]:
    """Section title -> its one-line conclusion, for every ``## `` section of ``markdown`` that
    has a ``**Conclusion:**`` line (the first one counts)."""
    found: dict[str, str] = {}
    title = None
    for line in markdown.splitlines():
        if line.startswith("## "):
            title = line[3:].strip()
            continue
        m = _CONCLUSION.match(line.strip())
        if m and title is not None and title not in found:
            found[title] = m.group(1).strip()
    return found


def claim_causes(
    markdown: str, explained_by: Mapping[str, Sequence[str]] = EXPLAINED_BY
) -> dict[str, str]:
    """Claim name -> the conclusions of the sections that explain it, joined by '; ', each
    with the section it comes from. A title :data:`WHY_DOC` lacks is an error naming it, so
    that a renamed section cannot silently drop a cause."""
    found = conclusions(markdown)
    out = {}
    for claim, titles in explained_by.items():
        missing = [t for t in titles if t not in found]
        if missing:
            raise ValueError(
                f"{WHY_DOC} has no section with a **Conclusion:** line titled "
                + ", ".join(repr(t) for t in missing)
                + f" (named for claim {claim!r} in flockpipe.analysis.causes.EXPLAINED_BY)"
            )
        out[claim] = "; ".join(f"{found[t]} ({WHY_DOC}: {t})" for t in titles)
    return out


def conclusions_markdown(markdown: str) -> str:
    """Every miss of :data:`WHY_DOC` and its one-line conclusion, as a Markdown table."""
    rows = ["| miss | conclusion (" + WHY_DOC + ") |", "|---|---|"]
    for title, line in conclusions(markdown).items():
        rows.append(f"| {title} | {line.replace('|', chr(92) + '|')} |")
    return "\n".join(rows) + "\n"
