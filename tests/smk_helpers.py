"""Helpers of the workflow tests: a scratch copy of the workflow, running snakemake, artifacts.

Each test runs the workflow in its own copy (Snakefile, workflow/, config/, profiles/ and the
library in src/, linked or copied, which the copy runs) under a temporary directory, so that it
never touches the repository's results/ and tests can run side by side. The config is
config/config.yaml with config/test.yaml and the test's overrides on top.
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import yaml

# the merge of a --configfile over the config, as the CLI's --config overlay does it
from flockpipe.configcheck import merge_config as merge

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_PARTS = ("Snakefile", "workflow", "config", "profiles", "src")

# The stage of the DAG the fault-tolerance, SLURM and warm-up tests run (conftest's
# stage_reference): the uM-A (kin) simulations of the small config and their per-run summary.
STAGE_TARGETS = ("results/summary/mma.runs.parquet",)

# Keys of the small config of these tests on top of config/test.yaml: few steps, few runs.
SMALL = {
    "experiment": {"n_robots": [4, 10], "n_steps": 200, "k_start": 50},
    "mma": {"calibrate": False},
}

# Provenance keys that legitimately differ between two runs of the same job.
VOLATILE_METADATA = {"wall_s", "created", "host"}


def load_yaml(path: Path) -> dict[str, Any]:
    with open(path) as fh:
        return yaml.safe_load(fh) or {}


def small_config(overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """config.yaml + test.yaml + SMALL + ``overrides``: a complete, valid small config."""
    cfg = load_yaml(ROOT / "config" / "config.yaml")
    if (ROOT / "config" / "test.yaml").exists():
        cfg = merge(cfg, load_yaml(ROOT / "config" / "test.yaml"))
    return merge(merge(cfg, SMALL), overrides or {})


def make_workdir(path: Path, config: dict[str, Any] | None = None, library: str = "link") -> Path:
    """Copy the workflow into ``path``; write ``config`` (default: small_config()) as run.yaml.

    ``library="link"`` makes ``path/src`` a symbolic link to the repository's ``src/``: the
    workflow resolves it (``workflow/own_library.py``), so its jobs import the very files the
    test process imports and share their numba cache, which numba keys by the source file's
    absolute path (a copied library recompiles every kernel, a minute or two per workdir).
    ``library="copy"`` copies it, for the tests that edit or remove the workdir's library.
    """
    if library not in ("link", "copy"):
        raise ValueError(f"library must be 'link' or 'copy', not {library!r}")
    path.mkdir(parents=True, exist_ok=True)
    for part in WORKFLOW_PARTS:
        src = ROOT / part
        if part == "src" and library == "link":
            (path / part).symlink_to(src, target_is_directory=True)
        elif src.is_dir():
            shutil.copytree(
                src, path / part, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__")
            )
        elif src.exists():
            shutil.copy2(src, path / part)
    write_config(path, small_config() if config is None else config)
    return path


def write_config(workdir: Path, config: dict[str, Any], name: str = "run.yaml") -> Path:
    target = workdir / "config" / name
    with open(target, "w") as fh:
        yaml.safe_dump(config, fh, sort_keys=False)
    return target


def snakemake_cmd(*args: str, configfile: str = "config/run.yaml") -> list[str]:
    return [sys.executable, "-m", "snakemake", "--configfile", configfile, "--nocolor", *args]


def run_snakemake(
    workdir: Path,
    *args: str,
    timeout: float = 300,
    configfile: str = "config/run.yaml",
    check: bool = True,
) -> subprocess.CompletedProcess:
    """Run snakemake in ``workdir``; with ``check`` a failure raises with its output."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.run(
        snakemake_cmd(*args, configfile=configfile),
        cwd=workdir,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed ({proc.returncode}):\n"
            f"{proc.stdout[-4000:]}\n{proc.stderr[-6000:]}"
        )
    return proc


def parquet_artifacts(workdir: Path) -> dict[str, Path]:
    """Every Parquet file under results/, by path relative to the workdir."""
    base = workdir / "results"
    return {str(p.relative_to(workdir)): p for p in sorted(base.rglob("*.parquet"))}


def artifact_content(path: Path) -> tuple[Any, dict[str, Any]]:
    """(data table without schema metadata, provenance metadata without volatile keys)."""
    from flockpipe.io import read_metadata

    table = pq.read_table(path)
    meta = {k: v for k, v in read_metadata(path).items() if k not in VOLATILE_METADATA}
    return table.replace_schema_metadata(None), meta


def assert_same_artifacts(a: Path, b: Path) -> int:
    """Assert that workdirs ``a`` and ``b`` hold the same Parquet files with identical data.

    Returns the number of files compared.
    """
    fa, fb = parquet_artifacts(a), parquet_artifacts(b)
    assert fa, f"no Parquet artifacts under {a}/results"
    assert sorted(fa) == sorted(fb), f"different artifact sets: {sorted(set(fa) ^ set(fb))}"
    for rel in fa:
        ta, ma = artifact_content(fa[rel])
        tb, mb = artifact_content(fb[rel])
        assert ta.schema == tb.schema, f"{rel}: schemas differ"
        assert ta.equals(tb), f"{rel}: data differ"
        assert ma == mb, f"{rel}: metadata differ: {ma} != {mb}"
    return len(fa)


def job_triggers(
    workdir: Path, overrides: dict[str, Any], targets: tuple[str, ...] = ("all",)
) -> dict[tuple[str, tuple[str, ...]], tuple[list[str], list[str]]]:
    """Every job of the DAG of ``targets`` at config.yaml + test.yaml + ``overrides``, with the
    two things Snakemake's params and input rerun triggers compare: the serialised params and
    the input files (what the persistence layer records for an output and checks next time).

    Built in this process through Snakemake's API (a fraction of a second per config, where a
    ``snakemake -n`` process costs seconds), keyed by (rule, outputs).
    """
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import (
        ConfigSettings,
        DAGSettings,
        OutputSettings,
        Quietness,
        ResourceSettings,
    )

    workdir.mkdir(parents=True, exist_ok=True)
    with SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
        wf_api = api.workflow(
            resource_settings=ResourceSettings(cores=1),
            config_settings=ConfigSettings(
                configfiles=[ROOT / "config" / "test.yaml"], config=copy.deepcopy(overrides)
            ),
            snakefile=ROOT / "Snakefile",
            workdir=workdir,
        )
        workflow = wf_api._workflow
        workflow.dag_settings = wf_api.dag(DAGSettings(targets=set(targets))).dag_settings
        workflow._prepare_dag(forceall=False, ignore_incomplete=True, lock_warn_only=True)
        workflow._build_dag()
        store = workflow.persistence
        return {
            (job.rule.name, tuple(sorted(map(str, job.output)))): (
                store._params(job),
                store._input(job),
            )
            for job in workflow.dag.jobs
        }


def triggered_rules(base: dict, variant: dict) -> set[str]:
    """Rules with a job that is new in ``variant`` or whose params or inputs differ from
    ``base`` (both from :func:`job_triggers`): the jobs Snakemake reruns itself, before the
    ones downstream of them."""
    return {key[0] for key, value in variant.items() if base.get(key) != value}
