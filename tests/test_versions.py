"""Library versions: recorded in every artifact, printed by inspect, warned about on a mixed
read (never refused), gathered over a results/ tree for compare and the summary."""

from __future__ import annotations

import importlib.metadata
import json
import platform
import shutil

import pandas as pd
import pyarrow.parquet as pq
import pytest

from flockpipe import provenance
from flockpipe.cli import main
from flockpipe.io import META_KEY, read_checked, read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.provenance import LIBRARIES, VERSIONS_KEY, check_versions, library_versions
from flockpipe.versions import census, version_report, versions_text

METRICS = pd.DataFrame(dict(run=0, step=[0, 1], t=[0.0, 0.1], k=3, mc=[0.1, 0.2], md=[1.0, 0.5]))
PARAMS = {"controller.D": 0.4, "eps": 0.75}


def artifact(path):
    return write_table(METRICS, path, "metrics", model="mma", params=PARAMS)


def edit_metadata(path, edit):
    """Rewrite the provenance metadata of ``path`` with ``edit(meta)`` applied (as an older
    install, or one from before versions were recorded, would have written it)."""
    table = pq.read_table(path)
    meta = json.loads(table.schema.metadata[META_KEY])
    edit(meta)
    pq.write_table(table.replace_schema_metadata({META_KEY: json.dumps(meta)}), path)


def with_numpy(version):
    def edit(meta):
        meta[VERSIONS_KEY]["numpy"] = version

    return edit


def without_versions(meta):
    del meta[VERSIONS_KEY]


def installed(name):
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


# --- what an artifact records ------------------------------------------------------------------


def test_an_artifact_records_python_and_every_library_as_importlib_metadata_reports(tmp_path):
    meta = read_metadata(artifact(tmp_path / "a.parquet"))
    assert list(meta[VERSIONS_KEY]) == ["python", *LIBRARIES]
    assert meta[VERSIONS_KEY]["python"] == platform.python_version()
    for name in LIBRARIES:
        assert meta[VERSIONS_KEY][name] == installed(name), name
    # the libraries this pipeline cannot run without are found, not recorded as missing
    for name in ("numpy", "pandas", "pyarrow", "scipy"):
        assert meta[VERSIONS_KEY][name] is not None


def test_the_libraries_are_those_that_can_change_a_number():
    assert set(LIBRARIES) == {
        *("mujoco", "numpy", "numba", "scipy", "scikit-learn", "pandas", "pyarrow", "snakemake")
    }


def test_a_library_that_is_not_installed_is_recorded_as_such(monkeypatch):
    real = importlib.metadata.version

    def version(name):
        if name == "mujoco":
            raise importlib.metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(importlib.metadata, "version", version)
    library_versions.cache_clear()
    try:
        versions = library_versions()
    finally:
        library_versions.cache_clear()
    assert versions["mujoco"] is None
    assert versions["numpy"] == real("numpy")


def test_inspect_prints_the_versions(tmp_path, capsys):
    path = artifact(tmp_path / "a.parquet")
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    at = lines.index("versions:")
    printed = dict(line.strip().split(": ", 1) for line in lines[at + 1 : at + 2 + len(LIBRARIES)])
    expected = {n: provenance.version_label(v) for n, v in library_versions().items()}
    assert printed == expected


def test_inspect_says_when_an_artifact_records_no_versions(tmp_path, capsys):
    path = artifact(tmp_path / "a.parquet")
    edit_metadata(path, without_versions)
    assert main(["inspect", str(path)]) == 0
    assert "versions: not recorded" in capsys.readouterr().out


# --- mixed versions are seen, not refused ------------------------------------------------------


def test_an_input_made_with_another_numpy_gives_one_warning_line_in_the_job_log(tmp_path):
    path = artifact(tmp_path / "in.parquet")
    edit_metadata(path, with_numpy("1.26.0"))
    log = tmp_path / "logs" / "job.log"
    with job(str(log)):
        frame, _ = read_checked(path, "metrics", PARAMS, tmp_path / "out.parquet")
    pd.testing.assert_frame_equal(frame, METRICS.astype(frame.dtypes.to_dict()))
    warnings = [line for line in log.read_text().splitlines() if " WARNING " in line]
    assert len(warnings) == 1
    (line,) = warnings
    assert str(path) in line
    assert f"numpy 1.26.0 (this job: {installed('numpy')})" in line
    for name in LIBRARIES:  # the libraries that did not move are not named
        if name != "numpy":
            assert f"{name} " not in line


def test_an_input_made_with_the_same_versions_gives_no_warning(tmp_path):
    path = artifact(tmp_path / "in.parquet")
    log = tmp_path / "job.log"
    with job(str(log)):
        read_table(path, "metrics")
    assert "WARNING" not in log.read_text()


def test_an_artifact_from_before_versions_were_recorded_is_read_with_an_info_line(tmp_path):
    path = artifact(tmp_path / "old.parquet")
    edit_metadata(path, without_versions)
    log = tmp_path / "job.log"
    with job(str(log)):
        frame = read_table(path, "metrics")
    assert len(frame) == len(METRICS)
    text = log.read_text()
    assert "WARNING" not in text
    assert f"{path}: records no library versions" in text


def test_check_versions_names_every_library_that_moved_in_one_line(caplog):
    recorded = {**library_versions(), "numpy": "1.26.0", "scipy": None}
    with caplog.at_level("WARNING", logger="flockpipe"):
        diffs = check_versions({VERSIONS_KEY: recorded}, "x.parquet")
    now = library_versions()
    assert diffs == [("numpy", "1.26.0", now["numpy"]), ("scipy", None, now["scipy"])]
    (record,) = caplog.records
    assert record.getMessage() == (
        f"x.parquet was made with numpy 1.26.0 (this job: {now['numpy']}), scipy not installed "
        f"(this job: {now['scipy']}); its numbers may differ from a rerun here"
    )


def test_a_version_only_one_side_records_is_not_a_difference():
    assert provenance.version_differences({"numpy": "1"}, {"numpy": "1", "scipy": "2"}) == []
    assert provenance.version_differences({"numpy": "1", "mesa": "3"}, {"numpy": "2"}) == [
        ("numpy", "1", "2")
    ]


# --- over a results/ tree: compare and the summary ---------------------------------------------


def two_trees(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for name in ("N4.metrics.parquet", "N8.metrics.parquet"):
        artifact(a / "sim" / name)
    (a / "tables").mkdir()
    (a / "tables" / "t.csv").write_text("x\n1\n")
    shutil.copytree(a, b)
    return a, b


def test_compare_names_a_version_difference_with_both_versions(tmp_path):
    a, b = two_trees(tmp_path)
    numpy = installed("numpy")
    edit_metadata(b / "sim" / "N8.metrics.parquet", with_numpy("1.26.0"))
    lines = version_report(a, b)
    assert lines[0] == "library versions that differ: 1"
    assert lines[1] == f"  numpy: {numpy} in {a}; {numpy} (1 files), 1.26.0 (1 files) in {b}"
    assert len(lines) == 2


def test_compare_of_trees_made_with_the_same_versions_says_none_differ(tmp_path):
    a, b = two_trees(tmp_path)
    (line,) = version_report(a, b)
    assert line.startswith("library versions that differ: 0 (python ")
    assert f"numpy {installed('numpy')}" in line


def test_compare_counts_the_artifacts_that_record_no_versions(tmp_path):
    a, b = two_trees(tmp_path)
    for path in (a / "sim").glob("*.parquet"):
        edit_metadata(path, without_versions)
    lines = version_report(a, b)
    assert lines[-1] == f"artifacts that record no versions: 2 in {a}, 0 in {b}"
    # every name is recorded on one side only: it differs from "not recorded"
    assert lines[0] == f"library versions that differ: {1 + len(LIBRARIES)}"


def test_the_summary_sentence_states_the_versions_of_its_inputs(tmp_path):
    a, _ = two_trees(tmp_path)
    paths = [*sorted((a / "sim").glob("*.parquet")), a / "tables" / "t.csv"]
    v = library_versions()
    text = versions_text(paths)
    assert text.startswith(f"Made with Python {v['python']}, mujoco ")
    assert f"numpy {v['numpy']}," in text
    assert "(as the 2 input artifacts record)." in text
    edit_metadata(paths[0], with_numpy("1.26.0"))
    assert "1.26.0 (1 files)" in versions_text(paths)
    edit_metadata(paths[1], without_versions)
    assert versions_text(paths).endswith(" 1 input artifacts record no versions.")
    assert census(paths).unrecorded == 1


def test_the_summary_sentence_when_no_input_records_versions(tmp_path):
    path = artifact(tmp_path / "a.parquet")
    edit_metadata(path, without_versions)
    assert versions_text([path]).startswith("The inputs record no library versions")


@pytest.fixture(autouse=True)
def _fresh_versions():
    """Each test sees the versions of this process (one test replaces importlib.metadata)."""
    library_versions.cache_clear()
    yield
    library_versions.cache_clear()
