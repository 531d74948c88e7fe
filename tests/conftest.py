"""Shared fixtures: the paper's config, a scenario built from it, the repository root, and one
complete run of the workflow at the test settings (config/test.yaml), read by several files."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import settings

from flockpipe.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]

# Property tests assert behaviour, never speed: no per-example deadline (hypothesis' 200 ms
# default fails examples that the first numba compilation, or a busy machine, slows down).
settings.register_profile("flockpipe", deadline=None)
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


@pytest.fixture(scope="session")
def small_run(tmp_path_factory) -> Path:
    """A workdir where ``snakemake -j2 all`` ran to completion with config/test.yaml."""
    work = tmp_path_factory.mktemp("wf")
    snakemake_on_small_run(work, "-j2", "all")
    return work


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``-n``, ``--dist loadgroup``): the tests of one file run on one
    worker, so module fixtures are built once; every test reading :func:`small_run` runs on
    the same worker, so that session fixture (a whole workflow run) is built once too."""
    for item in items:
        group = "small_run" if "small_run" in item.fixturenames else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))
