"""Parquet artifacts: schema-checked reads, provenance metadata, atomic writes (DESIGN.md).

Every table kind has a schema (column -> Arrow type). ``write_table`` casts to it, stores the
provenance under the ``flockpipe`` metadata key and writes to a temporary file that is renamed
into place, so a killed job never leaves a file that looks complete. ``read_table`` refuses a
file that is not Parquet, is truncated, or lacks a column, and names the file in the error.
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

from flockpipe import __version__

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
    meta = {"flockpipe_version": __version__, "kind": kind, **metadata}
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta, default=str).encode()})
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        pq.write_table(table, tmp, compression="zstd")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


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
    """Read a ``kind`` table, checking that it is ours and has every schema column and type."""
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
    try:
        table = pf.read(columns=columns)
    except (OSError, pa.ArrowInvalid) as exc:
        raise ArtifactError(f"{path}: cannot read data ({exc})") from exc
    return table.to_pandas()
