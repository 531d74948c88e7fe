"""Checks of the validated config that JSON schema cannot express (cross-key constraints).

Raised before any job runs, from the top of the Snakefile; every message names the key.
"""

from __future__ import annotations

from typing import Any


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


def _get(config: dict[str, Any], dotted: str) -> Any:
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError(f"config key {dotted!r} is missing")
        node = node[part]
    return node


def check_config(config: dict[str, Any]) -> None:
    """Raise ConfigError for values that are individually valid but inconsistent together."""
    ns = list(_get(config, "experiment.n_robots"))
    ks = list(_get(config, "metrics.k"))
    for key, values in (
        ("experiment.n_robots", ns),
        ("mmc.n_robots", _get(config, "mmc.n_robots")),
        ("mmc.sysid.n_robots", _get(config, "mmc.sysid.n_robots")),
        ("mmc.sysid.n_eval", _get(config, "mmc.sysid.n_eval")),
    ):
        for n in values:
            if n <= max(ks):
                raise ConfigError(f"metrics.k = {max(ks)} needs N > k, but {key} contains N = {n}")
    sens_n = _get(config, "metrics.sensitivity.n_robots")
    sens_k = list(_get(config, "metrics.sensitivity.k"))
    if sens_n not in ns:
        raise ConfigError(
            f"metrics.sensitivity.n_robots = {sens_n} is not in experiment.n_robots {ns}"
        )
    if max(sens_k) >= sens_n:
        raise ConfigError(
            f"metrics.sensitivity.k = {max(sens_k)} must be < "
            f"metrics.sensitivity.n_robots = {sens_n}"
        )
    n_steps = _get(config, "experiment.n_steps")
    k_start = _get(config, "experiment.k_start")
    if k_start >= n_steps:
        raise ConfigError(
            f"experiment.k_start = {k_start} must be < experiment.n_steps = {n_steps}"
        )
    period = _get(config, "sensing.control_period")
    dt = _get(config, "submicro.physics_timestep")
    ratio = period / dt
    if abs(ratio - round(ratio)) > 1e-6:
        raise ConfigError(
            f"sensing.control_period = {period} must be a multiple of "
            f"submicro.physics_timestep = {dt}"
        )
    timeconst = _get(config, "submicro.contact_timeconst")
    if timeconst < 2 * dt - 1e-12:
        raise ConfigError(
            f"submicro.contact_timeconst = {timeconst} must be >= 2 x submicro.physics_timestep "
            f"= {2 * dt} (MuJoCo would silently raise it to that)"
        )
    if _get(config, "controller.z_min") > _get(config, "controller.D"):
        raise ConfigError("controller.z_min must not exceed controller.D")
    rng = _get(config, "sensing.range")
    if _get(config, "controller.D") + _get(config, "metrics.eps") > rng:
        raise ConfigError(
            "controller.D + metrics.eps must lie within sensing.range (zone F inside R_S)"
        )
