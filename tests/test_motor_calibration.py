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
    from flockpipe.io import read_table, traj_array, write_table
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


# --- hand-computed fits: refusals, standard errors, the open-loop protocol ---------------------


def _hand_log(gains=(0.6, 0.7, 1.1), sensor_n=30.0, motor_cc=1.0):
    """One log row per run at step 0 with motor_cc = 1 and motor_cd = the run's gain (so each
    run's closed-loop gain is exactly that number), plus a step -1 row that a k_start of 0
    must drop; range and bearing errors squared sum to 0.04 and 0.09 per reading."""
    rows = [
        {
            "run": r,
            "step": 0,
            "motor_n": 8.0,
            "motor_c": 2.0,
            "motor_d": 2.0 * g,
            "motor_cd": g * motor_cc,
            "motor_cc": motor_cc,
            "sensor_n": sensor_n,
            "range_e2": 0.04 * sensor_n,
            "bearing_e2": 0.09 * sensor_n,
        }
        for r, g in enumerate(gains)
    ]
    early = dict(rows[0], step=-1, motor_cd=50.0, motor_n=1000.0)
    return pd.DataFrame([early, *rows])


def test_fit_hand_computed_values_errors_and_table_layout():
    """Run gains 0.6, 0.7, 1.1: pooled gain 2.4 / 3 = 0.8; the standard error is the spread of
    the per-run gains over sqrt(runs), sqrt(0.14 / 2) / sqrt(3); the default k_start = 0 keeps
    step 0 and drops step -1; the table lists REPORTED in order, with int64 sample counts."""
    table = fit_motor_calibration(_hand_log())
    assert list(table.columns) == ["parameter", "value", "stderr", "n_samples"]
    assert list(table["parameter"]) == [
        "motor_gain",
        "range_noise",
        "bearing_noise",
        "motor_gain_closed_loop",
        "distance_ratio",
    ]
    fit = table.set_index("parameter")
    assert fit.loc["motor_gain", "value"] == pytest.approx(0.8)
    assert fit.loc["motor_gain_closed_loop", "value"] == pytest.approx(0.8)
    assert fit.loc["distance_ratio", "value"] == pytest.approx(0.8)
    assert fit.loc["range_noise", "value"] == pytest.approx(0.2)
    assert fit.loc["bearing_noise", "value"] == pytest.approx(0.3)
    assert fit.loc["motor_gain", "stderr"] == pytest.approx(np.sqrt(0.14 / 2) / np.sqrt(3))
    assert fit.loc["range_noise", "stderr"] == pytest.approx(0.0, abs=1e-15)
    assert table["n_samples"].dtype == np.int64
    assert list(table["n_samples"]) == [24, 90, 90, 24, 24]


def test_fit_with_two_runs_has_a_standard_error_and_one_run_has_none():
    """Two runs (gains 0.6, 1.0) are enough for a spread, |0.6 - 1.0| / sqrt(2) / sqrt(2) = 0.2;
    a single run has no spread to report (NaN), not 0."""
    two = fit_motor_calibration(_hand_log(gains=(0.6, 1.0))).set_index("parameter")
    assert two.loc["motor_gain", "stderr"] == pytest.approx(0.2)
    one = fit_motor_calibration(_hand_log(gains=(0.6,)))
    assert one["stderr"].isna().all()
    assert one.set_index("parameter").loc["motor_gain", "value"] == pytest.approx(0.6)


def test_open_loop_gain_replaces_only_the_applied_motor_gain():
    """Protocol open_loop: (gain, stderr, samples) of the dedicated experiment become the
    motor_gain row; the closed-loop slope stays reported as motor_gain_closed_loop."""
    fit = fit_motor_calibration(_hand_log(), open_loop=(0.95, 0.01, 123)).set_index("parameter")
    assert fit.loc["motor_gain"].tolist() == [0.95, 0.01, 123]
    assert fit.loc["motor_gain_closed_loop", "value"] == pytest.approx(0.8)
    assert fit.loc["motor_gain_closed_loop", "n_samples"] == 24


@pytest.mark.parametrize(
    ("changes", "k_start"),
    [
        ({}, 1),  # no rows at steps >= 1
        ({"motor_cc": 0.0}, 0),  # readings, but no commanded motion
        ({"sensor_n": 0.0}, 0),  # motion, but no sensor readings
    ],
    ids=["no rows", "no motion", "no readings"],
)
def test_fit_refuses_a_log_without_motion_or_readings(changes, k_start):
    """Each of the three conditions alone refuses the log, with the step it started from."""
    log = _hand_log().assign(**changes)
    with pytest.raises(
        ValueError, match=f"^no sub-uM log rows with motion and readings at steps >= {k_start}$"
    ):
        fit_motor_calibration(log, k_start=k_start)


def test_fit_accepts_a_single_reading():
    """The refusal is for no readings at all: one reading in total (sensor_n sums to 1) fits."""
    log = _hand_log(gains=(0.6,), sensor_n=1.0)
    fit = fit_motor_calibration(log).set_index("parameter")
    assert fit.loc["range_noise", "n_samples"] == 1
    assert fit.loc["range_noise", "value"] == pytest.approx(0.2)


@pytest.mark.parametrize(
    ("levels", "hold"),
    [(0, 2.0), (3, 0.04)],
    ids=["no levels", "hold shorter than a period"],
)
def test_step_commands_refuses_an_empty_experiment(levels, hold):
    """No levels, or a hold shorter than one control period (0.05 s), is refused by name."""
    from flockpipe.calibration.motor import step_commands

    msg = f"need levels >= 1 and hold >= the control period, got {levels}, {hold}"
    with pytest.raises(ValueError, match=f"^{msg}$"):
        step_commands(0.8, levels, hold, 0.05, seed=1)


def test_step_commands_boundaries_and_seed():
    """One level held exactly one period is the smallest experiment (one straight command);
    the levels are seeded (same seed, same commands; another seed, others) and span both
    signs of [-v_max, v_max]."""
    from flockpipe.calibration.motor import step_commands

    one = step_commands(0.8, 1, 0.05, 0.05, seed=1)
    assert one.shape == (1, 2) and one[0, 0] == one[0, 1]
    many = step_commands(0.8, 40, 0.1, 0.05, seed=3)
    assert many.shape == (80, 2)
    np.testing.assert_array_equal(many, step_commands(0.8, 40, 0.1, 0.05, seed=3))
    assert not np.array_equal(many, step_commands(0.8, 40, 0.1, 0.05, seed=4))
    assert many.min() < -0.4 and many.max() > 0.4 and np.abs(many).max() <= 0.8


def _straight_run(levels):
    """Commands and poses of a robot driving straight along x: ``levels`` lists (v, periods,
    realised gain); each period it moves gain * v * dt (dt = 0.05), both wheels alike."""
    dt = 0.05
    commands = np.array([(v, v) for v, periods, _ in levels for _ in range(periods)])
    steps = [g * v * dt for v, periods, g in levels for _ in range(periods)]
    x = np.r_[0.0, np.cumsum(steps)]
    poses = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    return commands, poses, dt


@pytest.mark.filterwarnings("error")
def test_open_loop_gain_hand_computed():
    """Levels 0.1 m/s at gain 0.5 (2 periods), standing still (1 period), -0.2 m/s at gain 0.8
    (2 periods): the slope is (0.5 * 0.005^2 + 0.8 * 0.01^2) / (0.005^2 + 0.01^2) = 0.74; the
    standing level has no commanded travel and is left out of the per-level gains 0.5, 0.8,
    whose standard error is |0.8 - 0.5| / 2 = 0.15; samples count both wheels of every period.
    Straight driving (no turn) raises no warning (the arc factor's division by sin is guarded)."""
    from flockpipe.calibration.motor import fit_open_loop_gain

    commands, poses, dt = _straight_run([(0.1, 2, 0.5), (0.0, 1, 1.0), (-0.2, 2, 0.8)])
    gain, stderr, n = fit_open_loop_gain(commands, poses, 0.1, dt)
    assert gain == pytest.approx(0.74)
    assert stderr == pytest.approx(0.15)
    assert n == 10


@pytest.mark.filterwarnings("error")
def test_open_loop_gain_of_one_level_has_no_standard_error():
    """A single command level gives its gain but no spread (NaN), without a warning."""
    from flockpipe.calibration.motor import fit_open_loop_gain

    commands, poses, dt = _straight_run([(0.3, 4, 0.9)])
    gain, stderr, n = fit_open_loop_gain(commands, poses, 0.1, dt)
    assert gain == pytest.approx(0.9) and np.isnan(stderr) and n == 8


def test_calibration_effect_columns_and_an_exact_tie():
    """The table's columns, in order; calibrated uM-A exactly as far from sub-uM as the
    uncalibrated one (errors +0.25 and -0.25, binary fractions) is not closer."""
    from flockpipe.calibration.effect import calibration_effect

    def binary(level_mc, level_md):
        """Two runs whose eq. 5 means are level and level + 0.5 (exact in binary)."""
        table = _metrics(level_mc, level_md, runs=2)
        offset = table["run"] * 0.5
        return table.assign(mc=level_mc + offset, md=level_md + offset)

    key = ("static", 4)
    runs = {
        "submicro": {key: binary(0.5, 0.5)},
        "calibrated": {key: binary(0.75, 0.5)},
        "uncalibrated": {key: binary(0.25, 1.0)},
    }
    table = calibration_effect(runs, k_start=0, k=3)
    assert list(table.columns) == [
        "traj",
        "n",
        "k",
        "metric",
        "submicro_mean",
        "submicro_std",
        "calibrated_mean",
        "calibrated_std",
        "uncalibrated_mean",
        "uncalibrated_std",
        "calibrated_error",
        "uncalibrated_error",
        "calibrated_closer",
    ]
    assert table[["traj", "n", "k", "metric"]].values.tolist() == [
        ["static", 4, 3, "mc"],
        ["static", 4, 3, "md"],
    ]
    mc = table.set_index("metric").loc["mc"]
    assert (mc["calibrated_error"], mc["uncalibrated_error"]) == (0.25, -0.25)
    assert not mc["calibrated_closer"]
    assert table.set_index("metric").loc["md", "calibrated_closer"]
