"""python -m flockpipe.compare: two results/ trees compared by their data."""

import json

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from flockpipe import compare
from flockpipe.io import META_KEY, write_table

METRICS = pd.DataFrame(
    {
        "run": [0, 0],
        "step": [0, 1],
        "t": [0.0, 0.1],
        "k": [3, 3],
        "mc": [0.1, 0.2],
        "md": [1.0, 0.5],
    }
)


def tree(root, md=(1.0, 0.5), **meta):
    metrics = METRICS.assign(md=list(md))
    write_table(metrics, root / "sim" / "mma" / "eight" / "N4.metrics.parquet", "metrics", **meta)
    (root / "tables").mkdir(parents=True, exist_ok=True)
    (root / "tables" / "table1.csv").write_text("a,b\n1,2\n")
    return root


def restamp(path, **fields):
    """Rewrite the provenance metadata of a Parquet file (as another commit would write it)."""
    table = pq.read_table(path)
    meta = json.loads(table.schema.metadata[META_KEY])
    pq.write_table(table.replace_schema_metadata({META_KEY: json.dumps({**meta, **fields})}), path)


def test_same_data_under_another_commit_is_the_same(tmp_path):
    a, b = tree(tmp_path / "a", seed=1), tree(tmp_path / "b", seed=1)
    restamp(b / "sim/mma/eight/N4.metrics.parquet", git_commit="0" * 40, code_fingerprint="x")
    out = compare.compare_trees(a, b)
    assert out["same"] == [("n", "2")]
    assert not out["differ"] and not out["only"]


@pytest.mark.parametrize(
    "change, why",
    [
        (dict(md=(1.0, 0.25)), "values differ in ['md']"),
        (dict(seed=2), "metadata differs in ['seed']"),
    ],
)
def test_a_changed_value_or_data_metadata_differs(tmp_path, change, why):
    a = tree(tmp_path / "a", seed=1)
    b = tree(tmp_path / "b", **{"seed": 1, **change})
    out = compare.compare_trees(a, b)
    assert out["differ"] == [("sim/mma/eight/N4.metrics.parquet", why)]
    assert compare.main([str(a), str(b)]) == 1


def test_dtypes_rows_text_timings_and_missing_files(tmp_path):
    a, b = tree(tmp_path / "a"), tree(tmp_path / "b")
    (b / "tables" / "table1.csv").write_text("a,b\n1,3\n")
    (a / "speedups.parquet").parent.mkdir(exist_ok=True)
    pq.write_table(pa.table({"x": [1.0]}), a / "speedups.parquet")
    pq.write_table(pa.table({"x": [2.0]}), b / "speedups.parquet")
    pq.write_table(pa.table({"x": [1, 2]}), a / "extra.parquet")
    pq.write_table(pa.table({"x": [1.0, 2.0]}), b / "extra.parquet")
    (a / "only_here.md").write_text("x")
    out = compare.compare_trees(a, b)
    assert out["differ"] == [
        ("extra.parquet", "dtypes differ"),
        ("tables/table1.csv", "text differs"),
    ]
    assert out["timed"] == [("speedups.parquet", "values differ in ['x']")]
    assert out["only"] == [("only_here.md", str(a))]


def test_equal_trees_exit_zero_and_say_so(tmp_path, capsys):
    a, b = tree(tmp_path / "a"), tree(tmp_path / "b")
    assert compare.main([str(a), str(b)]) == 0
    assert capsys.readouterr().out.splitlines()[0] == "same data: 2 files"


def test_a_missing_tree_is_an_error(tmp_path):
    with pytest.raises(SystemExit):
        compare.main([str(tmp_path / "nope"), str(tmp_path)])
