"""Shared fixtures: the paper's config, a scenario built from it, the repository root, one
complete run of the workflow at the test settings (config/test.yaml) and one run of the uM-A
stage at the small config of the workflow tests (smk_helpers), each read by several files."""

import fcntl
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import settings
from smk_helpers import STAGE_TARGETS, make_workdir, run_snakemake

from flockpipe.registry import MODELS
from flockpipe.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]

# Property tests assert behaviour, never speed: no per-example deadline (hypothesis' 200 ms
# default fails examples that the first numba compilation, or a busy machine, slows down).
settings.register_profile("flockpipe", deadline=None)
# ``pytest --hypothesis-profile=many``: a hundred times the default examples, for a search of
# rare failures once in a while (a test that fails there on correct code depends on the draw).
settings.register_profile("many", parent=settings.get_profile("flockpipe"), max_examples=10_000)
settings.load_profile("flockpipe")


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def config() -> dict:
    with open(ROOT / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope="session")
def scenario(config) -> Scenario:
    return Scenario.from_config(config, traj="eight")


def snakemake_on_small_run(
    work: Path, *args: str, snakefile: Path = ROOT / "Snakefile", overlays=(), check=True
):
    """``snakemake ARGS`` on the workdir of :func:`small_run`, at its config (test.yaml) with
    the config files ``overlays`` on top."""
    cmd = [
        sys.executable, "-m", "snakemake", "--nocolor", *args,
        "--configfile", str(ROOT / "config" / "test.yaml"), *map(str, overlays),
        "--directory", str(work), "-s", str(snakefile),
    ]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


# The uM-A kernels (mma-nokin runs the same ones), which both SHARED_RUNS fixtures run.
UMA_MODELS = ("mma", "mma-nokin")


def compile_kernels(tmp_path_factory, models, lock: bool) -> None:
    """``python -m flockpipe.warm MODELS`` on this checkout's library, as the workflow's
    ``onstart`` does, so that the workflow runs of the fixtures below find the kernels cached.

    On a cold numba cache both fixtures start at once, on two workers, and each workflow's
    warm-up compiled the uM-A kernels, the larger part of the work (about 80 of 130 CPU seconds),
    at the same moment. With ``lock`` the call holds a file lock shared by the workers of this
    session: one of them compiles the uM-A kernels, the other waits for it and then loads them,
    and small_run compiles every other model's kernels before it waits. On a warm cache it takes
    seconds.
    """
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the session's folder, above each worker's popen-gwN
    # this checkout's library: the files the workflow's jobs import (and numba caches by path)
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cmd = [sys.executable, "-m", "flockpipe.warm", *models]
    with open(base / "numba-uma.lock", "w") as fh:
        if lock:
            fcntl.flock(fh, fcntl.LOCK_EX)  # released when the file closes
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}")


@pytest.fixture(scope="session")
def small_run(tmp_path_factory) -> Path:
    """A workdir where ``snakemake -j2 all`` ran to completion with config/test.yaml."""
    compile_kernels(tmp_path_factory, [m for m in MODELS if m not in UMA_MODELS], lock=False)
    compile_kernels(tmp_path_factory, UMA_MODELS, lock=True)
    work = tmp_path_factory.mktemp("wf")
    snakemake_on_small_run(work, "-j2", "all")
    return work


@pytest.fixture(scope="session")
def stage_reference(tmp_path_factory) -> Path:
    """A workdir where one uninterrupted ``snakemake -j2`` of STAGE_TARGETS ran at the small
    config (smk_helpers.small_config): the run that the fault-tolerance runs (killed, reordered,
    -j1) and the SLURM run must reproduce bit for bit, and that the warm-up test edits. Tests
    that change files copy it first."""
    compile_kernels(tmp_path_factory, UMA_MODELS, lock=True)
    work = make_workdir(tmp_path_factory.mktemp("reference"))
    run_snakemake(work, "-j2", *STAGE_TARGETS)
    return work


# Session fixtures that run the workflow: every test reading one runs on the worker that built it.
SHARED_RUNS = ("small_run", "stage_reference")
# The groups handed out first, in this order. small_run, the longest, never starts late; the
# worker beside it runs two files that start no numba kernel (schema and cross-key checks,
# snakemake dry runs and refused configs) while small_run's warm-up compiles the uM-A kernels on
# a cold cache, and only then stage_reference, whose uM-A jobs load those kernels instead of
# compiling them a second time at the same moment (about 80 CPU seconds).
FIRST_GROUPS = (
    "small_run",
    "tests/test_config_errors.py",
    "tests/test_configcheck_cross.py",
    "stage_reference",
)


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``-n``, ``--dist loadgroup``): every test reading a session fixture of
    SHARED_RUNS runs on the worker that built it, so each workflow run is built once; the tests
    of any other file run on one worker, so module fixtures are built once too.

    The groups reach the workers in the order of the items (``--no-loadscope-reorder`` in
    pyproject): FIRST_GROUPS, then the other files, most tests first, as pytest-xdist orders
    them itself. Its own order sent small_run and stage_reference out second to last and last
    (8 tests and 7), so the suite ended on two long workflow runs.
    """
    groups = {}
    for item in items:
        group = next((f for f in SHARED_RUNS if f in item.fixturenames), None)
        group = group or item.nodeid.split("::")[0]
        groups.setdefault(group, []).append(item)
        item.add_marker(pytest.mark.xdist_group(group))
    first = [g for g in FIRST_GROUPS if g in groups]
    # sorted() is stable and dicts keep their order: every worker collects the same order
    rest = sorted((g for g in groups if g not in first), key=lambda g: -len(groups[g]))
    items[:] = [item for group in first + rest for item in groups[group]]
