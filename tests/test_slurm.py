"""The workflow on a real SLURM cluster gives the same artifacts as a local run.

The SLURM run is the uM-A stage of the small config (STAGE_TARGETS: simulations and their
summary), compared with the local ``-j2`` run of the same targets that the fault-tolerance tests
compare with too (conftest's stage_reference), so the local run is made once for both.

Needs a running SLURM (``.ci/setup_slurm.sh`` brings up a single-node cluster on localhost; this
test runs it itself when SLURM is installed but not up and we are root). Skipped, with the reason,
where SLURM cannot be started or snakemake-executor-plugin-slurm is missing; under CI=true that
fails instead, so CI cannot go green without it.

The CI cluster has no accounting (no slurmdbd), which the plugin does not expect:
- job status: the plugin picks ``sacct`` whenever the binary exists, but ``sacct`` only answers
  "Slurm accounting storage is disabled"; we pass ``--slurm-status-command squeue``, which works
  because setup_slurm.sh keeps finished jobs in slurmctld for MinJobAge = 600 s;
- account: with no ``slurm_account`` the plugin guesses one with ``sacct``, which fails with a
  warning, and then submits without ``-A`` (what a cluster without accounting wants);
- jobs went through SLURM: ``sacct`` cannot tell, so we read the SLURM job ids the plugin logs and
  ask ``scontrol show job`` (slurmctld still holds them) for their name, state and exit code.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import time

import pytest
from smk_helpers import (
    ROOT,
    STAGE_TARGETS,
    assert_same_artifacts,
    make_workdir,
    run_snakemake,
    small_config,
)

pytestmark = [pytest.mark.workflow, pytest.mark.slow]

SETUP = ROOT / ".ci" / "setup_slurm.sh"


def _slurm_up() -> tuple[bool, str]:
    try:
        out = subprocess.run(
            ["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, timeout=20
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f"sinfo failed: {exc}"
    states = out.stdout.split()
    if out.returncode == 0 and any(s.rstrip("*") in ("idle", "mixed") for s in states):
        return True, ""
    return False, f"no idle SLURM node (sinfo: {out.stdout.strip()} {out.stderr.strip()})"


def _unavailable(reason: str) -> None:
    """Skip with the reason; under CI (CI=true), where .ci/run installs both, fail instead."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI must run the SLURM test, but {reason}")
    pytest.skip(reason)


def _require_slurm() -> None:
    """Skip with a visible reason unless a SLURM cluster and the executor plugin are usable."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        _unavailable(
            "snakemake-executor-plugin-slurm is not installed (pip install flockpipe[slurm])"
        )
    if shutil.which("sbatch") is None and not (os.geteuid() == 0 and SETUP.exists()):
        _unavailable("SLURM is not installed (run .ci/setup_slurm.sh as root)")
    up, why = _slurm_up() if shutil.which("sinfo") else (False, "sinfo not found")
    if not up and os.geteuid() == 0 and SETUP.exists():
        setup = subprocess.run(["bash", str(SETUP)], capture_output=True, text=True, timeout=600)
        up, why = _slurm_up() if shutil.which("sinfo") else (False, "sinfo not found")
        if not up:
            why = f"{why}; .ci/setup_slurm.sh said: {(setup.stdout + setup.stderr).strip()[-500:]}"
    if not up:
        _unavailable(f"SLURM cannot be started: {why}")


def _scontrol_job(job_id: str) -> dict[str, str]:
    out = subprocess.run(
        ["scontrol", "-o", "show", "job", job_id], capture_output=True, text=True, timeout=20
    )
    assert out.returncode == 0, f"scontrol show job {job_id}: {out.stderr}"
    return dict(re.findall(r"(\w+)=(\S*)", out.stdout))


def test_slurm_run_matches_local_run(stage_reference, tmp_path):
    _require_slurm()
    local = stage_reference  # made with -j2 on this host, never written to

    cluster = make_workdir(tmp_path / "slurm")
    t0 = time.perf_counter()
    proc = run_snakemake(
        cluster,
        "--workflow-profile",
        "profiles/slurm",
        "-j4",
        "--slurm-status-command",
        "squeue",  # no accounting: see the module docstring
        "--slurm-init-seconds-before-status-checks",
        "2",  # short jobs: poll early
        *STAGE_TARGETS,
        timeout=420,
    )
    t_slurm = time.perf_counter() - t0
    print(f"small config, uM-A stage through SLURM: {t_slurm:.1f} s")

    text = proc.stdout + proc.stderr
    run_id = re.search(r"SLURM run ID: (\S+)", text)
    assert run_id, "the slurm executor did not start"
    submitted = re.findall(r"Job (\d+) has been submitted with SLURM jobid (\d+)", text)
    planned = re.search(r"^total\s+(\d+)", text, re.MULTILINE)
    assert submitted, "no job was submitted to SLURM"
    assert planned and len(submitted) == int(planned.group(1)), (
        f"{len(submitted)} SLURM jobs for {planned and planned.group(1)} planned jobs"
    )
    assert "localrule" not in text, "a job ran on the submitting host instead of through SLURM"
    for _, slurm_id in submitted:
        info = _scontrol_job(slurm_id)
        assert info["JobName"] == run_id.group(1), info
        assert info["JobState"] == "COMPLETED", info
        assert info["ExitCode"] == "0:0", info

    n_files = assert_same_artifacts(local, cluster)
    config = small_config()
    n_sims = len(config["experiment"]["n_robots"]) * len(config["trajectory"]["kinds"])
    assert n_files >= n_sims + len(STAGE_TARGETS)  # every simulation's file, not the summary alone
