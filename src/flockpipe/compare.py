"""Do two ``results/`` trees hold the same numbers? The check behind "this change moves no number".

Every file present in either tree is compared by its data, not its bytes:

- Parquet artifacts: the table (columns, dtypes, values, row order), and the metadata keys that
  describe the data rather than the code that wrote it (the code version, git commit and
  timings are left out: :data:`VOLATILE_METADATA`);
- CSV, Markdown, TSV and text files: their text;
- figures (PNG, SVG, GIF): their bytes, reported apart, since an image may differ only in the
  metadata its writer stamps.

Tables of timings (Table 3 and the per-model speed-ups) differ from run to run by nature; files
matching ``--timed`` patterns are listed as timed, not as differences. Use::

    python -m flockpipe.compare results/ /path/to/other/results/
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

from flockpipe.io import META_KEY
from flockpipe.provenance import VERSIONS_KEY
from flockpipe.versions import version_report

VOLATILE_METADATA = frozenset(
    {"flockpipe_version", "git_commit", "git_dirty", "code_fingerprint", "wall_s", VERSIONS_KEY}
)
"""Metadata keys that name the code, the libraries or the clock, not the data
(:func:`provenance.code_version`, :func:`provenance.library_versions`, the GMM fit's wall time);
the libraries' versions are reported apart (:func:`flockpipe.versions.version_report`)."""

TIMED = (
    "speedups/*.parquet",
    "speedups.parquet",
    "tables/table3_speedups.*",
    "summary.md",
    "stats/cost_accuracy.parquet",
    "tables/cost_accuracy.csv",
    "stats/paper_table3.parquet",
    "tables/paper_table3.csv",
    "tables/paper_comparison.md",
)
"""Artifacts that hold timings, or numbers made from them (summary.md and the paper comparison
quote Table 3, the cost-accuracy map places each model by its speed-up): equal data is not
expected. Their other numbers are compared where they are made (model_errors, paper_table1,
paper_table2)."""

FIGURES = (".png", ".svg", ".gif")
TEXT = (".csv", ".md", ".tsv", ".txt", ".json", ".yaml")


def _metadata(path: Path) -> dict:
    raw = (pq.read_schema(path).metadata or {}).get(META_KEY)
    meta = json.loads(raw) if raw else {}
    return {k: v for k, v in meta.items() if k not in VOLATILE_METADATA}


def same_parquet(a: Path, b: Path) -> str | None:
    """None when the two Parquet files hold the same table and data metadata, else why not."""
    ta, tb = pd.read_parquet(a), pd.read_parquet(b)
    if list(ta.columns) != list(tb.columns):
        return f"columns {list(ta.columns)} vs {list(tb.columns)}"
    if list(ta.dtypes.astype(str)) != list(tb.dtypes.astype(str)):
        return "dtypes differ"
    if len(ta) != len(tb):
        return f"{len(ta)} vs {len(tb)} rows"
    if not ta.equals(tb):
        diff = [c for c in ta.columns if not ta[c].equals(tb[c])]
        return f"values differ in {diff}"
    ma, mb = _metadata(a), _metadata(b)
    if ma != mb:
        keys = sorted(k for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
        return f"metadata differs in {keys}"
    return None


def compare_trees(
    a: Path, b: Path, timed: Sequence[str] = TIMED
) -> dict[str, list[tuple[str, str]]]:
    """{"differ", "figures", "timed", "only"}: (relative path, reason) of every file of either
    tree that is not equal by data; ``same`` counts the equal ones as ("n", str(count))."""
    files = {p.relative_to(a).as_posix() for p in a.rglob("*") if p.is_file()}
    files |= {p.relative_to(b).as_posix() for p in b.rglob("*") if p.is_file()}
    out: dict[str, list[tuple[str, str]]] = {"differ": [], "figures": [], "timed": [], "only": []}
    same = 0
    for rel in sorted(files):
        fa, fb = a / rel, b / rel
        if not (fa.is_file() and fb.is_file()):
            out["only"].append((rel, str(a if fa.is_file() else b)))
            continue
        if rel.endswith(".parquet"):
            why = same_parquet(fa, fb)
        elif rel.endswith(TEXT):
            why = None if fa.read_text() == fb.read_text() else "text differs"
        else:
            why = None if fa.read_bytes() == fb.read_bytes() else "bytes differ"
        if why is None:
            same += 1
        elif any(fnmatch.fnmatch(rel, pat) for pat in timed):
            out["timed"].append((rel, why))
        elif rel.endswith(FIGURES):
            out["figures"].append((rel, why))
        else:
            out["differ"].append((rel, why))
    out["same"] = [("n", str(same))]
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m flockpipe.compare",
        description="Compare the data of two results/ trees; exit 1 if any artifact differs.",
    )
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    args = parser.parse_args(argv)
    for tree in (args.a, args.b):
        if not tree.is_dir():
            parser.error(f"{tree} is not a directory")
    out = compare_trees(args.a, args.b)
    print(f"same data: {out['same'][0][1]} files")
    for key, title in (
        ("differ", "DIFFERENT data"),
        ("only", "in one tree only"),
        ("figures", "figures with other bytes"),
        ("timed", "timings (expected to differ)"),
    ):
        print(f"{title}: {len(out[key])}")
        for rel, why in out[key]:
            print(f"  {rel}: {why}")
    print("\n".join(version_report(args.a, args.b)))
    return 1 if out["differ"] or out["only"] else 0


if __name__ == "__main__":
    sys.exit(main())
