"""flockpipe.configcheck on config dicts: the schema helpers and the cross-key rules (issue 7).

In-process and fast. tests/test_config_errors.py runs the same rules through Snakemake, to show
that they stop it before any job runs.
"""

from __future__ import annotations

import math

import pytest
from smk_helpers import ROOT, load_yaml, merge

from flockpipe.configcheck import (
    RULES,
    ConfigError,
    check_changed,
    check_config,
    check_value,
    describe,
    schema_of,
    validate_config,
)

PAPER = load_yaml(ROOT / "config" / "config.yaml")
TEST = merge(PAPER, load_yaml(ROOT / "config" / "test.yaml"))


@pytest.mark.parametrize("config", [PAPER, TEST], ids=["paper", "paper+test.yaml"])
def test_shipped_configs_pass(config):
    validate_config(config)
    check_config(config)


def test_scale_section_is_optional():
    """The schema does not require `scale`; its rule is skipped when the section is absent."""
    check_config({k: v for k, v in PAPER.items() if k != "scale"})


def test_missing_required_key_is_named():
    config = merge(PAPER, {"experiment": {}})
    del config["experiment"]["k_start"]
    with pytest.raises(ConfigError, match="config key 'experiment.k_start' is missing"):
        check_config(config)


def test_every_rule_reads_schema_keys():
    """A typo in a rule's keys would make it read nothing: each key must be in the schema."""
    for rule in RULES:
        for key in rule.keys:
            schema_of(key)


# name -> (base config, change, phrase the message must contain)
BAD = {
    # The case: a comparison N that uM-C has no recorded transitions for.
    "experiment N lacking from mmc.n_robots": (
        PAPER,
        {"experiment": {"n_robots": [30]}, "metrics": {"sensitivity": {"n_robots": 30}}},
        "mmc.n_robots must contain every N of experiment.n_robots, but lacks N = 30",
    ),
    "several experiment N lacking": (
        TEST,
        {"experiment": {"n_robots": [4, 10, 20, 30]}},
        "but lacks N = 20, 30",
    ),
    "kinds without static": (
        PAPER,
        {"trajectory": {"kinds": ["eight"]}},
        "lacks what the target all needs: 'static' for Figure 9A",
    ),
    "kinds without eight": (
        PAPER,
        {"trajectory": {"kinds": ["static"]}},
        "lacks what the target all needs: 'eight' for Figures 2-8, 9B, 10",
    ),
    "sysid N repeated": (
        PAPER,
        {"mmc": {"sysid": {"n_robots": [4, 10, 4]}}},
        "mmc.sysid.n_robots lists N = 4 more than once",
    ),
    "sysid evaluation N repeated": (
        PAPER,
        {"mmc": {"sysid": {"n_eval": [100, 100]}}},
        "mmc.sysid.n_eval lists N = 100 more than once",
    ),
    "sysid N <= k": (
        PAPER,
        {"mmc": {"sysid": {"n_robots": [3, 10]}}},
        "needs N > k, but mmc.sysid.n_robots contains N = 3",
    ),
    "sysid evaluation N <= k": (
        PAPER,
        {"mmc": {"sysid": {"n_eval": [2]}}},
        "needs N > k, but mmc.sysid.n_eval contains N = 2",
    ),
    "scale N <= k": (
        PAPER,
        {"scale": {"n_robots": [3, 1000]}},
        "needs N > k, but scale.n_robots contains N = 3",
    ),
    "GMM subsample <= N": (
        PAPER,
        {
            "experiment": {"n_robots": [4, 20, 150]},
            "mmc": {"n_robots": [4, 20, 150]},
            "mmr": {"gmm": {"subsample": 150}},
        },
        "mmr.gmm.subsample = 150 must be > N = 150 of experiment.n_robots",
    ),
    "open-loop motor hold below one period": (
        PAPER,
        {"mma": {"motor_hold": 0.01}},
        "mma.motor_hold = 0.01 must be >= sensing.control_period = 0.05",
    ),
    "zone R empty": (
        PAPER,
        {"mmc": {"R_p": 0.45}},
        "mmc.R_p = 0.45 must be < controller.D - metrics.eps = 0.45",
    ),
    "zone A empty": (
        PAPER,
        {"controller": {"D": 1.35}},
        "controller.D + metrics.eps = 1.5 must be < sensing.range = 1.5",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_inconsistent_config_is_refused(case):
    base, change, phrase = BAD[case]
    with pytest.raises(ConfigError) as err:
        check_config(merge(base, change))
    assert phrase in str(err.value), f"{case}: {phrase!r} not in {err.value}"


def test_closed_loop_motor_protocol_needs_no_hold():
    """The hold matters to the open-loop experiment only."""
    check_config(merge(PAPER, {"mma": {"motor_protocol": "closed_loop", "motor_hold": 0.01}}))


def test_sysid_n_need_not_be_simulated_elsewhere():
    """Perturbation experiments are runs of their own: any N > k, in no other list."""
    check_config(merge(PAPER, {"mmc": {"sysid": {"n_robots": [7, 13], "n_eval": [55]}}}))


# --- one value against the schema, and the rules a partial config meets --------------------------


@pytest.mark.parametrize(
    ("key", "text"),
    [
        ("controller.D", "a number > 0"),
        ("experiment.k_start", "an integer >= 0"),
        ("sensing.board.loss_probability", "a number >= 0 and <= 1"),
        ("mmc.init", "one of paper, area"),
        ("mma.calibrate", "true or false"),
        ("metrics.k", "a list of at least 1 distinct items, each an integer >= 1"),
    ],
)
def test_describe_schema_entry(key, text):
    assert describe(schema_of(key)) == text


@pytest.mark.parametrize(
    ("key", "value", "phrase"),
    [
        ("controller.D", -1, "controller.D must be a number > 0, got -1"),
        ("controller.D", math.nan, "controller.D must be a number > 0, got nan"),
        ("controller.D", "0.6", "controller.D must be a number > 0, got '0.6'"),
        ("sensing.board.max_missed", 1.5, "must be an integer >= 1, got 1.5"),
        ("sensing.board.max_missed", True, "must be an integer >= 1, got True"),
        ("metrics.k", [3, 3], "metrics.k must be a list of at least 1 distinct items"),
    ],
)
def test_check_value_refuses(key, value, phrase):
    with pytest.raises(ConfigError) as err:
        check_value(key, value)
    assert phrase in str(err.value)


def test_check_value_accepts_and_labels():
    check_value("controller.D", 0.4)
    check_value("experiment.n_steps", 100.0)  # JSON schema: an integral float is an integer
    with pytest.raises(ConfigError, match="^D must be a number > 0"):
        check_value("controller.D", 0, label="D")


def test_validate_config_names_the_key():
    with pytest.raises(ConfigError, match=r"^controller\.D: -1 is less than or equal to"):
        validate_config(merge(PAPER, {"controller": {"D": -1}}))


def test_check_changed_runs_only_rules_of_changed_keys():
    """A partial config (one CLI run's keys): rules about keys it lacks, or it did not change,
    are skipped; a rule about a changed key runs with the values it meets."""
    partial = {"experiment": {"n_steps": 100, "k_start": 500}, "metrics": {"k": [3]}}
    check_changed(partial, {"metrics.k"})  # the N > k rules need flock size lists it lacks
    check_changed(partial, set())
    with pytest.raises(ConfigError, match="experiment.k_start = 500 must be <"):
        check_changed(partial, {"experiment.k_start"})
