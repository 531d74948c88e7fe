"""flockpipe.configcheck on config dicts: the schema helpers and the cross-key rules.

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
    _flock_sizes_above_k,
    _sysid_n_once,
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


def test_design_section_is_optional():
    """The schema does not require `design`; its rules are skipped when it is absent."""
    check_config({k: v for k, v in PAPER.items() if k != "design"})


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
    # The case the rule is for: a comparison N that uM-C has no recorded transitions for.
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
    # the design study: values its controller keys allow, a ground truth, sound bounds
    "design value out of its key's range": (
        PAPER,
        {"design": {"parameters": [{"name": "controller.k_u", "values": [0.0, 0.6]}]}},
        "design.parameters[0].values (controller.k_u) must be a number > 0, got 0.0",
    ),
    "design parameter twice": (
        PAPER,
        {
            "design": {
                "parameters": [
                    {"name": "controller.k_w", "values": [1.0, 2.0]},
                    {"name": "controller.k_w", "values": [3.0, 4.0]},
                ]
            }
        },
        "design.parameters lists controller.k_w more than once",
    ),
    "design N <= k": (PAPER, {"design": {"n_robots": 3}}, "design.n_robots = 3 must be > "),
    "design without the ground truth": (
        PAPER,
        {"design": {"models": ["mma", "mma-nokin"]}},
        "must include submicro, the ground truth",
    ),
    "optimiser bounds without the config's value": (
        PAPER,
        {"design": {"optimiser": {"bounds": [{"name": "controller.k_u", "low": 0.7, "high": 1}]}}},
        "[0.7, 1] must hold the config's controller.k_u = 0.6",
    ),
    "optimiser bounds reversed": (
        PAPER,
        {"design": {"optimiser": {"bounds": [{"name": "controller.k_u", "low": 1, "high": 0.5}]}}},
        "low = 1 must be < high = 0.5",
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
        ("analysis.alpha", "a number > 0 and < 1"),
        ("controller", "a mapping"),
        ("mmc.sysid.n_eval", "a list of items, each an integer >= 2"),
        ("mmc.sysid.gamma0", "a list of at least 4 items, each a number >= 0 and <= 1"),
        ("trajectory.kinds", "a list of at least 1 distinct items, each one of static, eight"),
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


# --- every rule's whole message, just outside and just inside its criterion -------------------

# name -> (change to PAPER, the whole message check_config raises)
OUTSIDE = {
    "experiment N = max k": (
        {"metrics": {"k": [5, 3]}, "experiment": {"n_robots": [20, 5]}},
        "metrics.k = 5 needs N > k, but experiment.n_robots contains N = 5",
    ),
    "mmc N = k": (
        {"mmc": {"n_robots": [4, 3, 10, 20, 40, 100]}},
        "metrics.k = 3 needs N > k, but mmc.n_robots contains N = 3",
    ),
    "sensitivity N not simulated": (
        {"metrics": {"sensitivity": {"n_robots": 30}}},
        "metrics.sensitivity.n_robots = 30 is not in experiment.n_robots [4, 10, 20, 40, 100]",
    ),
    "sensitivity k = sensitivity N": (
        {"metrics": {"sensitivity": {"k": [20, 3]}}},
        "metrics.sensitivity.k = 20 must be < metrics.sensitivity.n_robots = 20",
    ),
    "k_start = n_steps": (
        {"experiment": {"k_start": 2400}},
        "experiment.k_start = 2400 must be < experiment.n_steps = 2400",
    ),
    "period not a multiple of the timestep": (
        {"submicro": {"physics_timestep": 0.03}},
        "sensing.control_period = 0.05 must be a multiple of submicro.physics_timestep = 0.03",
    ),
    "period a tiny fraction of the timestep (zero timesteps)": (
        {"sensing": {"control_period": 1e-9}},
        "sensing.control_period = 1e-09 must be a multiple of submicro.physics_timestep = 0.00625",
    ),
    "contact time constant below 2 timesteps": (
        {"submicro": {"contact_timeconst": 0.0124}},
        "submicro.contact_timeconst = 0.0124 must be >= 2 x submicro.physics_timestep = 0.0125 "
        "(MuJoCo would silently raise it to that)",
    ),
    "z_min above D": (
        {"controller": {"z_min": 0.61}},
        "controller.z_min must not exceed controller.D",
    ),
    "zone A empty, D + eps = R_S exactly": (
        {"controller": {"D": 1.25}, "metrics": {"eps": 0.25}},
        "controller.D + metrics.eps = 1.5 must be < sensing.range = 1.5 (zone F inside R_S: "
        "uM-C's zone A, D + eps <= z < R_S, must not be empty)",
    ),
    "zone R empty, R_p = D - eps exactly": (
        {"controller": {"D": 0.5}, "metrics": {"eps": 0.25}, "mmc": {"R_p": 0.25}},
        "mmc.R_p = 0.25 must be < controller.D - metrics.eps = 0.25 (uM-C's zone R, "
        "R_p <= z < D - eps, must not be empty)",
    ),
    "experiment N lacking from mmc": (
        {"mmc": {"n_robots": [4, 8, 100]}},
        "mmc.n_robots must contain every N of experiment.n_robots, but lacks N = 10, 20, 40: "
        "uM-C recorded and the mean-field model run at every experiment N on the transition "
        "probabilities recorded (Table 1) at mmc.n_robots only",
    ),
    "sysid N repeated, two of them": (
        {"mmc": {"sysid": {"n_robots": [10, 4, 20, 10, 4]}}},
        "mmc.sysid.n_robots lists N = 4, 10 more than once: each N is one perturbation "
        "experiment, which a repeat would count twice",
    ),
    "no trajectory kind": (
        {"trajectory": {"kinds": []}},
        "trajectory.kinds = [] lacks what the target all needs: 'static' for Figure 9A "
        "(neighbour PDF of the static flock; Figure 9 compares the two); 'eight' for Figures "
        "2-8, 9B, 10, 11A/B, 13-15 and Tables 1-2 (the figure eight is the main trajectory)",
    ),
    "GMM subsample = largest N": (
        {"mmr": {"gmm": {"subsample": 100}}},
        "mmr.gmm.subsample = 100 must be > N = 100 of experiment.n_robots: fit_gmm fits up to "
        "K = N components to that many neighbour positions",
    ),
    "open-loop hold just below one period": (
        {"mma": {"motor_hold": 0.04}},
        "mma.motor_hold = 0.04 must be >= sensing.control_period = 0.05: the open-loop motor "
        "experiment holds each wheel command for at least one period",
    ),
}


@pytest.mark.parametrize("case", list(OUTSIDE))
def test_rule_message_in_full(case):
    """Just outside each criterion (at the equality where the rule is strict), check_config
    raises exactly this message: the keys involved, their values and what they must satisfy."""
    change, message = OUTSIDE[case]
    with pytest.raises(ConfigError) as err:
        check_config(merge(PAPER, change))
    assert str(err.value) == message


INSIDE = {
    "every N = max k + 1": {
        "metrics": {"k": [5, 3]},
        "experiment": {"n_robots": [20, 6]},
        "mmc": {"n_robots": [6, 20], "sysid": {"n_robots": [6, 20], "n_eval": [6]}},
        "scale": {"n_robots": [6]},
    },
    "sensitivity k = sensitivity N - 1": {"metrics": {"sensitivity": {"k": [19, 3]}}},
    "k_start = n_steps - 1": {"experiment": {"k_start": 2399}},
    "period 8 timesteps within 1e-6": {"submicro": {"physics_timestep": 0.05 / (8 + 5e-7)}},
    "period 8 timesteps within -1e-6": {
        "submicro": {"physics_timestep": 0.05 / (8 - 5e-7), "contact_timeconst": 0.02}
    },
    "contact time constant = 2 timesteps less rounding": {
        "submicro": {"contact_timeconst": 2 * 0.00625 - 1e-12}
    },
    "z_min = D": {"controller": {"z_min": 0.6}},
    "zone A just inside": {"controller": {"D": 1.24}, "metrics": {"eps": 0.25}},
    "zone R just inside": {
        "controller": {"D": 0.5},
        "metrics": {"eps": 0.25},
        "mmc": {"R_p": 0.24},
    },
    "GMM subsample = largest N + 1": {"mmr": {"gmm": {"subsample": 101}}},
    "open-loop hold = one period": {"mma": {"motor_hold": 0.05}},
}


@pytest.mark.parametrize("case", list(INSIDE))
def test_rule_boundary_inside_passes(case):
    """Just inside each criterion the config is accepted (strict rules are strict, <= rules
    admit equality, the timestep rules allow float rounding)."""
    check_config(merge(PAPER, INSIDE[case]))


@pytest.mark.parametrize(
    "timestep",
    [0.05 / (8 + 2e-6), 0.05 / (8 - 2e-6)],  # (checked before the contact rule)
    ids=["above", "below"],
)
def test_period_off_a_multiple_by_more_than_1e_6_is_refused(timestep):
    """The control period must be a whole number of timesteps to 1e-6 of a timestep."""
    with pytest.raises(ConfigError, match="must be a multiple of submicro.physics_timestep"):
        check_config(merge(PAPER, {"submicro": {"physics_timestep": timestep}}))


def test_a_non_mapping_section_is_a_missing_key():
    """A section that is not a mapping (the schema would refuse it first) has no keys: the rule
    reports the key it needs as missing instead of failing on the value."""
    with pytest.raises(ConfigError) as err:
        check_config(merge(PAPER, {"experiment": 5}))
    assert str(err.value) == "config key 'experiment.n_robots' is missing"


# --- the schema helpers ------------------------------------------------------------------------


@pytest.mark.parametrize("key", ["controller.gain", "controller.D.sub", "nosuchsection"])
def test_schema_of_unknown_key(key):
    """A key the schema lacks, also one below a leaf, is named in the error."""
    with pytest.raises(ConfigError) as err:
        schema_of(key)
    assert str(err.value) == f"the config schema has no key {key!r}"


@pytest.mark.parametrize(
    ("spec", "text"),
    [
        ({"type": "string"}, "a string"),
        ({"type": "object"}, "a mapping"),
        ({}, "a value"),
        ({"type": "array"}, "a list of items, each a value"),
        ({"type": "number", "exclusiveMaximum": 1}, "a number < 1"),
    ],
)
def test_describe_hand_made_spec(spec, text):
    """The words for each type, a missing type, an array without size or items, and `<`."""
    assert describe(spec) == text


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("controller.D", math.inf),
        ("mmc.sysid.gamma0", [0.5, math.nan, 0.5, 0.5]),
    ],
    ids=["inf", "nan in a list"],
)
def test_check_value_refuses_what_only_finiteness_rules_out(key, value):
    """JSON schema lets inf pass `> 0` and NaN pass `>= 0 and <= 1`: check_value refuses them."""
    with pytest.raises(ConfigError) as err:
        check_value(key, value)
    assert str(err.value) == f"{key} must be {describe(schema_of(key))}, got {value!r}"


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("experiment.k_start", 5),
        ("metrics.k", [3, 5]),
        ("mmc.sysid.gamma0", [0.0, 0.5, 1.0, 0.25]),
        ("mmc.init", "area"),
    ],
)
def test_check_value_accepts_valid_values(key, value):
    """Integers, lists of numbers and strings within the schema pass."""
    check_value(key, value)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"sensing": {"board": {"loss_probability": 1.5}}},
            "sensing.board.loss_probability: 1.5 is greater than the maximum of 1",
        ),
        ({"seed": None}, "seed: None is not of type 'integer'"),
    ],
)
def test_validate_config_message_in_full(change, message):
    """The dotted path of the offending value, then jsonschema's message."""
    with pytest.raises(ConfigError) as err:
        validate_config(merge(PAPER, change))
    assert str(err.value) == message


def test_validate_config_names_the_config_for_a_top_level_problem():
    """A problem with the config as a whole (a required section missing) has no key path."""
    config = {k: v for k, v in PAPER.items() if k != "seed"}
    with pytest.raises(ConfigError) as err:
        validate_config(config)
    assert str(err.value) == "the config: 'seed' is a required property"


# RULES is built once, at import: these build the per-key checks anew, so that what the
# factories make is checked as made (mutation testing swaps code only after import).


@pytest.mark.parametrize(
    ("ks", "ns", "message"),
    [
        ([5, 3], [20, 5], "metrics.k = 5 needs N > k, but scale.n_robots contains N = 5"),
        ([3], [4, 2, 3], "metrics.k = 3 needs N > k, but scale.n_robots contains N = 2"),
    ],
)
def test_flock_size_check_refuses_n_up_to_the_largest_k(ks, ns, message):
    """The first N of the list that is <= max(k) is named, with that k."""
    with pytest.raises(ConfigError) as err:
        _flock_sizes_above_k("scale.n_robots")(ks, ns)
    assert str(err.value) == message


def test_flock_size_check_accepts_n_above_every_k():
    _flock_sizes_above_k("scale.n_robots")([5, 3], [6, 1000])


@pytest.mark.parametrize(("ns", "repeated"), [([4, 10, 4], "4"), ([10, 4, 20, 10, 4, 4], "4, 10")])
def test_sysid_once_check_names_every_repeated_n_sorted(ns, repeated):
    with pytest.raises(ConfigError) as err:
        _sysid_n_once("mmc.sysid.n_eval")(ns)
    assert str(err.value) == (
        f"mmc.sysid.n_eval lists N = {repeated} more than once: each N is one perturbation "
        "experiment, which a repeat would count twice"
    )


def test_sysid_once_check_accepts_distinct_n():
    _sysid_n_once("mmc.sysid.n_eval")([4, 10, 100])
