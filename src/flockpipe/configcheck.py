"""Checks of the config: values against the schema, and the cross-key rules a schema cannot state.

The schema (workflow/schemas/config.schema.yaml) is the one source of every key's type and range:
:func:`load_schema` reads it, :func:`validate_config` checks a whole config against it (the
Snakefile has Snakemake do that) and :func:`check_value` one value (``flockpipe ... --set``).

:data:`RULES` are what one stage needs of another's keys (k < N, k_start < n_steps, every N of the
comparisons also in mmc.n_robots, ...). :func:`check_config` runs them all, from the top of the
Snakefile before any job runs; :func:`check_changed` runs those that read a key the CLI changed.
Every message names the keys involved and what they must satisfy.
"""

from __future__ import annotations

import copy
import functools
import math
from collections import Counter
from collections.abc import Callable, Collection, Iterable
from dataclasses import dataclass
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


# --- the schema ----------------------------------------------------------------------------------


def merge_config(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` merged into a copy of ``base``: mappings merge key by key, recursively; any other
    value (a list, a number) replaces the base's, as Snakemake merges a --configfile. Neither
    argument is changed, and the result shares no mutable value with them."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_config(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


@functools.cache
def load_schema() -> dict[str, Any]:
    """The parsed config schema (read once; callers must not modify it)."""
    from flockpipe.configdoc import SCHEMA

    return yaml.safe_load(SCHEMA.read_text())


def schema_of(key: str) -> dict[str, Any]:
    """The schema entry of the dotted config key ``key``, e.g. ``controller.D``."""
    node = load_schema()
    for part in key.split("."):
        props = node.get("properties", {})
        if part not in props:
            raise ConfigError(f"the config schema has no key {key!r}")
        node = props[part]
    return node


def _validator(schema: dict[str, Any]) -> Any:
    """A JSON Schema validator of draft 2020-12, the draft the config schema declares."""
    from jsonschema import Draft202012Validator

    return Draft202012Validator(schema)


def validate_config(config: dict[str, Any]) -> None:
    """Raise ConfigError naming the first key of ``config`` that the schema rejects.

    The workflow has Snakemake's ``validate`` do this; the CLI's ``--config`` file needs it too.
    """
    from jsonschema.exceptions import best_match

    error = best_match(_validator(load_schema()).iter_errors(config))
    if error is not None:
        where = ".".join(map(str, error.absolute_path)) or "the config"
        raise ConfigError(f"{where}: {error.message}")


TYPE_NAMES = {
    "number": "a number",
    "integer": "an integer",
    "boolean": "true or false",
    "string": "a string",
    "array": "a list",
    "object": "a mapping",
}
BOUND_WORDS = (
    ("minimum", ">="),
    ("exclusiveMinimum", ">"),
    ("maximum", "<="),
    ("exclusiveMaximum", "<"),
)


def describe(spec: dict[str, Any]) -> str:
    """What a schema entry allows, in words: 'a number > 0', 'one of static, eight', ..."""
    if "enum" in spec:
        return "one of " + ", ".join(map(str, spec["enum"]))
    text = TYPE_NAMES.get(spec.get("type", ""), "a value")
    bounds = [f"{sym} {spec[word]}" for word, sym in BOUND_WORDS if word in spec]
    if bounds:
        text += " " + " and ".join(bounds)
    if spec.get("type") == "array":
        size = f"at least {spec['minItems']} " if "minItems" in spec else ""
        distinct = "distinct " if spec.get("uniqueItems") else ""
        text += f" of {size}{distinct}items, each {describe(spec.get('items', {}))}"
    return text


def _finite(value: Any) -> bool:
    """False for NaN and infinities anywhere in ``value`` (JSON schema lets them through)."""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, list | tuple):
        return all(map(_finite, value))
    return True


def check_value(key: str, value: Any, label: str | None = None) -> None:
    """Raise ConfigError unless ``value`` is what the schema allows for ``key``.

    The message names ``label`` (default: the key) and the allowed type and range.
    """
    spec = schema_of(key)
    if not _finite(value) or any(_validator(spec).iter_errors(value)):
        raise ConfigError(f"{label or key} must be {describe(spec)}, got {value!r}")


# --- cross-key rules -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Rule:
    """A constraint between config keys: the dotted keys it reads, and a check of their values
    (in that order) that raises ConfigError. ``optional``: skipped when a key is absent (a
    section the schema does not require), instead of reporting it missing."""

    keys: tuple[str, ...]
    check: Callable[..., None]
    optional: bool = False

    def run(self, config: dict[str, Any]) -> None:
        self.check(*(_get(config, key) for key in self.keys))


_ABSENT = object()


def _lookup(config: dict[str, Any], dotted: str) -> Any:
    """The value at the dotted key, or _ABSENT."""
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return _ABSENT
        node = node[part]
    return node


def _has(config: dict[str, Any], dotted: str) -> bool:
    return _lookup(config, dotted) is not _ABSENT


def _get(config: dict[str, Any], dotted: str) -> Any:
    value = _lookup(config, dotted)
    if value is _ABSENT:
        raise ConfigError(f"config key {dotted!r} is missing")
    return value


def _repeated(values: Iterable[Any]) -> list[Any]:
    return sorted(v for v, count in Counter(values).items() if count > 1)


def _flock_sizes_above_k(key: str) -> Callable[[list[int], list[int]], None]:
    """Every simulation of a flock size list records M_c,k and M_d,k for every metrics.k
    (simulate_*, perturbation_mma, simulate_scale), and k must be <= N - 1."""

    def check(ks: list[int], ns: list[int]) -> None:
        for n in ns:
            if n <= max(ks):
                raise ConfigError(f"metrics.k = {max(ks)} needs N > k, but {key} contains N = {n}")

    return check


def _sensitivity_n_simulated(sens_n: int, ns: list[int]) -> None:
    """model_statistics and Figure 15 read the comparison runs at the sensitivity N."""
    if sens_n not in ns:
        raise ConfigError(
            f"metrics.sensitivity.n_robots = {sens_n} is not in experiment.n_robots {list(ns)}"
        )


def _sensitivity_k_below_n(sens_k: list[int], sens_n: int) -> None:
    """The runs at the sensitivity N record M_d,k for every sensitivity k (metric_ks)."""
    if max(sens_k) >= sens_n:
        raise ConfigError(
            f"metrics.sensitivity.k = {max(sens_k)} must be < "
            f"metrics.sensitivity.n_robots = {sens_n}"
        )


def _k_start_before_end(k_start: int, n_steps: int) -> None:
    """Eq. 5 averages (summaries, transitions, calibrations) are over steps k_start..n_steps."""
    if k_start >= n_steps:
        raise ConfigError(
            f"experiment.k_start = {k_start} must be < experiment.n_steps = {n_steps}"
        )


def _period_multiple_of_timestep(period: float, dt: float) -> None:
    """sub-uM advances the physics a whole number (at least one) of timesteps per control
    period."""
    ratio = period / dt
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-6:
        raise ConfigError(
            f"sensing.control_period = {period} must be a multiple of "
            f"submicro.physics_timestep = {dt}"
        )


def _contact_timeconst(timeconst: float, dt: float) -> None:
    """MuJoCo raises a contact time constant below 2 timesteps to that without saying so."""
    if timeconst < 2 * dt - 1e-12:
        raise ConfigError(
            f"submicro.contact_timeconst = {timeconst} must be >= 2 x submicro.physics_timestep "
            f"= {2 * dt} (MuJoCo would silently raise it to that)"
        )


def _z_min_below_d(z_min: float, d: float) -> None:
    """u(z) of the controller clamps z at z_min below the desired distance D."""
    if z_min > d:
        raise ConfigError("controller.z_min must not exceed controller.D")


def _zone_a_not_empty(d: float, eps: float, sensing_range: float) -> None:
    """Zone A of uM-C is D + eps <= z < R_S: eq. 8 (fit_gamma, uM-C geometric) divides by its
    area, and the ideal range of the metrics must be sensed at all."""
    if d + eps >= sensing_range:
        raise ConfigError(
            f"controller.D + metrics.eps = {d + eps:g} must be < sensing.range = "
            f"{sensing_range} (zone F inside R_S: uM-C's zone A, D + eps <= z < R_S, must not "
            f"be empty)"
        )


def _zone_r_not_empty(r_p: float, d: float, eps: float) -> None:
    """Zone R of uM-C is R_p <= z < D - eps: eq. 8 (fit_gamma, uM-C geometric, Figure 6)
    divides by its area."""
    if r_p >= d - eps:
        raise ConfigError(
            f"mmc.R_p = {r_p} must be < controller.D - metrics.eps = {d - eps:g} "
            f"(uM-C's zone R, R_p <= z < D - eps, must not be empty)"
        )


def _comparison_n_in_mmc(ns: list[int], mmc_ns: list[int]) -> None:
    """simulate_mmc runs uM-C recorded and the mean-field model at every experiment N, on the
    transition probabilities that extract_transitions records at mmc.n_robots only."""
    missing = sorted(set(ns) - set(mmc_ns))
    if missing:
        raise ConfigError(
            f"mmc.n_robots must contain every N of experiment.n_robots, but lacks "
            f"N = {', '.join(map(str, missing))}: uM-C recorded and the mean-field model run at "
            f"every experiment N on the transition probabilities recorded (Table 1) at "
            f"mmc.n_robots only"
        )


def _sysid_n_once(key: str) -> Callable[[list[int]], None]:
    """fit_gamma reads one perturbation experiment per listed N: a repeat counts it twice in
    the eq. 13 fit (or in the evaluation) without any warning from Snakemake."""

    def check(ns: list[int]) -> None:
        repeated = _repeated(ns)
        if repeated:
            raise ConfigError(
                f"{key} lists N = {', '.join(map(str, repeated))} more than once: each N is one "
                f"perturbation experiment, which a repeat would count twice"
            )

    return check


# What `all` draws on each trajectory (workflow/rules/*.smk).
TRAJECTORY_USES = {
    "static": "Figure 9A (neighbour PDF of the static flock; Figure 9 compares the two)",
    "eight": (
        "Figures 2-8, 9B, 10, 11A/B, 13-15 and Tables 1-2 (the figure eight is the main trajectory)"
    ),
}


def _kinds_for_all(kinds: list[str]) -> None:
    """`all` draws figures on each trajectory: without one, their rules have no input."""
    missing = [kind for kind in TRAJECTORY_USES if kind not in kinds]
    if missing:
        needs = "; ".join(f"{kind!r} for {TRAJECTORY_USES[kind]}" for kind in missing)
        raise ConfigError(
            f"trajectory.kinds = {list(kinds)} lacks what the target all needs: {needs}"
        )


def _gmm_subsample_above_n(subsample: int, ns: list[int]) -> None:
    """fit_gmm fits GMMs of up to K = N components on at most ``subsample`` neighbour positions
    (and needs more points than components)."""
    if subsample <= max(ns):
        raise ConfigError(
            f"mmr.gmm.subsample = {subsample} must be > N = {max(ns)} of experiment.n_robots: "
            f"fit_gmm fits up to K = N components to that many neighbour positions"
        )


def _motor_hold_one_period(protocol: str, hold: float, period: float) -> None:
    """calibrate_motor (part of `all`) holds each open-loop wheel command a whole number of
    control periods, at least one."""
    if protocol == "open_loop" and hold < period:
        raise ConfigError(
            f"mma.motor_hold = {hold} must be >= sensing.control_period = {period}: the "
            f"open-loop motor experiment holds each wheel command for at least one period"
        )


def _design_parameters(parameters: list[dict[str, Any]]) -> None:
    """The design study varies each listed parameter once, over values its controller key
    allows (design_run builds a Scenario at each)."""
    repeated = _repeated(entry["name"] for entry in parameters)
    if repeated:
        raise ConfigError(f"design.parameters lists {', '.join(repeated)} more than once")
    for i, entry in enumerate(parameters):
        for value in entry["values"]:
            check_value(entry["name"], value, f"design.parameters[{i}].values ({entry['name']})")


def _design_n_above_k(ks: list[int], n: int) -> None:
    """The design runs record M_c,k and M_d,k at the smallest metrics.k, which must be < N."""
    if n <= min(ks):
        raise ConfigError(f"design.n_robots = {n} must be > metrics.k = {min(ks)}")


def _design_ground_truth(models: list[str]) -> None:
    """The agreement table and the optimiser's check compare with the ground truth."""
    from flockpipe.registry import MODELS

    truth = next(m.name for m in MODELS.values() if m.reference is None)
    if truth not in models:
        raise ConfigError(f"design.models = {list(models)} must include {truth}, the ground truth")


def _design_bounds(bounds: list[dict[str, Any]], controller: dict[str, Any]) -> None:
    """The optimiser searches each gain once, over an interval its controller key allows that
    holds the config's value (its first candidate)."""
    repeated = _repeated(entry["name"] for entry in bounds)
    if repeated:
        raise ConfigError(f"design.optimiser.bounds lists {', '.join(repeated)} more than once")
    for i, entry in enumerate(bounds):
        name, low, high = entry["name"], entry["low"], entry["high"]
        where = f"design.optimiser.bounds[{i}] ({name})"
        for side in ("low", "high"):
            check_value(name, entry[side], f"{where}.{side}")
        own = controller[name.split(".", 1)[1]]
        if not low < high:
            raise ConfigError(f"{where}: low = {low} must be < high = {high}")
        if not low <= own <= high:
            raise ConfigError(
                f"{where}: [{low}, {high}] must hold the config's {name} = {own}, the "
                f"optimiser's first candidate"
            )


FLOCK_SIZE_KEYS = ("experiment.n_robots", "mmc.n_robots", "mmc.sysid.n_robots", "mmc.sysid.n_eval")

RULES: tuple[Rule, ...] = (
    *(Rule(("metrics.k", key), _flock_sizes_above_k(key)) for key in FLOCK_SIZE_KEYS),
    Rule(("metrics.k", "scale.n_robots"), _flock_sizes_above_k("scale.n_robots"), optional=True),
    Rule(("metrics.sensitivity.n_robots", "experiment.n_robots"), _sensitivity_n_simulated),
    Rule(("metrics.sensitivity.k", "metrics.sensitivity.n_robots"), _sensitivity_k_below_n),
    Rule(("experiment.k_start", "experiment.n_steps"), _k_start_before_end),
    Rule(("sensing.control_period", "submicro.physics_timestep"), _period_multiple_of_timestep),
    Rule(("submicro.contact_timeconst", "submicro.physics_timestep"), _contact_timeconst),
    Rule(("controller.z_min", "controller.D"), _z_min_below_d),
    Rule(("controller.D", "metrics.eps", "sensing.range"), _zone_a_not_empty),
    Rule(("mmc.R_p", "controller.D", "metrics.eps"), _zone_r_not_empty),
    Rule(("experiment.n_robots", "mmc.n_robots"), _comparison_n_in_mmc),
    *(Rule((key,), _sysid_n_once(key)) for key in ("mmc.sysid.n_robots", "mmc.sysid.n_eval")),
    Rule(("trajectory.kinds",), _kinds_for_all),
    Rule(("mmr.gmm.subsample", "experiment.n_robots"), _gmm_subsample_above_n),
    Rule(
        ("mma.motor_protocol", "mma.motor_hold", "sensing.control_period"), _motor_hold_one_period
    ),
    Rule(("design.parameters",), _design_parameters, optional=True),
    Rule(("metrics.k", "design.n_robots"), _design_n_above_k, optional=True),
    Rule(("design.models",), _design_ground_truth, optional=True),
    Rule(("design.optimiser.bounds", "controller"), _design_bounds, optional=True),
)


def check_config(config: dict[str, Any]) -> None:
    """Raise ConfigError for values that are individually valid but inconsistent together.

    ``config`` is one the schema accepted (a missing required key is reported as missing).
    """
    for rule in RULES:
        if not rule.optional or all(_has(config, key) for key in rule.keys):
            rule.run(config)


def check_changed(config: dict[str, Any], changed: Collection[str]) -> None:
    """Run the rules that read one of the dotted keys ``changed`` and whose keys ``config`` has.

    For a partial config, such as the scenario keys of one CLI run: the rules about keys it does
    not hold (flock size lists, sub-uM physics) are not about that run.
    """
    for rule in RULES:
        if set(rule.keys) & set(changed) and all(_has(config, key) for key in rule.keys):
            rule.run(config)
