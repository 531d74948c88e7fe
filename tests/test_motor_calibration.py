"""uM-A calibration from sub-uM logs (Section 3.2): motor coefficient and sensor sigmas."""

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.motor import KIND, apply_motor_calibration, fit_motor_calibration
from flockpipe.io import read_table, write_table
from flockpipe.models import submicro


def _synthetic_log(gain, sig_r, sig_b, runs=3, steps=50):
    rng = np.random.default_rng(0)
    rows = []
    for run in range(runs):
        for step in range(steps):
            c = rng.uniform(-0.02, 0.04, size=8)
            d = gain * c
            er = rng.normal(0, sig_r, size=30)
            eb = rng.normal(0, sig_b, size=30)
            rows.append(
                {
                    "run": run,
                    "step": step,
                    "motor_n": 8.0,
                    "motor_c": c.sum(),
                    "motor_d": d.sum(),
                    "motor_cd": (c * d).sum(),
                    "motor_cc": (c * c).sum(),
                    "motor_dd": (d * d).sum(),
                    "sensor_n": 30.0,
                    "range_e": er.sum(),
                    "range_e2": (er**2).sum(),
                    "bearing_e": eb.sum(),
                    "bearing_e2": (eb**2).sum(),
                }
            )
    return pd.DataFrame(rows)


def test_fit_recovers_known_gain_and_sigmas(tmp_path):
    log = _synthetic_log(0.7, 0.08, 0.1)
    table = fit_motor_calibration(log, k_start=10)
    fit = dict(zip(table.parameter, table.value, strict=True))
    assert fit["motor_gain"] == pytest.approx(0.7, rel=1e-12)
    assert fit["range_noise"] == pytest.approx(0.08, rel=0.05)
    assert fit["bearing_noise"] == pytest.approx(0.1, rel=0.05)
    assert (table.n_samples == [3 * 40 * 8, 3 * 40 * 30, 3 * 40 * 30, 3 * 40 * 8, 3 * 40 * 8]).all()
    assert fit["distance_ratio"] == pytest.approx(0.7, rel=1e-12)
    assert table.stderr.iloc[0] == pytest.approx(0.0, abs=1e-12) and table.stderr.iloc[1] > 0
    write_table(table, tmp_path / "motor.parquet", KIND)
    back = read_table(tmp_path / "motor.parquet", KIND)
    pd.testing.assert_frame_equal(back, table)


def test_fit_refuses_an_empty_log():
    with pytest.raises(ValueError, match="no sub-uM log rows"):
        fit_motor_calibration(_synthetic_log(1.0, 0.1, 0.1, steps=5), k_start=10)


def test_apply_sets_gain_and_aggregated_sigmas(scenario):
    table = pd.DataFrame(
        {
            "parameter": ["motor_gain", "range_noise", "bearing_noise"],
            "value": [0.9, 0.07, 0.12],
            "stderr": [0.0] * 3,
            "n_samples": [1] * 3,
        }
    )
    scen = apply_motor_calibration(scenario, table)
    assert scen.motor_gain == 0.9
    assert scen.sensing.range_noise == 0.07 and scen.sensing.bearing_noise == 0.12
    assert scen.sensing.board_range_noise == scenario.sensing.board_range_noise
    with pytest.raises(ValueError, match="lacks"):
        apply_motor_calibration(scenario, table.iloc[:2])


@pytest.mark.parametrize("mode", ["full", "kin"])
def test_calibration_from_a_submicro_run(scenario, mode):
    res = submicro.simulate(scenario.with_(n_steps=300), 6, 2, seed=1, mode=mode, record_traj=False)
    table = fit_motor_calibration(res.log, k_start=100)
    fit = dict(zip(table.parameter, table.value, strict=True))
    assert 0.0 < fit["motor_gain"] <= 1.2
    # the board's effective error: its noise, plus the staleness of held readings (small)
    board = scenario.sensing
    assert fit["range_noise"] == pytest.approx(board.board_range_noise, rel=0.3)
    assert fit["bearing_noise"] == pytest.approx(board.board_bearing_noise, rel=0.3)
    assert fit["range_noise"] >= 0.95 * board.board_range_noise


@pytest.mark.workflow
def test_a_motor_table_of_gain_one_half_halves_the_speed_of_uma(tmp_path):
    """A hand-made motor.parquet through the real simulate_mma job: with gain 0.5 every robot's
    first step is half as long as with gain 1 (same start poses, same sensor readings, so the
    same commands; the arc's chord shortens by a hair less than the arc)."""
    from smk_helpers import make_workdir, run_snakemake, small_config

    from flockpipe.calibration.motor import PARAMETERS
    from flockpipe.io import read_table, write_table
    from flockpipe.models.base import traj_array
    from flockpipe.scenario import Scenario, scenario_config

    config = small_config({"mma": {"calibrate": True}})
    params = Scenario.from_config(scenario_config(config)).flat_params()
    traj = "results/sim/mma/eight/N10.traj.parquet"
    first_step = {}
    for gain in (1.0, 0.5):
        work = make_workdir(tmp_path / f"gain{gain}", config)
        table = pd.DataFrame(
            {"parameter": list(PARAMETERS), "value": [gain, 0.08, 0.1], "stderr": 0.0,
             "n_samples": 1}
        )  # fmt: skip
        write_table(table, work / "results/calibration/motor.parquet", "motor", params=params)
        run_snakemake(work, "-j1", "--allowed-rules", "simulate_mma", "--", traj)
        poses = traj_array(read_table(work / traj, "traj"))
        first_step[gain] = np.hypot(*np.moveaxis(poses[:, 1, :, :2] - poses[:, 0, :, :2], -1, 0))
    moving = first_step[1.0] > 0.005  # robots that mostly turn on their first step are left out
    assert moving.sum() >= 20
    np.testing.assert_allclose(first_step[0.5][moving] / first_step[1.0][moving], 0.5, rtol=0.02)


def test_open_loop_experiment_gain(scenario):
    """Open-loop protocol: steady motion passes the command (gain ~1), ramps lower it."""
    from flockpipe.calibration.motor import fit_open_loop_gain, step_commands

    dt = scenario.dt
    cmd = step_commands(0.81, 6, 2.0, dt, seed=1)
    assert cmd.shape == (6 * 40, 2)
    assert np.all(cmd[:40:, 0] == cmd[:40, 1])  # the first level drives straight
    assert np.all(np.abs(cmd) <= 0.81)
    # an ideal chain (poses integrated from the commands themselves) has gain exactly 1
    from flockpipe.kinematics import diff_drive_step

    poses = [(0.0, 0.0, 0.0)]
    for vl, vr in cmd:
        poses.append(diff_drive_step(*poses[-1], vl, vr, scenario.robot.axle_length, dt))
    gain, _, n = fit_open_loop_gain(cmd, np.array(poses), scenario.robot.axle_length, dt)
    assert gain == pytest.approx(1.0, abs=1e-9) and n == cmd.size
    # the sub-uM motors (acceleration-limited ramps) pass less, more so for short holds
    short = step_commands(0.81, 20, 0.5, dt, seed=2)
    long = step_commands(0.81, 20, 2.0, dt, seed=2)
    g_short = fit_open_loop_gain(
        short, submicro.open_loop(scenario, short, mode="kin"), scenario.robot.axle_length, dt
    )[0]
    g_long = fit_open_loop_gain(
        long, submicro.open_loop(scenario, long, mode="kin"), scenario.robot.axle_length, dt
    )[0]
    assert 0.0 < g_short < g_long < 1.0


def _metrics(level_mc, level_md, runs=4, steps=10):
    """Metrics of ``runs`` runs whose eq. 5 means are level + run / 100 (k = 3)."""
    rows = [
        {"run": r, "step": s, "k": 3, "mc": level_mc + r / 100, "md": level_md + r / 100}
        for r in range(runs)
        for s in range(steps)
    ]
    return pd.DataFrame(rows)


def test_calibration_effect_hand_computed():
    from flockpipe.calibration.effect import calibration_effect

    key = ("eight", 10)
    runs = {
        "submicro": {key: _metrics(-0.10, 0.80)},
        "calibrated": {key: _metrics(-0.08, 0.85)},
        "uncalibrated": {key: _metrics(-0.13, 0.82)},
    }
    table = calibration_effect(runs, k_start=0, k=3).set_index("metric")
    # means are level + 0.015 (runs 0..3), std over runs that of 0, .01, .02, .03
    assert table.loc["mc", "submicro_mean"] == pytest.approx(-0.085)
    assert table.loc["md", "calibrated_std"] == pytest.approx(np.std([0, 0.01, 0.02, 0.03], ddof=1))
    assert table.loc["mc", "calibrated_error"] == pytest.approx(0.02)
    assert table.loc["mc", "uncalibrated_error"] == pytest.approx(-0.03)
    assert table.loc["md", "uncalibrated_error"] == pytest.approx(0.02)
    assert bool(table.loc["mc", "calibrated_closer"]) and not table.loc["md", "calibrated_closer"]
