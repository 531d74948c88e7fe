"""Parquet artifacts: schema-checked reads, provenance metadata, atomic writes.

Every table kind has a schema (column -> Arrow type). ``write_table`` casts to it, stores the
provenance under the ``flockpipe`` metadata key (the caller's keys, the code version, the Python
and library versions, and the values of the table's ``model``, ``traj``, ``n`` and ``k`` columns)
and writes to a temporary file that is renamed into place, so a killed job never leaves a file
that looks complete (the next write of the same path removes a temporary file that a SIGKILL left
behind); the file gets the permissions the umask gives. ``read_table`` refuses a file that is
not Parquet, is truncated, or lacks a column, and names the file in the error; it logs a warning
where the file was made with other library versions than the reader runs
(``provenance.check_versions``). ``read_checked`` also refuses one whose recorded parameters
contradict its consumer's.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from flockpipe.provenance import (
    VERSIONS_KEY,
    check_params,
    check_versions,
    code_version,
    library_versions,
)

# a trajectory file's table as poses: read_table, then traj_array
from flockpipe.trajectories import traj_array as traj_array

META_KEY = b"flockpipe"

SCHEMAS: dict[str, dict[str, pa.DataType]] = {
    "metrics": {
        "run": pa.int32(),
        "step": pa.int32(),
        "t": pa.float64(),
        "k": pa.int16(),
        "mc": pa.float64(),
        "md": pa.float64(),
    },
    "traj": {
        "run": pa.int32(),
        "step": pa.int32(),
        "robot": pa.int32(),
        "x": pa.float32(),
        "y": pa.float32(),
        "theta": pa.float32(),
    },
    "summary": {
        "model": pa.string(),
        "traj": pa.string(),
        "n": pa.int32(),
        "run": pa.int32(),
        "k": pa.int16(),
        "mc": pa.float64(),
        "md": pa.float64(),
    },
}


# Columns whose values an artifact's metadata lists under "rows" (and that a scalar metadata key
# of the same name must agree with): what a reader needs to know the file covers.
ROW_KEYS = ("model", "traj", "n", "k")


class ArtifactError(ValueError):
    """An artifact is missing, truncated, foreign or does not match its schema."""


def register_schema(kind: str, columns: dict[str, pa.DataType]) -> None:
    """Add a table kind (calibration tables register theirs on import)."""
    if kind in SCHEMAS and SCHEMAS[kind] != columns:
        raise ValueError(f"schema {kind!r} already registered with other columns")
    SCHEMAS[kind] = dict(columns)


def _arrow_schema(kind: str) -> pa.Schema:
    if kind not in SCHEMAS:
        raise KeyError(f"unknown table kind {kind!r}; known: {sorted(SCHEMAS)}")
    return pa.schema([(name, typ) for name, typ in SCHEMAS[kind].items()])


def write_table(df: pd.DataFrame, path: str | os.PathLike, kind: str, **metadata: Any) -> Path:
    """Write ``df`` as a ``kind`` table to ``path`` atomically, with provenance metadata."""
    path = Path(path)
    schema = _arrow_schema(kind)
    missing = [c for c in schema.names if c not in df.columns]
    if missing:
        raise ArtifactError(f"{path}: cannot write {kind} table, missing columns {missing}")
    extra = [c for c in df.columns if c not in schema.names]
    full = pa.schema(
        list(schema) + [pa.field(c, pa.from_numpy_dtype(df[c].dtype)) for c in extra]
        if extra
        else list(schema)
    )
    table = pa.Table.from_pandas(df[list(full.names)], schema=full, preserve_index=False)
    meta = {
        **code_version(),
        VERSIONS_KEY: library_versions(),
        "kind": kind,
        **metadata,
        "rows": _row_values(df, metadata, path),
    }
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta, default=str).encode()})
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{path.name}.*.tmp"):  # left by a writer killed mid-write
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        pq.write_table(table, tmp, compression="zstd")
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp made it 0600, and rename keeps the mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _row_values(df: pd.DataFrame, metadata: dict[str, Any], path: Path) -> dict[str, Any]:
    """``{column: sorted distinct values}`` of the ROW_KEYS columns of ``df``, and the row
    count; a scalar metadata key that names such a column must be its only value."""
    rows: dict[str, Any] = {"count": len(df)}
    for col in ROW_KEYS:
        if col not in df.columns:
            continue
        values = sorted(pd.unique(df[col]).tolist())
        rows[col] = values
        if col in metadata and not isinstance(metadata[col], (list, tuple, dict)):
            if values and values != [metadata[col]]:
                raise ArtifactError(
                    f"{path}: metadata says {col} = {metadata[col]!r}, but the rows hold "
                    f"{col} in {values}"
                )
    return rows


def read_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """The provenance metadata of an artifact (empty dict for a foreign Parquet file)."""
    try:
        schema = pq.read_schema(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise ArtifactError(f"{path}: not a readable Parquet file ({exc})") from exc
    raw = (schema.metadata or {}).get(META_KEY)
    return json.loads(raw) if raw else {}


def read_table(
    path: str | os.PathLike, kind: str, columns: list[str] | None = None
) -> pd.DataFrame:
    """Read a ``kind`` table, checking that it is ours and has every schema column and type;
    a table made with other library versions is read, with a warning (``check_versions``)."""
    path = Path(path)
    if not path.exists():
        raise ArtifactError(f"{path}: file does not exist")
    expected = _arrow_schema(kind)
    try:
        pf = pq.ParquetFile(path)
    except (OSError, pa.ArrowInvalid) as exc:
        raise ArtifactError(
            f"{path}: not a readable Parquet file (truncated or foreign: {exc})"
        ) from exc
    meta = read_metadata(path)
    if meta.get("kind") not in (None, kind):
        raise ArtifactError(f"{path}: is a {meta.get('kind')!r} table, expected {kind!r}")
    actual = pf.schema_arrow
    for field in expected:
        if field.name not in actual.names:
            raise ArtifactError(f"{path}: missing column {field.name!r} of the {kind} schema")
        got = actual.field(field.name).type
        if got != field.type:
            raise ArtifactError(f"{path}: column {field.name!r} is {got}, expected {field.type}")
    if not meta:
        raise ArtifactError(f"{path}: no flockpipe provenance metadata (foreign file?)")
    check_versions(meta, path)
    try:
        table = pf.read(columns=columns)
    except (OSError, pa.ArrowInvalid) as exc:
        raise ArtifactError(f"{path}: cannot read data ({exc})") from exc
    return table.to_pandas()


def read_checked(
    path: str | os.PathLike, kind: str, own: dict[str, Any], consumer: str | os.PathLike
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Read a ``kind`` table and its metadata, refusing it when the parameters it records
    contradict ``own``, the flat parameters (Scenario.flat_params keys) of the job that writes
    ``consumer``: e.g. transitions recorded at another D or eps."""
    meta = read_metadata(path)
    check_params(meta, path, own, consumer)
    return read_table(path, kind), meta
