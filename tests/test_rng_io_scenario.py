"""Random streams, Parquet artifacts, and the scenario built from the config."""

import hashlib
import json
import os
import stat
from dataclasses import asdict, fields, replace
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scipy import stats

from flockpipe import io
from flockpipe.rng import fill_normal_pairs, generator, kernel_states, uniform
from flockpipe.scenario import (
    Controller,
    Robot,
    Scenario,
    Sensing,
    Trajectory,
    _typed,
    initial_poses,
    initial_positions,
    scenario_config,
)


def test_normal_draws_are_standard_normal():
    s = kernel_states(3, "test", n_runs=1)[0].copy()
    out = np.empty(400_000)
    fill_normal_pairs(s, out)
    assert abs(out.mean()) < 0.01 and abs(out.std() - 1) < 0.01
    assert stats.kstest(out, "norm").pvalue > 1e-3
    assert abs(stats.kurtosis(out)) < 0.05
    # the two halves of one 64-bit draw are independent normals, each on its own
    first, second = out[0::2], out[1::2]
    for half in (first, second):
        assert stats.kstest(half, "norm").pvalue > 1e-3
    assert abs(stats.pearsonr(first, second)[0]) < 0.01
    assert abs(stats.spearmanr(np.abs(first), np.abs(second))[0]) < 0.01
    # tail beyond the base layer (3.44): two-sided probability 5.76e-4, about 230 draws
    expected = 2 * stats.norm.sf(3.442620) * out.size
    assert abs((np.abs(out) > 3.442620).sum() - expected) < 5 * np.sqrt(expected)


def test_normal_values_resolve_2e7():
    """A 25-bit value per normal: draws are multiples of their layer's width / 2^24."""
    from flockpipe.rng import _WN

    assert _WN.max() < 2.3e-7
    s = kernel_states(5, "res", n_runs=1)[0].copy()
    out = np.empty(200_000)
    fill_normal_pairs(s, out)
    assert np.unique(out).size > 0.99 * out.size


def test_batched_normals_are_the_single_draws():
    """fill_normal_pairs (state kept in registers) continues the very stream normal_pair()
    draws, pair by pair."""
    from flockpipe.rng import normal_pair

    a = kernel_states(4, "batch", n_runs=1)[0].copy()
    b = a.copy()
    out = np.empty(40_000)
    fill_normal_pairs(a, out[:10_000])
    fill_normal_pairs(a, out[10_000:])
    np.testing.assert_array_equal(out, np.ravel([normal_pair(b) for _ in range(out.size // 2)]))
    np.testing.assert_array_equal(a, b)
    # the tail (|x| > 3.44) and wedge paths are among them
    assert (np.abs(out) > 3.44).any()
    with pytest.raises(ValueError, match="even"):
        fill_normal_pairs(a, np.empty(3))


def test_uniform_in_open_interval():
    s = kernel_states(3, "u", n_runs=1)[0].copy()
    u = np.array([uniform(s) for _ in range(10_000)])
    assert (u > 0).all() and (u < 1).all() and abs(u.mean() - 0.5) < 0.02


KEY = {"seed": 1, "model": "mma", "N": 10, "traj": "eight"}
OTHER = {"seed": 2, "model": "mma-nokin", "N": 11, "traj": "static"}


def _key(**change):
    k = {**KEY, **change}
    return k["seed"], k["model"], k["N"], k["traj"]


def test_streams_depend_on_every_key_part():
    """Seed, model, N, trajectory and run each change the noise stream; all but the model
    change the placement's stream (common start poses, docs/scenario.md, Runs).

    Catches a stream key that drops or ignores any one part (e.g. every run keyed as run 0, or
    the model name left out): the two streams that differ in that part only would coincide.
    """
    seed, model, n, traj = _key()
    base = kernel_states(seed, model, n, traj, n_runs=3)
    assert np.array_equal(base, kernel_states(seed, model, n, traj, n_runs=3))  # reproducible
    assert len({tuple(row) for row in base}) == 3  # run
    init = [generator(seed, "init", n, traj, run).random(4) for run in range(3)]
    assert len({tuple(v) for v in init}) == 3
    for part, value in OTHER.items():
        s, m, nn, t = _key(**{part: value})
        other = kernel_states(s, m, nn, t, n_runs=3)
        assert not (other == base).all(axis=1).any(), f"{part} does not change the noise stream"
        for run in range(3):
            v = generator(s, "init", nn, t, run).random(4)
            assert np.array_equal(v, init[run]) == (part == "model"), part
    assert generator(1, "x").random() == generator(1, "x").random()


def test_every_run_starts_from_its_own_placement():
    """``initial_poses``: run r is drawn from the stream (seed, init, N, traj, r), so the runs'
    start poses differ pairwise, and changing any key part but the model moves them too.

    Catches the planted bug "scenario.initial_poses keys every run as run 0" (all runs start
    alike, the spread over runs is then noise only), and a placement ignoring a key part.
    """
    seed, _, n, traj = _key()
    poses = initial_poses(seed, traj, n, 4, 0.14)
    assert poses.shape == (4, n, 3)
    for a in range(4):
        rng = generator(seed, "init", n, traj, a)
        np.testing.assert_array_equal(poses[a, :, :2], initial_positions(rng, n, 0.14))
        np.testing.assert_array_equal(poses[a, :, 2], rng.uniform(-np.pi, np.pi, size=n))
        for b in range(a):
            assert not np.isclose(poses[a], poses[b]).any(), f"runs {a} and {b} share a start"
    for part, value in OTHER.items():
        if part == "model":
            continue
        s, _, nn, t = _key(**{part: value})
        other = initial_poses(s, t, nn, 4, 0.14)
        assert not np.isclose(other[:, :n], poses[:, : min(n, nn)]).all(axis=-1).any(), part


def test_every_spatial_model_starts_run_r_from_the_same_placement():
    """Common start poses (docs/scenario.md, Runs): step 0 of run r is the same in sub-uM (both
    modes), uM-A with and without kinematics, while their noise streams differ by model."""
    from flockpipe.io import traj_array
    from flockpipe.models import absolute, submicro
    from flockpipe.scenario import Scenario

    scen = Scenario().with_(n_steps=3)
    runs = {
        "mma": absolute.simulate(scen, 6, 3, seed=5),
        "mma-nokin": absolute.simulate(scen, 6, 3, seed=5, kinematics=False),
        "submicro": submicro.simulate(scen, 6, 3, seed=5),
        "submicro-kin": submicro.simulate(scen, 6, 3, seed=5, mode="kin"),
    }
    want = initial_poses(5, "eight", 6, 3, scen.robot.diameter).astype(np.float32)
    for model, res in runs.items():
        np.testing.assert_array_equal(traj_array(res.traj)[:, 0], want, err_msg=model)
    streams = {m: kernel_states(5, m, 6, "eight", n_runs=3).tobytes() for m in runs}
    assert len(set(streams.values())) == len(runs)


def test_simulated_runs_start_apart():
    """The runs of one ``absolute.simulate`` call start from different placements.

    Catches the planted bug "scenario.initial_poses keys every run as run 0" where it reaches the
    artifacts: step 0 of every run of the trajectory table would be the same.
    """
    from flockpipe.io import traj_array
    from flockpipe.models import absolute

    poses = traj_array(absolute.simulate(Scenario().with_(n_steps=2), 6, 3, seed=4).traj)
    starts = poses[:, 0]
    for a in range(3):
        for b in range(a):
            assert not np.isclose(starts[a], starts[b]).any(), f"runs {a} and {b} start alike"


def test_initial_positions_respect_min_distance():
    pts = initial_positions(np.random.default_rng(0), 100, 0.14)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 0.14 and np.abs(pts).max() <= 5.0


def test_eight_velocity_is_derivative_of_position():
    tr = Trajectory("eight", 2.0, 120.0)
    t = np.linspace(0, 120, 1001)
    num = np.gradient(tr.position(t), t, axis=0)
    assert np.allclose(num[1:-1], tr.velocity(t)[1:-1], atol=1e-4)
    assert np.allclose(tr.position(np.array([0.0, 120.0])), 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="unknown trajectory"):
        Trajectory("circle")


def test_config_matches_builtin_defaults(config):
    """The CLI's built-in defaults are the paper config (no silent drift between the two)."""
    assert Scenario.from_config(config, traj="eight") == Scenario()


def test_parquet_roundtrip_metadata_and_schema(tmp_path):
    df = pd.DataFrame({"run": [0], "step": [1], "t": [0.05], "k": [3], "mc": [0.1], "md": [0.5]})
    path = io.write_table(df, tmp_path / "m.parquet", "metrics", model="mma", n=4)
    assert io.read_metadata(path)["model"] == "mma"
    back = io.read_table(path, "metrics")
    assert back["k"].dtype == np.int16 and back["mc"].iloc[0] == 0.1
    with pytest.raises(io.ArtifactError, match="traj"):
        io.read_table(path, "traj")
    assert not list(tmp_path.glob("*.tmp"))


def test_truncated_and_foreign_files_are_named(tmp_path):
    df = pd.DataFrame({"run": [0], "step": [1], "t": [0.05], "k": [3], "mc": [0.1], "md": [0.5]})
    path = io.write_table(df, tmp_path / "m.parquet", "metrics")
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(path.read_bytes()[:-20])
    with pytest.raises(io.ArtifactError, match="bad.parquet"):
        io.read_table(bad, "metrics")
    foreign = tmp_path / "foreign.parquet"
    df.to_parquet(foreign)
    with pytest.raises(io.ArtifactError, match="foreign.parquet"):
        io.read_table(foreign, "metrics")
    with pytest.raises(io.ArtifactError, match="missing columns"):
        io.write_table(df.drop(columns="md"), tmp_path / "x.parquet", "metrics")


def test_config_readme_documents_every_key():
    from flockpipe import configdoc

    assert configdoc.main(["--check"]) == 0, "run: python -m flockpipe.configdoc"


# --- Parquet artifacts: what write_table stores and what read_table refuses -------------------


def metrics_rows(n: int = 1) -> pd.DataFrame:
    """``n`` rows of a metrics table (int64 columns that write_table must narrow)."""
    return pd.DataFrame(
        {
            "run": [0] * n,
            "step": list(range(n)),
            "t": [0.05 * i for i in range(n)],
            "k": [3] * n,
            "mc": [0.1] * n,
            "md": [0.5] * n,
        }
    )


def test_provenance_is_stored_under_the_flockpipe_metadata_key(tmp_path):
    """Any Parquet reader finds the provenance as JSON under the schema metadata key
    ``flockpipe``: the code version, the library versions, the kind, the caller's keys (non-JSON
    values as text) and the rows."""
    from flockpipe.provenance import code_version, library_versions

    path = io.write_table(
        metrics_rows(2),
        tmp_path / "m.parquet",
        "metrics",
        model="mma",
        params={"controller.D": 0.6},
        source=tmp_path / "in.parquet",
    )
    meta = json.loads(pq.read_schema(path).metadata[b"flockpipe"])
    assert meta == {
        **code_version(),
        "versions": library_versions(),
        "kind": "metrics",
        "model": "mma",
        "params": {"controller.D": 0.6},
        "source": str(tmp_path / "in.parquet"),
        "rows": {"count": 2, "k": [3]},
    }
    assert io.read_metadata(path) == meta


@pytest.mark.parametrize(
    ("kind", "frame", "rows"),
    [
        (
            "summary",
            pd.DataFrame(
                {
                    "model": ["mmc", "mma", "mmc", "mma"],
                    "traj": ["static", "eight", "eight", "static"],
                    "n": [10, 4, 4, 10],
                    "run": [0, 1, 2, 3],
                    "k": [5, 3, 5, 3],
                    "mc": [0.1] * 4,
                    "md": [0.5] * 4,
                }
            ),
            {
                "count": 4,
                "model": ["mma", "mmc"],
                "traj": ["eight", "static"],
                "n": [4, 10],
                "k": [3, 5],
            },
        ),
        ("metrics", metrics_rows(3).assign(k=[19, 3, 19]), {"count": 3, "k": [3, 19]}),
        (
            "traj",
            pd.DataFrame(
                {"run": [0, 0], "step": [0, 0], "robot": [0, 1], "x": 0.0, "y": 0.0, "theta": 0.0}
            ),
            {"count": 2},
        ),
    ],
    ids=["summary", "metrics", "traj"],
)
def test_metadata_rows_list_sorted_distinct_values(tmp_path, kind, frame, rows):
    """``rows``: the row count and, for each of model, traj, n and k the table has (in that
    order, skipping those it lacks), its sorted distinct values."""
    path = io.write_table(frame, tmp_path / "t.parquet", kind)
    recorded = io.read_metadata(path)["rows"]
    assert recorded == rows
    assert list(recorded) == list(rows)


@pytest.mark.parametrize(
    "metadata",
    [{"n": [4, 10]}, {"n": (4, 10)}, {"n": {"of": 4}}, {"k": 3}, {"model": "mma"}],
    ids=["list", "tuple", "dict", "matching scalar", "scalar of a column the table lacks"],
)
def test_metadata_that_does_not_contradict_the_rows_is_accepted(tmp_path, metadata):
    """Only a scalar can contradict the rows: a list, tuple or mapping is no claim about them."""
    io.write_table(metrics_rows().assign(n=4), tmp_path / "m.parquet", "metrics", **metadata)


def test_scalar_metadata_contradicting_the_rows_is_refused(tmp_path):
    path = tmp_path / "bad.parquet"
    with pytest.raises(io.ArtifactError) as err:
        io.write_table(metrics_rows(2).assign(k=[19, 3]), path, "metrics", k=3)
    assert str(err.value) == f"{path}: metadata says k = 3, but the rows hold k in [3, 19]"
    assert not path.exists()


def test_an_empty_table_takes_any_scalar_metadata(tmp_path):
    """No rows hold any value, so none contradicts the metadata."""
    path = io.write_table(metrics_rows(0), tmp_path / "m.parquet", "metrics", k=3)
    assert io.read_metadata(path)["rows"] == {"count": 0, "k": []}


def test_columns_are_cast_to_the_schema_and_extras_kept_after_it(tmp_path):
    """The schema's columns come first, in its order and types, whatever the frame's order;
    columns outside the schema follow in the frame's order, with their own types."""
    frame = metrics_rows(2)[["md", "k", "run", "mc", "step", "t"]]
    frame = frame.assign(weight=np.float32(0.5), flag=[True, False])
    path = io.write_table(frame, tmp_path / "m.parquet", "metrics")
    schema = pq.read_schema(path)
    assert schema.names == ["run", "step", "t", "k", "mc", "md", "weight", "flag"]
    assert [str(schema.field(c).type) for c in schema.names] == [
        "int32", "int32", "double", "int16", "double", "double", "float", "bool"
    ]  # fmt: skip
    back = io.read_table(path, "metrics")
    assert back["flag"].tolist() == [True, False] and back["weight"].dtype == np.float32


def test_a_frame_lacking_schema_columns_is_refused_naming_them(tmp_path):
    path = tmp_path / "m.parquet"
    with pytest.raises(io.ArtifactError) as err:
        io.write_table(metrics_rows().drop(columns=["md", "run"]), path, "metrics")
    assert str(err.value) == f"{path}: cannot write metrics table, missing columns ['run', 'md']"


def test_an_unknown_kind_is_a_key_error_listing_the_known():
    with pytest.raises(KeyError) as err:
        io.write_table(metrics_rows(), "x.parquet", "metricz")
    assert err.value.args[0] == f"unknown table kind 'metricz'; known: {sorted(io.SCHEMAS)}"


def test_register_schema_adds_a_kind_once(tmp_path, monkeypatch):
    """A registered kind is written and read like the built-in ones; registering it again with
    the same columns is harmless, with others an error; later edits of the caller's dict do not
    change the registered schema."""
    monkeypatch.setattr(io, "SCHEMAS", dict(io.SCHEMAS))
    columns = {"n": pa.int32(), "p": pa.float64()}
    io.register_schema("probs", columns)
    io.register_schema("probs", dict(columns))
    columns["q"] = pa.float64()
    assert io.SCHEMAS["probs"] == {"n": pa.int32(), "p": pa.float64()}
    path = io.write_table(pd.DataFrame({"n": [4], "p": [0.5]}), tmp_path / "p.parquet", "probs")
    assert io.read_table(path, "probs")["p"].tolist() == [0.5]
    with pytest.raises(ValueError) as err:
        io.register_schema("probs", {"n": pa.int64()})
    assert str(err.value) == "schema 'probs' already registered with other columns"


def test_write_makes_directories_and_replaces_the_old_file(tmp_path):
    path = tmp_path / "a" / "b" / "m.parquet"
    io.write_table(metrics_rows(1), path, "metrics")
    io.write_table(metrics_rows(3), path, "metrics")
    assert len(io.read_table(path, "metrics")) == 3
    assert sorted(p.name for p in path.parent.iterdir()) == ["m.parquet"]


def test_write_removes_its_own_stale_temporary_files_only(tmp_path):
    """A temporary file that a killed writer of the same path left is removed by the next
    write; those of other paths (possibly being written now) are left alone."""
    stale = tmp_path / ".m.parquet.k2j4.tmp"
    other = tmp_path / ".n.parquet.k2j4.tmp"
    stale.write_bytes(b"partial")
    other.write_bytes(b"partial")
    io.write_table(metrics_rows(), tmp_path / "m.parquet", "metrics")
    assert not stale.exists() and other.exists()


def test_write_goes_through_a_temporary_file_beside_the_target(tmp_path, monkeypatch):
    """Parquet is written, zstd-compressed, to ``.NAME.*.tmp`` in the target's directory (the
    rename is then atomic, and the stale clean-up finds it)."""
    written = []
    real = io.pq.write_table

    def spy(table, where, **kwargs):
        written.append(Path(where))
        real(table, where, **kwargs)

    monkeypatch.setattr(io.pq, "write_table", spy)
    path = io.write_table(metrics_rows(), tmp_path / "m.parquet", "metrics")
    (tmp,) = written
    assert tmp.parent == tmp_path and tmp.name.startswith(".m.parquet.")
    assert tmp.name.endswith(".tmp") and not tmp.exists()
    assert pq.ParquetFile(path).metadata.row_group(0).column(0).compression == "ZSTD"


def test_an_interrupted_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    """Anything raised while writing (even KeyboardInterrupt) removes the temporary file and
    leaves the previous artifact as it was."""
    path = io.write_table(metrics_rows(1), tmp_path / "m.parquet", "metrics")
    real = io.pq.write_table

    def write_then_interrupt(table, where, **kwargs):
        real(table, where, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(io.pq, "write_table", write_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        io.write_table(metrics_rows(5), path, "metrics")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.parquet"]
    assert len(io.read_table(path, "metrics")) == 1


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_artifact_mode_is_what_the_umask_gives_and_the_umask_stays(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        path = io.write_table(metrics_rows(), tmp_path / "m.parquet", "metrics")
        assert os.umask(umask) == umask  # write_table restored it
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == mode


def test_read_metadata_of_foreign_and_unreadable_files(tmp_path):
    """A Parquet file from elsewhere has no provenance (empty, with or without other schema
    metadata); a file that is not Parquet is an ArtifactError naming it."""
    pandas_file = tmp_path / "pandas.parquet"
    metrics_rows().to_parquet(pandas_file)  # has b"pandas" schema metadata
    bare = tmp_path / "bare.parquet"
    pq.write_table(pa.table({"a": [1]}), bare)  # no schema metadata at all
    assert io.read_metadata(pandas_file) == {} and io.read_metadata(bare) == {}
    text = tmp_path / "m.parquet"
    text.write_text("run,step\n0,0\n")
    with pytest.raises(io.ArtifactError) as err:
        io.read_metadata(text)
    assert str(err.value).startswith(f"{text}: not a readable Parquet file (")


def traj_rows(n: int = 1) -> pd.DataFrame:
    """``n`` rows of a trajectory table, as pandas makes them (int64, float64)."""
    return pd.DataFrame({"run": range(n), "step": 0, "robot": 0, "x": 0.0, "y": 0.0, "theta": 0.0})


def _write_foreign_traj(path: Path) -> None:
    """Every traj column in its schema type, but no flockpipe metadata."""
    types = {"run": "int32", "step": "int32", "robot": "int32", "x": "float32", "y": "float32"}
    pq.write_table(pa.Table.from_pandas(traj_rows().astype({**types, "theta": "float32"})), path)


def _write_corrupt_traj(path: Path) -> None:
    """A traj artifact whose first data page is corrupt (the footer stays readable)."""
    io.write_table(traj_rows(500), path, "traj")
    data = bytearray(path.read_bytes())
    data[4:204] = bytes(b ^ 0xFF for b in data[4:204])
    path.write_bytes(bytes(data))


# name -> (how the file is made, the message, whether that is the whole message or its start)
UNREADABLE = {
    "missing": (lambda p: None, "{p}: file does not exist", True),
    "not parquet": (
        lambda p: p.write_text("run,step\n0,0\n"),
        "{p}: not a readable Parquet file (truncated or foreign: ",
        False,
    ),
    "other kind": (
        lambda p: io.write_table(metrics_rows(), p, "metrics"),
        "{p}: is a 'metrics' table, expected 'traj'",
        True,
    ),
    "no run column": (
        lambda p: traj_rows().drop(columns="run").to_parquet(p),
        "{p}: missing column 'run' of the traj schema",
        True,
    ),
    "run int64": (
        lambda p: traj_rows().to_parquet(p),
        "{p}: column 'run' is int64, expected int32",
        True,
    ),
    "foreign": (_write_foreign_traj, "{p}: no flockpipe provenance metadata (foreign file?)", True),
    "corrupt data": (_write_corrupt_traj, "{p}: cannot read data (", False),
}


@pytest.mark.parametrize("case", list(UNREADABLE))
def test_read_table_refuses_naming_file_and_problem(tmp_path, case):
    """Each refusal of read_table, in the order it checks: existence, Parquet footer, kind,
    each schema column and its type, provenance, then the data themselves. The file is named
    first; pyarrow's own words follow where they explain a footer or data page."""
    make, message, whole = UNREADABLE[case]
    path = tmp_path / "t.parquet"
    make(path)
    with pytest.raises(io.ArtifactError) as err:
        io.read_table(path, "traj")
    text = str(err.value)
    assert text == message.format(p=path) if whole else text.startswith(message.format(p=path))


def test_read_table_reads_the_columns_asked_for(tmp_path):
    path = io.write_table(metrics_rows(2), tmp_path / "m.parquet", "metrics")
    assert list(io.read_table(path, "metrics", columns=["mc", "k"])) == ["mc", "k"]


def test_read_checked_returns_table_and_metadata_or_refuses_other_parameters(tmp_path):
    """The table and its metadata when its recorded parameters agree with the consumer's;
    otherwise a ProvenanceError naming both files, the key and both values."""
    from flockpipe.provenance import ProvenanceError

    path = io.write_table(
        metrics_rows(2),
        tmp_path / "t.parquet",
        "metrics",
        params={"controller.D": 0.6, "eps": 0.15},
    )
    df, meta = io.read_checked(path, "metrics", {"controller.D": 0.6}, "out.parquet")
    pd.testing.assert_frame_equal(df, io.read_table(path, "metrics"))
    assert meta == io.read_metadata(path)
    with pytest.raises(ProvenanceError) as err:
        io.read_checked(path, "metrics", {"controller.D": 0.5, "eps": 0.15}, "out.parquet")
    assert str(err.value) == (
        f"{path} was made with controller.D = 0.6, but out.parquet uses controller.D = 0.5; "
        f"regenerate {path} or use matching parameters"
    )
    with pytest.raises(io.ArtifactError, match="is a 'metrics' table, expected 'traj'"):
        io.read_checked(path, "traj", {"controller.D": 0.6}, "out.parquet")


def test_traj_array_inverts_traj_frame_in_double_precision(tmp_path):
    """traj_array of a trajectory table, read back from Parquet and with its rows shuffled, is
    the (runs, steps + 1, N, 3) array it was made from, as float64 (the stored float32 values
    exactly), so that distances are taken in double precision."""
    from flockpipe.trajectories import traj_frame

    rng = np.random.default_rng(3)
    poses = rng.uniform(-2, 2, size=(2, 4, 3, 3)).astype(np.float32)
    path = io.write_table(traj_frame(poses), tmp_path / "t.parquet", "traj")
    table = io.read_table(path, "traj").sample(frac=1.0, random_state=1)
    got = io.traj_array(table)
    assert got.dtype == np.float64 and got.shape == (2, 4, 3, 3)
    np.testing.assert_array_equal(got, poses)


# --- the scenario: reference trajectory, config, changes, hashes ------------------------------


def test_unknown_trajectory_message():
    with pytest.raises(ValueError) as err:
        Trajectory("circle")
    assert str(err.value) == "unknown trajectory 'circle'; choose from ('static', 'eight')"


def test_eight_position_and_velocity_by_hand():
    """p(t) = [A sin(wt), A/2 sin(2wt)] and dp/dt = [A w cos(wt), A w cos(2wt)], w = 2 pi / P,
    at quarter and eighth periods of A = 3, P = 60; one time gives one point."""
    tr = Trajectory("eight", 3.0, 60.0)
    w = 2 * np.pi / 60.0
    t = np.array([0, 7.5, 15, 45])
    np.testing.assert_allclose(
        tr.position(t),
        [[0, 0], [3 * np.sqrt(0.5), 1.5], [3, 0], [-3, 0]],
        atol=1e-12,
    )
    np.testing.assert_allclose(
        tr.velocity(t),
        [[3 * w, 3 * w], [3 * w * np.sqrt(0.5), 0], [0, -3 * w], [0, -3 * w]],
        atol=1e-12,
    )
    assert tr.position(15.0).shape == (2,) and tr.velocity(15.0).shape == (2,)


def test_reference_position_is_computed_in_double_precision():
    """Times given as float32 (as a table may store them) still give float64 positions, equal
    to those of the same times in float64."""
    tr = Trajectory("eight", 2.0, 120.0)
    t32 = np.array([7.3, 61.1, 100.7], dtype=np.float32)
    pos = tr.position(t32)
    assert pos.dtype == np.float64
    np.testing.assert_array_equal(pos, tr.position(t32.astype(np.float64)))


def test_static_reference_stays_at_the_origin():
    tr = Trajectory("static", 3.0, 60.0)
    t = np.arange(6.0).reshape(2, 3)
    assert np.array_equal(tr.position(t), np.zeros((2, 3, 2)))
    assert np.array_equal(tr.velocity(t), np.zeros((2, 3, 2)))


def distinct_config(config: dict) -> dict:
    """The paper config with every value Scenario.from_config reads made unlike the others
    (the paper's board and aggregated noise are equal, as are several defaults)."""
    out = json.loads(json.dumps(config))
    out["sensing"].update(range=1.3, control_period=0.04)
    out["sensing"]["board"] = {
        "range_noise": 0.07,
        "bearing_noise": 0.09,
        "loss_probability": 0.2,
        "max_missed": 4,
    }
    out["sensing"]["aggregated"] = {"range_noise": 0.06, "bearing_noise": 0.12}
    out["controller"] = {
        "D": 0.55,
        "z_min": 0.15,
        "k_u": 0.7,
        "k_w": 2.5,
        "k_mig": 1.5,
        "k_nav": 0.15,
    }
    out["trajectory"].update(amplitude=2.5, period=100.0)
    out["experiment"].update(n_steps=1000, k_start=200)
    out["metrics"].update(eps=0.12, k=[3, 5])
    out["mma"]["motor_gain"] = 0.9
    return out


def test_from_config_reads_each_key_into_its_field(config):
    cfg = distinct_config(config)
    expected = Scenario(
        sensing=Sensing(
            range=1.3,
            control_period=0.04,
            board_range_noise=0.07,
            board_bearing_noise=0.09,
            board_loss_probability=0.2,
            board_max_missed=4,
            range_noise=0.06,
            bearing_noise=0.12,
        ),
        controller=Controller(D=0.55, z_min=0.15, k_u=0.7, k_w=2.5, k_mig=1.5, k_nav=0.15),
        trajectory=Trajectory("eight", amplitude=2.5, period=100.0),
        n_steps=1000,
        k_start=200,
        eps=0.12,
        ks=(3, 5),
        motor_gain=0.9,
    )
    assert Scenario.from_config(cfg) == expected  # the eight by default
    cfg["robot"]["body_mass"] = 0.6
    assert Scenario.from_config(cfg, "static") == replace(
        expected, robot=Robot(body_mass=0.6), trajectory=Trajectory("static", 2.5, 100.0)
    )
    assert Scenario.from_config(scenario_config(cfg), "static") == Scenario.from_config(
        cfg, "static"
    )


def test_from_config_applies_overrides(config):
    scen = Scenario.from_config(config, "static", D=0.7, n_steps=50)
    assert scen == Scenario().with_(kind="static", D=0.7, n_steps=50)


def test_with_replaces_top_level_and_sub_fields():
    """Each name goes to the object that has it; the original is left unchanged."""
    base = Scenario()
    scen = base.with_(n_steps=10, D=0.7, range_noise=0.2, body_mass=0.6, kind="static", ks=(3, 5))
    assert scen == replace(
        base,
        n_steps=10,
        ks=(3, 5),
        controller=Controller(D=0.7),
        sensing=Sensing(range_noise=0.2),
        robot=Robot(body_mass=0.6),
        trajectory=Trajectory("static"),
    )
    assert base == Scenario() and base.with_() == base


def test_with_refuses_unknown_names_listing_them_sorted():
    with pytest.raises(ValueError) as err:
        Scenario().with_(gain=2, D=0.7, alpha=1)
    assert str(err.value) == "unknown scenario parameters: ['alpha', 'gain']"


@pytest.mark.parametrize(
    ("name", "value", "key", "expected"),
    [
        ("n_steps", 5.0, "n_steps", 5),
        ("n_steps", np.int64(7), "n_steps", 7),
        ("board_max_missed", 2.0, "sensing.board_max_missed", 2),
        ("D", 1, "controller.D", 1.0),
        ("D", np.float32(0.5), "controller.D", 0.5),
        ("kind", "static", "trajectory.kind", "static"),
    ],
)
def test_with_converts_numbers_to_the_field_type(name, value, key, expected):
    """An integral number sets an int field to an int, any real number a float field to a
    float: the numba kernels see the types they were compiled for."""
    got = Scenario().with_(**{name: value}).flat_params()[key]
    assert got == expected and type(got) is type(expected)


@pytest.mark.parametrize(
    ("name", "value", "rule"),
    [
        ("n_steps", True, "an integer"),
        ("n_steps", np.bool_(True), "an integer"),
        ("n_steps", 5.5, "an integer"),
        ("n_steps", "5", "an integer"),
        ("D", True, "a finite number"),
        ("D", np.bool_(False), "a finite number"),
        ("D", "0.6", "a finite number"),
        ("D", float("inf"), "a finite number"),
        ("D", float("nan"), "a finite number"),
        ("kind", 3, "a string"),
    ],
)
def test_with_refuses_values_of_the_wrong_type(name, value, rule):
    """A boolean is no number, an int field takes integral numbers only, a float field finite
    ones; a string field takes strings. The message names the parameter and the value."""
    with pytest.raises(ValueError) as err:
        Scenario().with_(**{name: value})
    assert str(err.value) == f"scenario parameter {name!r} must be {rule}, got {value!r}"


@pytest.mark.parametrize(
    ("new", "expected"), [(False, False), (np.bool_(True), True), (1, None), ("yes", None)]
)
def test_typed_boolean_fields_take_booleans_only(new, expected):
    """_typed's rule for a boolean field (no Scenario field is boolean today): true or false,
    Python or numpy, and nothing else."""
    if expected is None:
        with pytest.raises(ValueError) as err:
            _typed("flag", True, new)
        assert str(err.value) == f"scenario parameter 'flag' must be true or false, got {new!r}"
    else:
        got = _typed("flag", True, new)
        assert got is expected


def test_param_hash_is_the_short_sha256_of_the_sorted_parameters():
    """16 hex digits of SHA-256 over the parameters as JSON with sorted keys: the same for
    equal scenarios, another for any change; numpy numbers in a tuple are hashed as text."""
    scen = Scenario()
    blob = json.dumps(asdict(scen), sort_keys=True).encode()
    assert scen.param_hash() == hashlib.sha256(blob).hexdigest()[:16]
    assert Scenario().param_hash() == scen.param_hash() != scen.with_(D=0.61).param_hash()
    numpy_ks = scen.with_(ks=(np.int64(3),))
    blob = json.dumps(asdict(numpy_ks), sort_keys=True, default=str).encode()
    assert numpy_ks.param_hash() == hashlib.sha256(blob).hexdigest()[:16]


def test_as_dict_and_flat_params():
    """as_dict nests the sub-objects; flat_params dots them (``controller.D``) and lists ks."""
    scen = Scenario().with_(ks=(3, 5))
    nested = scen.as_dict()
    assert nested == asdict(scen) and nested["controller"]["D"] == 0.6
    subs = {"robot": Robot(), "sensing": Sensing(), "controller": Controller()}
    expected = {
        f"{sub}.{f.name}": getattr(obj, f.name) for sub, obj in subs.items() for f in fields(obj)
    }
    expected.update({"trajectory.kind": "eight", "trajectory.amplitude": 2.0})
    expected.update({"trajectory.period": 120.0, "n_steps": 2400, "k_start": 400})
    expected.update({"eps": 0.15, "ks": [3, 5], "motor_gain": 1.0})
    flat = scen.flat_params()
    assert flat == expected and list(flat)[:2] == ["robot.body_radius", "robot.body_height"]


def test_scenario_config_selects_the_keys_from_config_reads(config):
    """The sections and keys Scenario.from_config reads, in SCENARIO_KEYS order, keys sorted
    within each mapping, lists as lists: Snakemake reruns a job when this value changes."""
    cfg = distinct_config(config)
    cfg["metrics"]["k"] = (5, 3)
    part = scenario_config(cfg)
    assert list(part) == [
        "robot", "sensing", "controller", "trajectory", "experiment", "metrics", "mma"
    ]  # fmt: skip
    assert part["trajectory"] == {"amplitude": 2.5, "period": 100.0}  # not kinds
    assert part["experiment"] == {"k_start": 200, "n_steps": 1000}  # not n_robots
    assert part["metrics"] == {"eps": 0.12, "k": [5, 3]}
    assert part["mma"] == {"motor_gain": 0.9}
    assert part["robot"] == config["robot"] and list(part["robot"]) == sorted(config["robot"])
    assert list(part["sensing"]) == ["aggregated", "board", "control_period", "range"]
    assert list(part["sensing"]["board"]) == sorted(cfg["sensing"]["board"])
    assert part["sensing"]["board"] == cfg["sensing"]["board"]


class ScriptedRng:
    """Stands in for a Generator: ``uniform`` returns the scripted points in turn and records
    its arguments."""

    def __init__(self, points):
        self.points = iter(points)
        self.calls = []

    def uniform(self, low, high, size):
        self.calls.append((low, high, size))
        return np.array(next(self.points), dtype=float)


# Robot 0 at (0.375, 0.375) in cell (0, 0) of side 0.5; candidates closer than 0.5 to it in
# that cell and in each cell around it are rejected; (0.875, 0.375), at exactly 0.5, is not.
PLACED = [(0.375, 0.375), (0.875, 0.375), (0.375, 0.875), (-0.875, -0.875)]
REJECTED_1 = [(0.625, 0.375), (0.375, 0.625), (0.625, 0.625), (0.25, 0.25), (-0.0625, 0.375)]
REJECTED_1 += [(0.375, -0.0625)]
REJECTED_2 = [(0.875, 0.75)]  # 0.375 from robot 1, in the cell above it


def test_placement_rejects_candidates_closer_than_min_distance_in_any_nearby_cell():
    """Rejection sampling robot by robot: a candidate closer than min_distance to a placed
    robot, in its own grid cell or any of the 8 around, is drawn again; one at exactly
    min_distance is accepted. Every draw is uniform in [-sqrt(N)/2, sqrt(N)/2]^2."""
    rng = ScriptedRng([PLACED[0], *REJECTED_1, PLACED[1], *REJECTED_2, PLACED[2], PLACED[3]])
    pts = initial_positions(rng, 4, 0.5)
    np.testing.assert_array_equal(pts, PLACED)
    assert rng.calls == [(-1.0, 1.0, 2)] * (len(PLACED) + len(REJECTED_1) + len(REJECTED_2))


def test_placement_with_a_min_distance_above_one_metre():
    """Cells as wide as min_distance also when it exceeds 1 m: two robots 1.5 m apart at least
    in the 1.41 m square are placed on a diagonal, candidates 1.4 m from the first along x
    or y are rejected."""
    points = [(-0.7, -0.7), (0.7, -0.7), (-0.7, 0.7), (0.7, 0.7)]
    rng = ScriptedRng(points)
    np.testing.assert_array_equal(initial_positions(rng, 2, 1.5), [points[0], points[3]])


def test_placement_gives_up_on_a_crowded_square():
    """After 100 000 rejected draws for one robot, a RuntimeError names it and the distance."""
    rng = ScriptedRng([(0.0, 0.0)] * 100_001)
    with pytest.raises(RuntimeError) as err:
        initial_positions(rng, 2, 0.5)
    assert str(err.value) == "could not place robot 1 of 2 at >= 0.5 m"
    assert len(rng.calls) == 100_001


@pytest.mark.parametrize(("n", "min_distance"), [(1, 0.14), (5, 0.0)])
def test_placement_of_one_robot_and_without_a_min_distance(n, min_distance):
    pts = initial_positions(np.random.default_rng(1), n, min_distance)
    half = np.sqrt(n) / 2
    assert pts.shape == (n, 2) and (np.abs(pts) <= half).all()


def test_placement_needs_a_robot():
    with pytest.raises(ValueError) as err:
        initial_positions(np.random.default_rng(1), 0, 0.14)
    assert str(err.value) == "need at least one robot, got N = 0"


def test_placement_fills_the_square_centred_on_zero():
    """100 robots spread over the whole 10 m x 10 m square around 0, not a part of it."""
    pts = initial_positions(np.random.default_rng(0), 100, 0.14)
    assert (pts.min(axis=0) < -4).all() and (pts.max(axis=0) > 4).all()
    assert (np.abs(pts) <= 5).all()
