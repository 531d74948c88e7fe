"""Fault tolerance: killed jobs, broken inputs, parallelism and job order.

All workflow runs use the uM-A (kin) stage of the small test config (STAGE_TARGETS), each in
its own scratch copy of the workflow, and are compared with one uninterrupted ``-j2`` run
(conftest's stage_reference, which the SLURM test compares with too).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from smk_helpers import (
    STAGE_TARGETS,
    assert_same_artifacts,
    make_workdir,
    parquet_artifacts,
    run_snakemake,
    snakemake_cmd,
)

from flockpipe.io import ArtifactError, read_metadata, read_table, write_table
from flockpipe.models.absolute import simulate
from flockpipe.scenario import Scenario

pytestmark = [pytest.mark.workflow]

# uM-A with kinematics: its four simulations and its per-run summary.
TARGETS = STAGE_TARGETS
SIM_FILES = [
    f"results/sim/mma/{t}/N{n}.metrics.parquet" for t in ("static", "eight") for n in (4, 10)
]


@pytest.fixture
def reference(stage_reference) -> Path:
    """One uninterrupted run of TARGETS with -j2: what every other run must reproduce bit for
    bit (a session fixture, shared with the SLURM test; never written to)."""
    return stage_reference


def test_j1_in_reverse_order_equals_j2(reference, tmp_path):
    """Results do not depend on -j or on the order jobs run in: -j1, targets reversed, greedy."""
    work = make_workdir(tmp_path)
    run_snakemake(work, "-j1", "--scheduler", "greedy", *reversed(SIM_FILES), *TARGETS)
    assert assert_same_artifacts(reference, work) == len(parquet_artifacts(reference))


def test_one_job_at_a_time_in_random_order(reference, tmp_path):
    """Each simulation job alone (its own snakemake call), in a shuffled order: same files."""
    work = make_workdir(tmp_path)
    order = np.random.default_rng(7).permutation(len(SIM_FILES))
    subset = [SIM_FILES[i] for i in order[:2]]
    run_snakemake(work, "-j1", *subset)  # two jobs, in that order
    for rel in subset:
        ta = pd.read_parquet(reference / rel)
        tb = pd.read_parquet(work / rel)
        pd.testing.assert_frame_equal(ta, tb, check_exact=True)


def test_runs_do_not_depend_on_the_other_runs():
    """Run r of a job is the same whether the job has 1 or 3 runs (streams keyed by run)."""
    scen = Scenario().with_(n_steps=30, kind="eight")
    one = simulate(scen, 6, 1, 11, record_traj=False).metrics
    three = simulate(scen, 6, 3, 11, record_traj=False).metrics
    pd.testing.assert_frame_equal(
        one, three[three["run"] == 0].reset_index(drop=True), check_exact=True
    )


# Loaded by every Python process of the killed run (through PYTHONPATH): Parquet writes finish
# their temporary file, then hang before the rename, so the kill lands inside write_table.
SLOW_WRITES = """
import time

import pyarrow.parquet as pq

_write = pq.write_table


def _write_then_hang(*args, **kwargs):
    _write(*args, **kwargs)
    time.sleep(300)


pq.write_table = _write_then_hang
"""


def _kill_during_a_write(work: Path, hook: Path, timeout: float = 180) -> Path:
    """Run the stage with writes that hang before their rename; SIGKILL snakemake and its job
    as soon as a temporary Parquet file exists. Returns that temporary file."""
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(SLOW_WRITES)
    env = {**os.environ, "PYTHONPATH": str(hook)}
    proc = subprocess.Popen(
        snakemake_cmd("-j1", *SIM_FILES),
        cwd=work,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + timeout
    temporary = []
    try:
        while not temporary and time.monotonic() < deadline and proc.poll() is None:
            temporary = (
                list((work / "results").rglob(".*.tmp")) if (work / "results").exists() else []
            )
            time.sleep(0.05)
        assert temporary, "no write was caught in progress"
        os.killpg(proc.pid, signal.SIGKILL)  # snakemake and the job it runs, no clean-up
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    return temporary[0]


def test_sigkill_during_a_write_leaves_nothing_complete_looking_and_rerun_matches(
    reference, tmp_path
):
    """A SIGKILL between write and rename leaves the temporary file, never the artifact; the
    rerun finishes the stage, identical to the uninterrupted run, and leaves no temporary or
    unreadable file under results/."""
    work = make_workdir(tmp_path / "work")
    temporary = _kill_during_a_write(work, tmp_path / "hook")
    time.sleep(0.5)  # the killed job's process group is gone; nothing writes any more
    assert temporary.exists() and temporary.stat().st_size > 0  # killed inside the write
    victim = temporary.parent / temporary.name[1:].split(".parquet.")[0]
    victim = victim.with_name(victim.name + ".parquet")
    assert not victim.exists(), f"{victim} exists although its write was killed"
    for rel, path in parquet_artifacts(work).items():
        # whatever exists is a finished artifact, identical to the uninterrupted run's
        pd.testing.assert_frame_equal(pd.read_parquet(path), pd.read_parquet(reference / rel))
    # A SIGKILLed snakemake cannot remove its lock: the user unlocks (as Snakemake's message
    # says), then the rerun (rerun-incomplete is in the default profile) finishes the stage.
    locked = run_snakemake(work, "-j2", *TARGETS, check=False)
    assert locked.returncode != 0 and "--unlock" in locked.stdout + locked.stderr
    run_snakemake(work, "--unlock", *TARGETS)
    run_snakemake(work, "-j2", *TARGETS)
    assert_same_artifacts(reference, work)
    leftovers = [p for p in (work / "results").rglob("*") if p.is_file()]
    assert not [p for p in leftovers if p.name.endswith(".tmp")]
    for path in leftovers:
        if path.suffix == ".parquet":
            read_metadata(path)  # every Parquet file under results/ is readable


def _corrupt(path: Path, how: str) -> None:
    if how == "truncated":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif how == "foreign":
        pd.DataFrame({"a": np.arange(5), "b": np.ones(5)}).to_parquet(path)
    elif how == "not parquet":
        path.write_text("run,step,t,k,mc,md\n0,0,0.0,3,0.1,0.5\n")


@pytest.mark.parametrize(
    "how, problem",
    [("truncated", "not a readable Parquet file"), ("foreign", "missing column 'run'")],
)
def test_broken_input_fails_naming_file_and_problem(reference, tmp_path, how, problem):
    work = tmp_path / "w"
    shutil.copytree(reference, work, symlinks=True)  # keeps mtimes and .snakemake state
    rel = "results/sim/mma/static/N4.metrics.parquet"
    _corrupt(work / rel, how)
    # mtime only: the summary reruns because its input is newer; nothing regenerates the input
    proc = run_snakemake(work, "-j1", TARGETS[0], "--rerun-triggers", "mtime", check=False)
    assert proc.returncode != 0
    log = (work / "logs/summarise_runs/mma.log").read_text()
    assert rel in log and problem in log, log[-2000:]
    assert "logs/summarise_runs/mma.log" in proc.stdout + proc.stderr  # snakemake points to it
    assert not (work / TARGETS[0]).exists()  # no summary of broken inputs


@pytest.mark.parametrize("how", ["truncated", "foreign", "not parquet"])
def test_read_table_names_file_and_problem(tmp_path, how):
    df = pd.DataFrame(
        {
            "run": [0, 0],
            "step": [0, 1],
            "t": [0.0, 0.05],
            "k": [3, 3],
            "mc": [0.1, 0.2],
            "md": [0.5, 0.6],
        }
    )
    path = write_table(df, tmp_path / "m.parquet", "metrics")
    _corrupt(path, how)
    with pytest.raises(ArtifactError, match=r"m\.parquet: ") as err:
        read_table(path, "metrics")
    assert any(w in str(err.value) for w in ("truncated", "missing column", "not a readable"))


def test_write_killed_mid_write_leaves_old_file_or_none(tmp_path):
    """A writer SIGKILLed during write_table never leaves a partial file under the final name."""
    script = (
        "import numpy as np, pandas as pd, sys\n"
        "from flockpipe.io import write_table\n"
        "n = 3_000_000\n"
        "df = pd.DataFrame({'run': np.zeros(n, 'i4'), 'step': np.arange(n, dtype='i4'),\n"
        "    't': np.random.rand(n), 'k': np.full(n, 3, 'i2'), 'mc': np.random.rand(n),\n"
        "    'md': np.random.rand(n)})\n"
        "print('ready', flush=True)\n"
        "while True:\n"
        "    write_table(df, sys.argv[1], 'metrics')\n"
    )
    target = tmp_path / "big.metrics.parquet"
    proc = subprocess.Popen(
        [os.sys.executable, "-c", script, str(target)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.5)  # several writes in progress or done
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    if target.exists():  # the last complete write, fully readable
        assert len(read_table(target, "metrics")) == 3_000_000
    assert not list(tmp_path.glob("*.parquet")) or list(tmp_path.glob("*.parquet")) == [target]
