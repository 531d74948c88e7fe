"""Which Python and library versions a set of artifacts was made with, said in one place.

Every artifact records the versions of the process that wrote it
(:func:`flockpipe.provenance.library_versions`, under the ``versions`` metadata key). Here they
are gathered over many artifacts: for ``python -m flockpipe.compare``, which reports where two
``results/`` trees were made with other versions (:func:`version_report`), and for the summary
and the report, which state the versions their numbers were made with (:func:`versions_text`).
Files written before versions were recorded count as "not recorded".
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from flockpipe.io import ArtifactError, read_metadata
from flockpipe.provenance import VERSIONS_KEY, version_label


@dataclass
class VersionCensus:
    """The versions a set of artifacts records: ``seen[name][version]`` is the number of
    artifacts made with that version of ``name`` (``"python"`` or a library; a None version:
    not installed), ``unrecorded`` the number that record no versions."""

    seen: dict[str, Counter] = field(default_factory=dict)
    unrecorded: int = 0

    @property
    def recorded(self) -> int:
        """How many artifacts record their versions."""
        return max((sum(c.values()) for c in self.seen.values()), default=0)

    def versions(self, name: str) -> list[str | None]:
        """The versions of ``name`` the artifacts were made with, the most frequent first."""
        return [v for v, _ in self.seen.get(name, Counter()).most_common()]


def census(paths: Iterable[str | Path]) -> VersionCensus:
    """The versions recorded by the Parquet artifacts among ``paths`` (other files are skipped:
    CSV and Markdown files carry no metadata)."""
    out = VersionCensus()
    for path in paths:
        if not str(path).endswith(".parquet"):
            continue
        try:
            recorded = read_metadata(path).get(VERSIONS_KEY)
        except ArtifactError:
            continue
        if recorded is None:
            out.unrecorded += 1
            continue
        for name, version in recorded.items():
            out.seen.setdefault(name, Counter())[version] += 1
    return out


def tree_census(root: str | Path) -> VersionCensus:
    """:func:`census` of every Parquet artifact under ``root`` (a ``results/`` tree)."""
    return census(sorted(p for p in Path(root).rglob("*.parquet") if not p.name.startswith(".")))


def _listing(census: VersionCensus, name: str) -> str:
    counts = census.seen.get(name, Counter())
    if len(counts) <= 1:
        return ", ".join(version_label(v) for v in counts) or "not recorded"
    return ", ".join(f"{version_label(v)} ({n} files)" for v, n in counts.most_common())


def version_report(a: str | Path, b: str | Path) -> list[str]:
    """Lines saying whether the artifacts of trees ``a`` and ``b`` were made with the same
    versions: the first line counts the names that differ; one indented line per such name
    gives each tree's versions (with file counts where a tree mixes versions); a last line
    counts the artifacts of either tree that record none."""
    ca, cb = tree_census(a), tree_census(b)
    names = list(dict.fromkeys([*ca.seen, *cb.seen]))
    moved = [n for n in names if set(ca.versions(n)) != set(cb.versions(n))]
    if moved:
        lines = [f"library versions that differ: {len(moved)}"]
        lines += [f"  {n}: {_listing(ca, n)} in {a}; {_listing(cb, n)} in {b}" for n in moved]
    else:
        same = ", ".join(f"{n} {_listing(ca, n)}" for n in names)
        lines = [f"library versions that differ: 0 ({same or 'none recorded'})"]
    if ca.unrecorded or cb.unrecorded:
        lines.append(
            f"artifacts that record no versions: {ca.unrecorded} in {a}, {cb.unrecorded} in {b}"
        )
    return lines


def versions_text(paths: Iterable[str | Path]) -> str:
    """One Markdown sentence: the Python and library versions the Parquet artifacts among
    ``paths`` were made with (several versions of a library, each with its count), and how many
    record none. For the summary's header and the report."""
    c = census(paths)
    names = list(c.seen)
    if not names:
        return "The inputs record no library versions (written before versions were recorded)."
    made = ", ".join(f"{'Python' if n == 'python' else n} {_listing(c, n)}" for n in names)
    text = f"Made with {made} (as the {c.recorded} input artifacts record)."
    if c.unrecorded:
        text += f" {c.unrecorded} input artifacts record no versions."
    return text
