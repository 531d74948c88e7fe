"""What ``flockpipe`` does with good arguments: inspect, --version and --help, config overlays,
the calibrated uM-A and the progress bar of simulate."""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest
import yaml

import flockpipe
from flockpipe import cli
from flockpipe.calibration.motor import KIND as MOTOR
from flockpipe.cli import main
from flockpipe.configcheck import merge_config
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.scenario import Scenario


def run_cli(argv: list[str], capsys) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``flockpipe argv`` run in-process."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def metrics_artifact(path, n_steps: int, **meta) -> None:
    """A metrics table of 2 runs, k = 3, steps 0 .. n_steps with M_c = step, M_d = 2 step:
    the eq. 5 mean from step k0 is (k0 + n_steps) / 2 for M_c, twice that for M_d."""
    steps = np.arange(n_steps + 1)
    df = pd.DataFrame(
        {
            "run": np.repeat([0, 1], steps.size).astype(np.int32),
            "step": np.tile(steps, 2).astype(np.int32),
            "t": np.tile(steps * 0.05, 2),
            "k": np.full(2 * steps.size, 3, np.int16),
            "mc": np.tile(steps, 2).astype(float),
            "md": np.tile(2.0 * steps, 2),
        }
    )
    write_table(df, path, "metrics", model="mma", **meta)


def summary_row(out: str) -> dict[str, float]:
    """The k = 3 row of the eq. 5 summary that ``flockpipe inspect`` prints last."""
    lines = out.splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("eq. 5 means"))
    header, row = lines[at + 1].split(), lines[at + 2].split()
    return dict(zip(header, map(float, row), strict=True))


# --- inspect --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "meta",
    [{"k_start": 100}, {"params": {"k_start": 100}}],
    ids=["top level, as simulate writes it", "under params, as a model records it"],
)
def test_inspect_averages_from_the_stored_k_start_of_a_short_run(meta, capsys, tmp_path):
    """A 300-step run (shorter than the default k_start of 400) that stores k_start = 100:
    the means are over steps 100 .. 300, not over every step."""
    path = tmp_path / "short.parquet"
    metrics_artifact(path, 300, **meta)
    code, out, err = run_cli(["inspect", str(path)], capsys)
    assert code == 0, err
    assert "eq. 5 means over steps >= 100 (the stored k_start;" in out
    row = summary_row(out)
    assert row["mc_mean"] == 200 and row["md_mean"] == 400 and row["n_runs"] == 2


def test_inspect_honours_a_stored_k_start_of_a_long_run(capsys, tmp_path):
    path = tmp_path / "long.parquet"
    metrics_artifact(path, 1000, k_start=600)
    code, out, _ = run_cli(["inspect", str(path)], capsys)
    assert code == 0 and summary_row(out)["mc_mean"] == 800


@pytest.mark.parametrize(("n_steps", "first"), [(300, 0), (1000, 400)])
def test_inspect_without_a_stored_k_start(n_steps, first, capsys, tmp_path):
    """No k_start stored: the default 400 when the run is longer, else every step."""
    path = tmp_path / "foreign.parquet"
    metrics_artifact(path, n_steps)
    code, out, _ = run_cli(["inspect", str(path)], capsys)
    assert code == 0 and f"eq. 5 means over steps >= {first} (no k_start stored" in out
    assert summary_row(out)["mc_mean"] == (first + n_steps) / 2


def test_inspect_says_when_the_stored_k_start_leaves_no_step(capsys, tmp_path):
    path = tmp_path / "cut.parquet"
    metrics_artifact(path, 50, k_start=100)
    code, out, _ = run_cli(["inspect", str(path)], capsys)
    assert code == 0
    assert "eq. 5 means: none, the stored k_start (100) is past the last step 50" in out


def motor_table(path, gain: float, range_noise: float = 0.08, bearing_noise: float = 0.1):
    """A ``motor`` calibration table with the given values, recorded at the default scenario."""
    df = pd.DataFrame(
        {
            "parameter": ["motor_gain", "range_noise", "bearing_noise"],
            "value": [gain, range_noise, bearing_noise],
            "stderr": [0.001234567, 0.0, 0.0],
            "n_samples": [1000, 1000, 1000],
        }
    )
    write_table(df, path, MOTOR, params=Scenario().flat_params())
    return path


def test_inspect_prints_the_values_of_a_small_table(capsys, tmp_path):
    path = motor_table(tmp_path / "motor.parquet", gain=0.987654321)
    code, out, _ = run_cli(["inspect", str(path)], capsys)
    assert code == 0
    values = out.split("values:\n", 1)[1].splitlines()
    assert values[0].split() == ["parameter", "value", "stderr", "n_samples"]
    assert values[1].split() == ["motor_gain", "0.9877", "0.001235", "1000"]
    assert [v.split()[0] for v in values[1:]] == ["motor_gain", "range_noise", "bearing_noise"]


def test_inspect_prints_the_first_rows_of_a_large_table(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(cli, "INSPECT_HEAD_ROWS", 2)
    path = motor_table(tmp_path / "motor.parquet", gain=0.5)
    code, out, _ = run_cli(["inspect", "--max-rows", "2", str(path)], capsys)
    assert code == 0
    head = out.split("values: the first 2 of 3 rows (--max-rows 3 prints all):\n", 1)[1]
    assert [line.split()[0] for line in head.splitlines()] == [
        "parameter",
        "motor_gain",
        "range_noise",
    ]


# --- --version, --help ----------------------------------------------------------------------


def test_version_prints_the_package_version(capsys):
    code, out, _ = run_cli(["--version"], capsys)
    assert code == 0 and out.strip() == flockpipe.__version__


@pytest.mark.parametrize(
    ("command", "shown"),
    [
        ("simulate", ["(default: eight)", "(default: 2023)", "(default: 1)", "experiment.n_steps"]),
        ("bench", ["(default: 3)", "(default: 2023)"]),
        ("inspect", ["(default: 40)"]),
    ],
)
def test_help_shows_the_defaults(command, shown, capsys):
    code, out, _ = run_cli([command, "--help"], capsys)
    assert code == 0 and "(default:" in out
    flat = " ".join(out.split())  # argparse wraps the help lines
    for text in shown:
        assert text in flat, f"{text!r} not in {command} --help"
    assert "(default: None)" not in flat


# --- --config overlays ----------------------------------------------------------------------


def changed_params(path) -> dict[str, tuple]:
    """The recorded params of a 2-step artifact that differ from the default scenario's."""
    own = read_metadata(path)["params"]
    base = Scenario().with_(n_steps=2).flat_params()
    return {k: (base[k], v) for k, v in own.items() if base[k] != v}


@pytest.mark.parametrize(
    ("overlay", "changed"),
    [
        ({"controller": {"k_u": 0.4}}, {"controller.k_u": (0.6, 0.4)}),
        # two levels down: the other keys of sensing.board stay the paper's
        (
            {"sensing": {"board": {"range_noise": 0.05}}},
            {"sensing.board_range_noise": (0.08, 0.05)},
        ),
        ({}, {}),
    ],
    ids=["one key", "nested key", "empty"],
)
def test_config_overlay_changes_exactly_the_overlaid_key(overlay, changed, capsys, tmp_path):
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay))
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mma", "--n", "4", "--steps", "2", "--config", str(path)]
    code, _, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 0, err
    assert changed_params(out) == changed


def test_merge_config_merges_mappings_and_replaces_the_rest():
    base = {"a": {"b": 1, "c": [1, 2]}, "d": 2}
    over = {"a": {"c": [3]}, "e": 5}
    merged = merge_config(base, over)
    assert merged == {"a": {"b": 1, "c": [3]}, "d": 2, "e": 5}
    assert base == {"a": {"b": 1, "c": [1, 2]}, "d": 2}
    merged["a"]["c"].append(4)  # no list is shared with the arguments
    assert over == {"a": {"c": [3]}, "e": 5}


# --- calibrated uM-A ------------------------------------------------------------------------


def first_step_displacement(traj_path) -> np.ndarray:
    """Distance each robot of run 0 moved between steps 0 and 1 [m], shape (N,)."""
    t = read_table(traj_path, "traj").sort_values(["step", "robot"])
    p0 = t[t["step"] == 0][["x", "y"]].to_numpy(float)
    p1 = t[t["step"] == 1][["x", "y"]].to_numpy(float)
    return np.hypot(*(p1 - p0).T)


def test_mma_with_a_half_gain_table_moves_at_half_the_speed(capsys, tmp_path):
    """A motor table of gain 0.5 (and the nominal sigmas, so the same readings and commands):
    each robot covers half the uncalibrated distance in the first step. The arc of a wheeled
    robot is a little longer than half its chord at half the turn: within 3 %."""
    table = motor_table(tmp_path / "motor.parquet", gain=0.5)
    runs = {}
    for name, extra in (("cal", ["--calibration", str(table)]), ("uncal", [])):
        argv = ["simulate", "mma", "--n", "6", "--steps", "1", "--traj", "static", *extra]
        out, traj = tmp_path / f"{name}.parquet", tmp_path / f"{name}.traj.parquet"
        code, _, err = run_cli([*argv, "--out", str(out), "--traj-out", str(traj)], capsys)
        assert code == 0, err
        runs[name] = (read_metadata(out), first_step_displacement(traj), err)
    (meta_cal, d_cal, err_cal), (meta_un, d_un, err_un) = runs["cal"], runs["uncal"]
    assert (d_un > 1e-3).all()
    np.testing.assert_allclose(d_cal / d_un, 0.5, rtol=0.03)
    assert meta_cal["motor_gain"] == 0.5 and meta_cal["motor_calibration"] == str(table)
    assert meta_un["motor_gain"] == 1.0 and meta_un["motor_calibration"] is None
    assert "uncalibrated" not in err_cal
    assert "flockpipe simulate: note: mma is uncalibrated (motor_gain = 1," in err_un


def test_calibration_sets_the_sensor_sigmas_too(capsys, tmp_path):
    table = motor_table(tmp_path / "motor.parquet", gain=0.9, range_noise=0.05, bearing_noise=0.2)
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mma-nokin", "--n", "4", "--steps", "2", "--calibration", str(table)]
    code, _, err = run_cli([*argv, "--out", str(out)], capsys)
    assert code == 0, err
    assert changed_params(out) == {
        "motor_gain": (1.0, 0.9),
        "sensing.range_noise": (0.08, 0.05),
        "sensing.bearing_noise": (0.1, 0.2),
    }


def test_other_models_say_nothing_of_calibration(capsys, tmp_path):
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mmc-recorded", "--n", "10", "--steps", "5"]
    code, _, err = run_cli([*argv, "--option", "p=[0.2,0.1,0.05,0.03]", "--out", str(out)], capsys)
    assert code == 0, err
    assert "calibrat" not in err and "motor_calibration" not in read_metadata(out)


# --- progress -------------------------------------------------------------------------------

SUBMICRO = ["simulate", "submicro", "--n", "4", "--runs", "2", "--steps", "5", "--seed", "3"]


def simulate_submicro(tmp_path, name: str, capsys, *extra: str):
    """Metrics and trajectories of 2 tiny sub-uM runs, and stderr."""
    out, traj = tmp_path / f"{name}.parquet", tmp_path / f"{name}.traj.parquet"
    argv = [*SUBMICRO, *extra, "--out", str(out), "--traj-out", str(traj)]
    code, _, err = run_cli(argv, capsys)
    assert code == 0, err
    return read_table(out, "metrics"), read_table(traj, "traj"), err


def test_progress_changes_no_number(capsys, tmp_path, monkeypatch):
    """The bar is drawn (no delay here) and the runs are those of a call without it."""
    monkeypatch.setattr(cli, "PROGRESS_DELAY_S", 0.0)
    m_on, t_on, err_on = simulate_submicro(tmp_path, "on", capsys, "--progress")
    m_off, t_off, err_off = simulate_submicro(tmp_path, "off", capsys, "--no-progress")
    assert "submicro N=4" in err_on and "2/2" in err_on
    assert "2/2" not in err_off
    pd.testing.assert_frame_equal(m_on, m_off)
    pd.testing.assert_frame_equal(t_on, t_off)


def test_progress_only_on_a_terminal(capsys, tmp_path, monkeypatch):
    """Without --progress / --no-progress the bar is drawn when stderr is a terminal."""
    monkeypatch.setattr(cli, "PROGRESS_DELAY_S", 0.0)
    assert not sys.stderr.isatty()  # capsys's stream
    *_, quiet = simulate_submicro(tmp_path, "pipe", capsys)
    assert "submicro N=4" not in quiet and "2/2" not in quiet
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    *_, shown = simulate_submicro(tmp_path, "tty", capsys)
    assert "submicro N=4" in shown and "2/2" in shown


def test_no_progress_before_the_delay(capsys, tmp_path, monkeypatch):
    """A call shorter than PROGRESS_DELAY_S prints no bar even when asked for one."""
    monkeypatch.setattr(cli, "PROGRESS_DELAY_S", 60.0)
    *_, err = simulate_submicro(tmp_path, "short", capsys, "--progress")
    assert "submicro N=4" not in err


@pytest.mark.parametrize("command", ["simulate", "bench"])
def test_a_transitions_table_reaches_the_chains_as_numbers(command, capsys, tmp_path):
    """``--option transitions=PATH``: the table is checked and read into p, for ``simulate``
    (which names its output) and ``bench`` (which has none)."""
    from test_meanfield import transitions_file

    path = transitions_file(tmp_path / "t.parquet", 0.2)
    recorded = read_table(path, "transitions")  # recorded at the default scenario
    write_table(recorded, path, "transitions", params=Scenario().flat_params())
    out = tmp_path / "m.parquet"
    argv = [command, "mmc-recorded", "--n", "10", "--steps", "20"]
    argv += ["--option", f"transitions={path}"]
    argv += ["--out", str(out)] if command == "simulate" else ["--repeat", "1"]
    assert main(argv) == 0
    if command == "simulate":
        assert read_metadata(out)["p"] == [0.2, 0.1, 0.05, 0.03]
    else:
        assert "speed" in capsys.readouterr().out


@pytest.mark.parametrize("period", [0.05, 0.1])
def test_bench_speedup_is_simulated_over_wall_time(period, capsys, monkeypatch):
    """``flockpipe bench`` prints steps * T / wall (:func:`flockpipe.analysis.speedups.speedup`)
    at the control period it runs: 20 steps of 0.1 s in a best run of 0.25 s are 8 times real time
    (a speed-up that assumed T = 0.05 s would print 4)."""
    from flockpipe.analysis import speedups

    timing = speedups.Timing(0.0, (0.5, 0.25), (0.5, 0.25))
    monkeypatch.setattr(speedups, "time_one_run", lambda *args, **kwargs: timing)
    argv = ["bench", "mma", "--n", "4", "--steps", "20", "--set", f"control_period={period}"]
    code, out, err = run_cli(argv, capsys)
    assert code == 0, err
    assert out.splitlines()[-1] == f"speedup: {20 * period / 0.25:.1f}"
