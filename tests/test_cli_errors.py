"""Bad arguments to ``flockpipe`` exit non-zero with the usage and a message naming the problem."""

from __future__ import annotations

import copy
import subprocess
import sys
from dataclasses import is_dataclass

import pandas as pd
import pytest
import yaml

from flockpipe.calibration.motor import KIND as MOTOR
from flockpipe.cli import SET_KEYS, main, scenario_param
from flockpipe.configcheck import schema_of
from flockpipe.io import read_metadata, write_table
from flockpipe.scenario import Scenario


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
    "no command": ([], "error: the following arguments are required: command"),
    "unknown command": (["frobnicate"], "argument command: invalid choice: 'frobnicate'"),
    "unknown model": (
        ["simulate", "mmx", "--n", "4", "--out", "x.parquet"],
        "argument model: invalid choice: 'mmx'",
    ),
    "unknown flag": (
        [*SIM, "--n", "4", "--out", "x.parquet", "--fast"],
        "unrecognized arguments: --fast",
    ),
    "missing --out": ([*SIM, "--n", "4"], "error: the following arguments are required: --out"),
    "missing --n": (
        [*SIM, "--out", "x.parquet"],
        "error: the following arguments are required: --n",
    ),
    "N zero": ([*SIM, "--n", "0", "--out", "x.parquet"], "argument --n: must be >= 1, got 0"),
    "N not an integer": (
        [*SIM, "--n", "four", "--out", "x.parquet"],
        "argument --n: expected an integer, got 'four'",
    ),
    "runs zero": (sim("--runs", "0"), "argument --runs: must be >= 1, got 0"),
    "steps negative": (
        ["simulate", "mma", "--n", "4", "--steps", "-3", "--out", "x"],
        "argument --steps: must be >= 1, got -3",
    ),
    "seed negative": (sim("--seed", "-1"), "argument --seed: must be >= 0, got -1"),
    "unknown trajectory": (
        sim("--traj", "circle"),
        "argument --traj: invalid choice: 'circle'",
    ),
    "k >= N": (sim("--k", "4"), "metric k must satisfy 1 <= k <= N - 1 = 3, got [4]"),
    "k zero": (sim("--k", "0"), "argument --k: must be >= 1, got 0"),
    "unknown --set key": (
        sim("--set", "gain=2"),
        "argument --set: unknown parameter 'gain'; valid names: D, amplitude,",
    ),
    "--set wrong type": (
        sim("--set", "k_u=fast"),
        "argument --set: k_u must be a number > 0, got 'fast' (config key controller.k_u)",
    ),
    "--set without =": (sim("--set", "k_u"), "argument --set: expected KEY=VALUE, got 'k_u'"),
    # --set values against the schema's type and range (workflow/schemas/config.schema.yaml)
    "--set below exclusive minimum": (
        sim("--set", "D=-1"),
        "argument --set: D must be a number > 0, got -1 (config key controller.D)",
    ),
    "--set above maximum": (
        sim("--set", "board_loss_probability=1.5"),
        "board_loss_probability must be a number >= 0 and <= 1, got 1.5",
    ),
    "--set integer as float": (
        sim("--set", "board_max_missed=1.5"),
        "board_max_missed must be an integer >= 1, got 1.5",
    ),
    "--set not finite": (sim("--set", "k_w=NaN"), "k_w must be a number > 0, got nan"),
    "--set list item out of range": (
        sim("--set", "ks=[3,0]"),
        "ks must be a list of at least 1 distinct items, each an integer >= 1, got [3, 0]",
    ),
    # --set values against the cross-key rules of flockpipe.configcheck, with what they meet
    "--set k_start beyond --steps": (
        ["simulate", "mma", "--n", "4", "--steps", "100", "--set", "k_start=500"]
        + ["--out", "x.parquet"],
        "experiment.k_start = 500 must be < experiment.n_steps = 100",
    ),
    "--set k_start beyond default steps": (
        ["simulate", "mma", "--n", "4", "--set", "k_start=2400", "--out", "x.parquet"],
        "experiment.k_start = 2400 must be < experiment.n_steps = 2400",
    ),
    "--set D beyond sensing range": (
        sim("--set", "D=1.4"),
        "controller.D + metrics.eps = 1.55 must be < sensing.range = 1.5",
    ),
    "--set z_min above D": (
        sim("--set", "z_min=0.5", "--set", "D=0.4"),
        "controller.z_min must not exceed controller.D",
    ),
    "unknown --option": (
        sim("--option", "speed=2"),
        "model 'mma' has no option 'speed'; its options are [",
    ),
    "a table the model takes no numbers from": (
        sim("--option", "gmm=results/calibration/gmm.parquet"),
        "error: model 'mma' takes no gmm table",
    ),
    "missing --config": (
        sim("--config", "nonexistent.yaml"),
        "No such file or directory: 'nonexistent.yaml'",
    ),
    "bench repeat zero": (
        ["bench", "mma", "--n", "4", "--repeat", "0"],
        "argument --repeat: must be >= 1, got 0",
    ),
    "inspect without file": (["inspect"], "error: the following arguments are required: file"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGS))
def test_bad_arguments_exit_with_usage(case, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv, message = BAD_ARGS[case]
    code, err = run_cli(argv, capsys)
    assert code == 2, f"{case}: exit code {code}"
    assert "usage: flockpipe" in err, f"{case}: no usage in\n{err}"
    errors = [line for line in err.splitlines() if "error:" in line]
    assert len(errors) == 1 and "Traceback" not in err, f"{case}: not one error line:\n{err}"
    assert message in errors[0], f"{case}: {message!r} not in the error line\n{err}"
    assert not list(tmp_path.iterdir()), f"{case}: wrote {list(tmp_path.iterdir())}"


def test_unknown_set_name_lists_every_valid_name(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, err = run_cli(sim("--set", "nosuch=1"), capsys)
    assert code == 2
    line = next(line for line in err.splitlines() if "error:" in line)
    assert "argument --set: unknown parameter 'nosuch'; valid names: " in line
    listed = line.split("valid names: ", 1)[1].split(", ")
    assert listed == sorted(SET_KEYS) and {"D", "k_u", "k_start", "ks"} <= set(listed)


def test_set_names_are_the_config_keys_scenarios_read(config):
    """SET_KEYS maps each --set name to the config key Scenario.from_config reads into that
    parameter (the schema entry of that key gives its type and range): changing the key in the
    config changes exactly that parameter. Every parameter but the kind (--traj) has a name."""
    base = Scenario.from_config(config)
    for name, key in SET_KEYS.items():
        schema_of(key)
        old = scenario_param(base, name)
        new = [3, 4] if isinstance(old, tuple) else old + (7 if isinstance(old, int) else 0.0123)
        changed = Scenario.from_config(apply_key(config, key, new))
        assert scenario_param(changed, name) == (tuple(new) if isinstance(old, tuple) else new)
    subs = (base.robot, base.sensing, base.controller, base.trajectory)
    params = {
        *(f for f in base.__dataclass_fields__ if not is_dataclass(getattr(base, f))),
        *(f for sub in subs for f in sub.__dataclass_fields__),
    }
    assert set(SET_KEYS) == params - {"kind"}


def apply_key(config: dict, dotted: str, value) -> dict:
    """A deep copy of ``config`` with the dotted key set to ``value``."""
    out = copy.deepcopy(config)
    *sections, leaf = dotted.split(".")
    node = out
    for section in sections:
        node = node[section]
    node[leaf] = value
    return out


@pytest.mark.parametrize(
    ("assignment", "change"), [("k_u=0.4", {"k_u": 0.4}), ("ks=[3,5]", {"ks": (3, 5)})]
)
def test_valid_set_still_runs(assignment, change, capsys, tmp_path):
    """A value inside the schema's range runs (a tiny run: 6 robots, 5 steps), and uses it."""
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mma", "--n", "6", "--runs", "1", "--steps", "5", "--set", assignment]
    code, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 0, err
    expected = Scenario().with_(**change, n_steps=5).param_hash()
    assert read_metadata(out)["param_hash"] == expected


def test_set_is_checked_against_the_config_file(capsys, tmp_path, monkeypatch, config):
    """With --config, --set meets the file's values: eps = 0.5 puts D + eps = 1.1 inside the
    default sensing range of 1.5 but outside the file's 1.0."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "narrow.yaml"
    path.write_text(yaml.safe_dump(apply_key(config, "sensing.range", 1.0)))
    code, err = run_cli(sim("--config", str(path), "--set", "eps=0.5"), capsys)
    assert code == 2 and "controller.D + metrics.eps = 1.1 must be < sensing.range = 1.0" in err
    assert not (tmp_path / "x.parquet").exists()


def test_config_file_is_checked_against_the_schema(capsys, tmp_path, monkeypatch, config):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(apply_key(config, "controller.D", -1)))
    code, err = run_cli(sim("--config", str(path)), capsys)
    assert code == 2 and "controller.D: -1 is less than or equal to the minimum of 0" in err


@pytest.mark.parametrize("content", [b"", b"PAR1 this is not parquet", b"x,y\n1,2\n"])
def test_inspect_bad_file_names_it(content, capsys, tmp_path):
    path = tmp_path / "broken.parquet"
    path.write_bytes(content)
    code, err = run_cli(["inspect", str(path)], capsys)
    assert code == 2
    assert f"error: {path}: not a readable Parquet file (" in err


def test_inspect_missing_file_names_it(capsys, tmp_path):
    path = tmp_path / "absent.parquet"
    code, err = run_cli(["inspect", str(path)], capsys)
    assert code == 2
    assert f"error: {path}: not a readable Parquet file (" in err
    assert "No such file or directory" in err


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
    assert "error: argument --n: expected an integer, got 'x'" in proc.stderr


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
    assert code == 2
    assert f"error: {missing}: not a readable Parquet file (" in err
    assert "No such file or directory" in err
    assert not (tmp_path / "m.parquet").exists()


def test_lattice_without_a_table_is_solved_from_d0(tmp_path, capsys):
    """``simulate mmr-lattice`` with no lattice table solves d(N) (eqs. 18-21) from --option d0."""
    from flockpipe.calibration.inputs import solved_spacing

    out = tmp_path / "m.parquet"
    argv = ["simulate", "mmr-lattice", "--n", "10", "--steps", "3", "--option", "d0=0.45"]
    assert main([*argv, "--out", str(out)]) == 0
    d, n_ngb = solved_spacing(Scenario(), 10, d0=0.45)
    meta = read_metadata(out)
    assert (meta["d"], meta["n_ngb"]) == (d, n_ngb)


@pytest.mark.parametrize(
    ("overlay", "key", "where"),
    [
        ({"controller": {"k_uu": 0.4}}, "controller.k_uu", "section 'controller'"),
        ({"sead": 7}, "sead", "the config"),
        ({"sensing": {"board": {"noise": 0.1}}}, "sensing.board.noise", "section 'sensing.board'"),
    ],
)
def test_config_overlay_key_not_in_the_schema_is_named(
    overlay, key, where, capsys, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay))
    code, err = run_cli(sim("--config", str(path)), capsys)
    assert code == 2 and "usage: flockpipe simulate" in err
    errors = [line for line in err.splitlines() if "error:" in line]
    assert len(errors) == 1, err
    assert f"error: {path}: unknown config key {key!r}; the keys of {where} are " in errors[0]
    assert not (tmp_path / "x.parquet").exists()


def test_config_overlay_must_be_a_mapping(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "overlay.yaml"
    path.write_text("- controller\n- k_u\n")
    code, err = run_cli(sim("--config", str(path)), capsys)
    assert code == 2 and f"{path}: a config overlay must be a mapping, got list" in err


MOTOR_VALUES = {"motor_gain": 0.5, "range_noise": 0.08, "bearing_noise": 0.1}


def write_calibration(path, case: str) -> None:
    """A motor table (``case`` "a motor table"), or a file that is not a usable one."""
    params = Scenario().flat_params()
    if case == "not Parquet":
        path.write_text("parameter,value\nmotor_gain,0.5\n")
    elif case == "a metrics table":
        df = pd.DataFrame({"run": [0], "step": [0], "t": [0.0], "k": [3], "mc": [0.1], "md": [0.6]})
        df = df.astype({"run": "int32", "step": "int32", "k": "int16"})
        write_table(df, path, "metrics", params=params)
    elif case.startswith("a motor table"):
        values = MOTOR_VALUES if case == "a motor table" else {"motor_gain": 0.5}
        df = pd.DataFrame(
            {"parameter": list(values), "value": list(values.values()), "stderr": 0.0}
        ).assign(n_samples=1)
        write_table(df, path, MOTOR, params=params)


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ("missing", "file does not exist"),
        ("not Parquet", "not a readable Parquet file"),
        ("a metrics table", "is a 'metrics' table, expected 'motor'"),
        ("a motor table without the sigmas", "lacks ['range_noise', 'bearing_noise']"),
    ],
)
def test_wrong_calibration_file_is_named(case, message, capsys, tmp_path):
    """One line, no usage (the arguments are right, the file is not), naming the file."""
    path = tmp_path / "motor.parquet"
    write_calibration(path, case)
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mma", "--n", "4", "--steps", "2", "--calibration", str(path)]
    code, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"flockpipe: error: {path}: "), err
    assert message in lines[0]
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            ["mmc-recorded"],
            "model 'mmc-recorded' takes no motor table; mma, mma-nokin, mmr-gmm, mmr-lattice take",
        ),
        (["mma", "--set", "motor_gain=0.7"], "do not --set motor_gain"),
    ],
)
def test_calibration_where_it_does_not_apply(extra, message, capsys, tmp_path):
    table = tmp_path / "motor.parquet"
    write_calibration(table, "a motor table")
    out = tmp_path / "m.parquet"
    argv = ["simulate", *extra, "--n", "4", "--steps", "2", "--calibration", str(table)]
    code, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 2 and "usage: flockpipe simulate" in err and message in err
    assert not out.exists()
