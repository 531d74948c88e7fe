"""Bad arguments to ``flockpipe`` exit non-zero with the usage and a message naming the problem."""

from __future__ import annotations

import subprocess
import sys

import pytest

from flockpipe.cli import main


def run_cli(argv: list[str], capsys) -> tuple[int, str]:
    """Exit code and stderr of ``flockpipe argv`` run in-process (argparse exits via SystemExit)."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


SIM = ["simulate", "mma", "--steps", "2"]


def sim(*extra: str) -> list[str]:
    """``simulate mma`` of 4 robots for 2 steps, with ``extra`` arguments."""
    return [*SIM, "--n", "4", *extra, "--out", "x.parquet"]


BAD_ARGS = {
    "no command": ([], "required: command"),
    "unknown command": (["frobnicate"], "invalid choice: 'frobnicate'"),
    "unknown model": (
        ["simulate", "mmx", "--n", "4", "--out", "x.parquet"],
        "invalid choice: 'mmx'",
    ),
    "unknown flag": (
        [*SIM, "--n", "4", "--out", "x.parquet", "--fast"],
        "unrecognized arguments: --fast",
    ),
    "missing --out": ([*SIM, "--n", "4"], "--out"),
    "missing --n": ([*SIM, "--out", "x.parquet"], "--n"),
    "N zero": ([*SIM, "--n", "0", "--out", "x.parquet"], "argument --n: must be >= 1, got 0"),
    "N not an integer": (
        [*SIM, "--n", "four", "--out", "x.parquet"],
        "argument --n: expected an integer",
    ),
    "runs zero": (sim("--runs", "0"), "argument --runs"),
    "steps negative": (
        ["simulate", "mma", "--n", "4", "--steps", "-3", "--out", "x"],
        "argument --steps",
    ),
    "seed negative": (sim("--seed", "-1"), "argument --seed"),
    "unknown trajectory": (
        sim("--traj", "circle"),
        "invalid choice: 'circle'",
    ),
    "k >= N": (sim("--k", "4"), "k <= N - 1 = 3"),
    "k zero": (sim("--k", "0"), "argument --k"),
    "unknown --set key": (
        sim("--set", "gain=2"),
        "unknown scenario parameters: ['gain']",
    ),
    "--set wrong type": (
        sim("--set", "k_u=fast"),
        "'k_u' must be a finite number",
    ),
    "--set without =": (sim("--set", "k_u"), "expected KEY=VALUE"),
    "unknown --option": (
        sim("--option", "speed=2"),
        "has no option 'speed'",
    ),
    "missing --config": (
        sim("--config", "nonexistent.yaml"),
        "nonexistent.yaml",
    ),
    "bench repeat zero": (["bench", "mma", "--n", "4", "--repeat", "0"], "argument --repeat"),
    "inspect without file": (["inspect"], "file"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGS))
def test_bad_arguments_exit_with_usage(case, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv, message = BAD_ARGS[case]
    code, err = run_cli(argv, capsys)
    assert code not in (0, None), f"{case}: exit code {code}"
    assert "usage: flockpipe" in err, f"{case}: no usage in\n{err}"
    assert message in err, f"{case}: {message!r} not in\n{err}"
    assert not list(tmp_path.iterdir()), f"{case}: wrote {list(tmp_path.iterdir())}"


@pytest.mark.parametrize("content", [b"", b"PAR1 this is not parquet", b"x,y\n1,2\n"])
def test_inspect_bad_file_names_it(content, capsys, tmp_path):
    path = tmp_path / "broken.parquet"
    path.write_bytes(content)
    code, err = run_cli(["inspect", str(path)], capsys)
    assert code == 2
    assert str(path) in err and "not a readable Parquet file" in err


def test_inspect_missing_file_names_it(capsys, tmp_path):
    path = tmp_path / "absent.parquet"
    code, err = run_cli(["inspect", str(path)], capsys)
    assert code == 2 and str(path) in err


def test_console_script_exit_code():
    """The installed entry point exits 2 with usage (not a traceback) on a bad argument."""
    proc = subprocess.run(
        [sys.executable, "-m", "flockpipe.cli", "simulate", "mma", "--n", "x"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "usage: flockpipe simulate" in proc.stderr and "Traceback" not in proc.stderr


def test_missing_calibration_file_is_named(capsys, tmp_path):
    """A model option pointing at a calibration table that does not exist names the file."""
    pytest.importorskip("flockpipe.models.canonical")
    missing = tmp_path / "transitions.parquet"
    code, err = run_cli(
        [
            *SIM[:1],
            "mmc-recorded",
            "--n",
            "10",
            "--steps",
            "2",
            "--option",
            f"transitions={missing}",
            "--out",
            str(tmp_path / "m.parquet"),
        ],
        capsys,
    )
    assert code == 2 and str(missing) in err
    assert not (tmp_path / "m.parquet").exists()
