"""Invalid configs stop Snakemake before any job runs, with a message that names the key.

Each case is the valid small test config with one change. The Snakefile validates the config
against workflow/schemas/config.schema.yaml (types, ranges, enums, unknown keys) and then
flockpipe.configcheck.check_config checks what a schema cannot (k < N, k_start < n_steps, ...).
The cases run through Snakemake's Python API in one process (a fresh interpreter per case would
cost seconds each); two of them also run through the ``snakemake`` command to check its exit code.
"""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import pytest
from smk_helpers import ROOT, make_workdir, run_snakemake, small_config, write_config

DELETE = object()  # marks a key to remove from the config

# name -> (change as a nested dict, text the error must contain)
INVALID = {
    # wrong types
    "seed is a string": ({"seed": "2023a"}, "['seed']"),
    "n_steps is a string": ({"experiment": {"n_steps": "many"}}, "['experiment']['n_steps']"),
    "n_robots holds a float": (
        {"experiment": {"n_robots": [4, 10.5]}},
        "['experiment']['n_robots'][1]",
    ),
    "D is a string": ({"controller": {"D": "0.6"}}, "['controller']['D']"),
    "calibrate is not a boolean": ({"mma": {"calibrate": "yes"}}, "['mma']['calibrate']"),
    "experiment is a number": ({"experiment": 5}, "['experiment']"),
    # out-of-range values
    "seed negative": ({"seed": -1}, "['seed']"),
    "n_steps zero": ({"experiment": {"n_steps": 0}}, "['experiment']['n_steps']"),
    "N = 1": ({"experiment": {"n_robots": [1, 10]}}, "['experiment']['n_robots'][0]"),
    "no flock size": ({"experiment": {"n_robots": []}}, "['experiment']['n_robots']"),
    "repeated flock size": ({"experiment": {"n_robots": [4, 4]}}, "['experiment']['n_robots']"),
    "zero repetitions": (
        {"experiment": {"repetitions": {"mma": 0}}},
        "['experiment']['repetitions']['mma']",
    ),
    "negative sensing range": ({"sensing": {"range": -1.5}}, "['sensing']['range']"),
    "control period above 1 s": (
        {"sensing": {"control_period": 2.0}},
        "['sensing']['control_period']",
    ),
    "loss probability above 1": (
        {"sensing": {"board": {"loss_probability": 1.5}}},
        "['sensing']['board']['loss_probability']",
    ),
    "negative migration gain": ({"controller": {"k_mig": -1.0}}, "['controller']['k_mig']"),
    "gamma0 too short": ({"mmc": {"sysid": {"gamma0": [0.5, 0.5]}}}, "['mmc']['sysid']['gamma0']"),
    "gamma0 above 1": (
        {"mmc": {"sysid": {"gamma0": [0.5, 0.5, 0.5, 1.5]}}},
        "['mmc']['sysid']['gamma0'][3]",
    ),
    # unknown names (trajectory, sub-uM mode, uM-C init) and unknown or missing keys
    "unknown trajectory": (
        {"trajectory": {"kinds": ["static", "circle"]}},
        "['trajectory']['kinds'][1]",
    ),
    "unknown sub-uM mode": ({"submicro": {"modes": ["full", "fast"]}}, "['submicro']['modes'][1]"),
    "unknown uM-C init": ({"mmc": {"init": "random"}}, "['mmc']['init']"),
    "unknown top-level key": ({"robots": 4}, "'robots' was unexpected"),
    "unknown nested key": ({"controller": {"k_p": 1.0}}, "'k_p' was unexpected"),
    "misspelt key": ({"metrics": {"epsilon": 0.15}}, "'epsilon' was unexpected"),
    # cross-key constraints (flockpipe.configcheck)
    "k >= N": ({"metrics": {"k": [4]}}, "metrics.k = 4 needs N > k"),
    "k >= N of uM-C": ({"mmc": {"n_robots": [3, 4, 10]}}, "mmc.n_robots contains N = 3"),
    "sensitivity k >= its N": (
        {"metrics": {"sensitivity": {"k": [3, 10]}}},
        "metrics.sensitivity.k = 10 must be <",
    ),
    "sensitivity N not simulated": (
        {"metrics": {"sensitivity": {"n_robots": 20}}},
        "metrics.sensitivity.n_robots = 20 is not in experiment.n_robots",
    ),
    "k_start >= n_steps": ({"experiment": {"k_start": 200}}, "experiment.k_start = 200 must be <"),
    "period not a multiple of timestep": (
        {"submicro": {"physics_timestep": 0.003}},
        "sensing.control_period = 0.05 must be a multiple",
    ),
    "contact time constant below 2 timesteps": (
        {"submicro": {"contact_timeconst": 0.01}},
        "submicro.contact_timeconst = 0.01 must be >= 2 x submicro.physics_timestep",
    ),
    "z_min above D": ({"controller": {"z_min": 0.8}}, "controller.z_min must not exceed"),
    "ideal range beyond sensing range": ({"controller": {"D": 1.45}}, "controller.D + metrics.eps"),
    # what one stage needs of another's keys (sets, trajectories, sizes)
    "comparison N without uM-C transitions": (
        {"experiment": {"n_robots": [4, 10, 30]}},
        "mmc.n_robots must contain every N of experiment.n_robots, but lacks N = 30",
    ),
    "kinds without static": (
        {"trajectory": {"kinds": ["eight"]}},
        "lacks what the target all needs: 'static' for Figure 9A",
    ),
    "kinds without eight": (
        {"trajectory": {"kinds": ["static"]}},
        "lacks what the target all needs: 'eight' for Figures 2-8, 9B",
    ),
    "sysid N repeated": (
        {"mmc": {"sysid": {"n_robots": [4, 4]}}},
        "mmc.sysid.n_robots lists N = 4 more than once",
    ),
    "sysid evaluation N <= k": (
        {"mmc": {"sysid": {"n_eval": [3]}}},
        "needs N > k, but mmc.sysid.n_eval contains N = 3",
    ),
    "scale N <= k": (
        {"scale": {"n_robots": [3]}},
        "needs N > k, but scale.n_robots contains N = 3",
    ),
    "GMM subsample <= N": (
        {
            "experiment": {"n_robots": [4, 10, 100]},
            "mmc": {"n_robots": [4, 10, 100]},
            "mmr": {"gmm": {"subsample": 100}},
        },
        "mmr.gmm.subsample = 100 must be > N = 100",
    ),
    "open-loop motor hold below one period": (
        {"mma": {"motor_hold": 0.01}},
        "mma.motor_hold = 0.01 must be >= sensing.control_period = 0.05",
    ),
    "uM-C zone R empty": (
        {"mmc": {"R_p": 0.5}},
        "mmc.R_p = 0.5 must be < controller.D - metrics.eps",
    ),
    "uM-C zone A empty": (
        {"controller": {"D": 1.35}},
        "controller.D + metrics.eps = 1.5 must be < sensing.range = 1.5",
    ),
    # the design study (target `design`): checked like the rest, before any job of `all`
    "design parameter unknown": (
        {"design": {"parameters": [{"name": "controller.gain", "values": [1, 2]}]}},
        "['design']['parameters'][0]['name']",
    ),
    "design value of a key out of range": (
        {"design": {"parameters": [{"name": "controller.k_nav", "values": [-0.1, 0.1]}]}},
        "design.parameters[0].values (controller.k_nav) must be a number >= 0, got -0.1",
    ),
}


def apply(config: dict, change: dict) -> dict:
    out = copy.deepcopy(config)
    for key, value in change.items():
        if value is DELETE:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = apply(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def dry_run(
    workdir: Path,
    configfile: Path,
    targets=(),
    allowed_rules=None,
    snakefile: Path = ROOT / "Snakefile",
) -> str:
    """Build the DAG of the workflow as ``snakemake -n`` does; the error text, or '' on success."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import (
        ConfigSettings,
        DAGSettings,
        OutputSettings,
        ResourceSettings,
    )

    try:
        with SnakemakeApi(OutputSettings(quiet={"all"})) as api:
            wf = api.workflow(
                resource_settings=ResourceSettings(cores=1),
                config_settings=ConfigSettings(configfiles=[configfile]),
                snakefile=snakefile,
                workdir=workdir,
            )
            dag = wf.dag(DAGSettings(targets=set(targets), allowed_rules=allowed_rules))
            dag.execute_workflow(executor="dryrun")
    except Exception as exc:  # noqa: BLE001 - the message is what is tested
        return f"{type(exc).__name__}: {exc}"
    return ""


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("config_errors")
    (path / "config").mkdir()
    return path


def test_small_config_is_valid(workdir):
    """The control case: the unchanged small config builds its DAG without error."""
    assert dry_run(workdir, write_config(workdir, small_config(), "valid.yaml")) == ""


@pytest.mark.parametrize("case", list(INVALID))
def test_invalid_config_stops_before_any_job(case, workdir):
    change, expected = INVALID[case]
    path = write_config(workdir, apply(small_config(), change), f"{abs(hash(case))}.yaml")
    message = dry_run(workdir, path)
    assert message, f"{case}: the config was accepted"
    assert expected in message, f"{case}: {expected!r} not in\n{message[:3000]}"
    assert not (workdir / "results").exists() and not (workdir / "logs").exists()


def test_missing_key_stops_before_any_job(tmp_path):
    """A key deleted from config/config.yaml itself (--configfile can only add or replace). The
    copy of the workflow runs its own src/, so Snakemake runs in a fresh process."""
    config = apply(small_config(), {"controller": {"k_u": DELETE}})
    work = make_workdir(tmp_path, config)
    write_config(work, config, "config.yaml")
    proc = run_snakemake(work, "-n", check=False, timeout=120)
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "'k_u' is a required property" in output and "['controller']" in output
    assert not (work / "results").exists()


def test_missing_calibration_file_stops_before_any_job(workdir):
    """uM-A with mma.calibrate = true needs results/calibration/motor.parquet; when the rule that
    makes it may not run, Snakemake names the missing file before running anything."""
    path = write_config(workdir, small_config({"mma": {"calibrate": True}}), "calibrate.yaml")
    message = dry_run(
        workdir,
        path,
        targets=["results/sim/mma/static/N4.metrics.parquet"],
        allowed_rules={"simulate_mma"},
    )
    assert "MissingInputException" in message and "results/calibration/motor.parquet" in message


@pytest.mark.parametrize(
    "target",
    ["results/sim/mmx/static/N4.metrics.parquet", "results/sim/mma/circle/N4.metrics.parquet"],
)
def test_unknown_model_or_trajectory_target(workdir, target):
    message = dry_run(workdir, write_config(workdir, small_config(), "valid.yaml"), [target])
    assert "MissingRuleException" in message and target in message


@pytest.mark.parametrize("case", ["n_steps is a string", "k >= N"])
def test_snakemake_command_exits_nonzero(case, tmp_path):
    """The same through the command line: non-zero exit, the key named, no job started."""
    (tmp_path / "config").mkdir()
    change, expected = INVALID[case]
    write_config(tmp_path, apply(small_config(), change), "bad.yaml")
    proc = run_snakemake(
        tmp_path,
        "-s",
        str(ROOT / "Snakefile"),
        "-j1",
        configfile="config/bad.yaml",
        check=False,
        timeout=120,
    )
    assert proc.returncode != 0
    assert expected in proc.stdout + proc.stderr
    assert "Job stats" not in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


def test_dry_run_of_all_refuses_n_without_transitions(tmp_path):
    """The case the rule is for, as a user runs it: `snakemake -n all --directory` with an
    overlay on config/test.yaml that compares N = 30 while uM-C records transitions at the
    paper's N only.
    Without the rule the dry run passes and about ten jobs run before simulate_mmc fails."""
    overlay = {
        "experiment": {"n_robots": [30]},
        "metrics": {"sensitivity": {"n_robots": 30}},
        "mmc": {"n_robots": [4, 8, 10, 20, 40, 100]},
    }
    (tmp_path / "config").mkdir()
    path = write_config(tmp_path, overlay, "n30.yaml")
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "all", "--nocolor", "--directory", str(tmp_path)]
        + ["-s", str(ROOT / "Snakefile"), "--configfile", str(ROOT / "config" / "test.yaml")]
        + [str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "mmc.n_robots must contain every N of experiment.n_robots, but lacks N = 30" in output
    assert "Job stats" not in output and "Building DAG" not in output
    assert not (tmp_path / "results").exists()
