"""Typed parameters of the experiment, built from the validated config, and reference trajectories.

Library code receives these objects, never the config file. ``Scenario.from_config`` takes the
dict that Snakemake validated against ``workflow/schemas/config.schema.yaml``, or the part of it
that :func:`scenario_config` selects: the workflow passes exactly that part to every job that
builds a scenario, as a rule ``params`` value, so that Snakemake reruns the job when it changes.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
from dataclasses import asdict, dataclass, field, replace
from typing import Any, NamedTuple

import numba as nb
import numpy as np

TRAJECTORIES = ("static", "eight")
TRAJ_CODE = {"static": 0, "eight": 1}


class MainCase(NamedTuple):
    """The case the paper's figures and tables show unless they say otherwise."""

    traj: str
    k: int


MAIN_CASE = MainCase(traj="eight", k=3)
"""The main case: the figure-eight trajectory, M_c and M_d over the k = 3 nearest neighbours
(the library's defaults; the workflow takes its k from the config, the smallest of
``metrics.k``)."""


@dataclass(frozen=True)
class Robot:
    """Khepera IV geometry and motor limits (docs/scenario.md, Robot)."""

    body_radius: float = 0.0704
    body_height: float = 0.053
    body_mass: float = 0.566
    wheel_radius: float = 0.021
    wheel_width: float = 0.003
    wheel_mass: float = 0.01
    axle_length: float = 0.1054
    caster_radius: float = 0.005
    caster_offset: float = 0.05
    caster_lift: float = 0.001
    diameter: float = 0.14
    max_wheel_speed: float = 0.81
    max_wheel_acceleration: float = 130.45


@dataclass(frozen=True)
class Sensing:
    """Range-and-bearing sensing: range R_w, control period T, board and aggregated noise."""

    range: float = 1.5
    control_period: float = 0.05
    board_range_noise: float = 0.08
    board_bearing_noise: float = 0.1
    board_loss_probability: float = 0.1
    board_max_missed: int = 3
    range_noise: float = 0.08
    bearing_noise: float = 0.1


@dataclass(frozen=True)
class Controller:
    """Gains of the shared controller (control.py): D, z_min, K_u, K_w, k_mig, k_nav."""

    D: float = 0.6
    z_min: float = 0.14
    k_u: float = 0.6
    k_w: float = 2.0
    k_mig: float = 2.0
    k_nav: float = 0.1


@dataclass(frozen=True)
class Trajectory:
    """Reference trajectory: ``eight`` (lemniscate of Gerono) or ``static``."""

    kind: str = MAIN_CASE.traj
    amplitude: float = 2.0
    period: float = 120.0

    def __post_init__(self) -> None:
        if self.kind not in TRAJECTORIES:
            raise ValueError(f"unknown trajectory {self.kind!r}; choose from {TRAJECTORIES}")

    @property
    def code(self) -> int:
        return TRAJ_CODE[self.kind]

    def position(self, t: np.ndarray) -> np.ndarray:
        """p(t) = [A sin(2 pi t / P), (A/2) sin(4 pi t / P)], shape (..., 2); zero when static."""
        t = np.asarray(t, dtype=float)
        if self.kind == "static":
            return np.zeros(t.shape + (2,))
        w = 2.0 * math.pi / self.period
        a = self.amplitude
        return np.stack([a * np.sin(w * t), 0.5 * a * np.sin(2.0 * w * t)], axis=-1)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """dp/dt, shape (..., 2)."""
        t = np.asarray(t, dtype=float)
        vx, vy = np.vectorize(reference_velocity)(t, self.code, self.amplitude, self.period)
        return np.stack([vx, vy], axis=-1)


@nb.njit(inline="always")
def reference_velocity(t, traj_code, amplitude, period):
    """Velocity of the reference trajectory at time t (traj_code 0: static, 1: eight)."""
    if traj_code == 0:
        return 0.0, 0.0
    w = 2.0 * math.pi / period
    return amplitude * w * math.cos(w * t), amplitude * w * math.cos(2.0 * w * t)


@nb.njit(inline="always")
def reference_state(t, traj_code, amplitude, period):
    """(v_ref x, v_ref y, p_ref x, p_ref y) of the reference at time t, what the migration term
    (:func:`flockpipe.control.migration_vector`) reads; static: all zero (p_ref = origin)."""
    vx, vy = reference_velocity(t, traj_code, amplitude, period)
    if traj_code == 0:
        return vx, vy, 0.0, 0.0
    w = 2.0 * math.pi / period
    return vx, vy, amplitude * math.sin(w * t), 0.5 * amplitude * math.sin(2.0 * w * t)


@dataclass(frozen=True)
class Scenario:
    """Everything a model run needs besides N, the number of runs and the seed."""

    robot: Robot = field(default_factory=Robot)
    sensing: Sensing = field(default_factory=Sensing)
    controller: Controller = field(default_factory=Controller)
    trajectory: Trajectory = field(default_factory=Trajectory)
    n_steps: int = 2400
    k_start: int = 400
    eps: float = 0.15
    ks: tuple[int, ...] = (MAIN_CASE.k,)
    motor_gain: float = 1.0

    @classmethod
    def from_config(
        cls, config: dict[str, Any], traj: str = MAIN_CASE.traj, **overrides: Any
    ) -> Scenario:
        """Build from the validated config dict (keys as in config/config.yaml), whole or as
        selected by :func:`scenario_config`."""
        rb = config["robot"]
        se = config["sensing"]
        board = se["board"]
        agg = se["aggregated"]
        ct = config["controller"]
        tr = config["trajectory"]
        ex = config["experiment"]
        scen = cls(
            robot=Robot(**rb),
            sensing=Sensing(
                range=se["range"],
                control_period=se["control_period"],
                board_range_noise=board["range_noise"],
                board_bearing_noise=board["bearing_noise"],
                board_loss_probability=board["loss_probability"],
                board_max_missed=board["max_missed"],
                range_noise=agg["range_noise"],
                bearing_noise=agg["bearing_noise"],
            ),
            controller=Controller(**ct),
            trajectory=Trajectory(kind=traj, amplitude=tr["amplitude"], period=tr["period"]),
            n_steps=ex["n_steps"],
            k_start=ex["k_start"],
            eps=config["metrics"]["eps"],
            ks=tuple(config["metrics"]["k"]),
            motor_gain=config["mma"]["motor_gain"],
        )
        return scen.with_(**overrides) if overrides else scen

    def with_(self, **changes: Any) -> Scenario:
        """A copy with top-level fields or ``controller``/``sensing`` sub-fields replaced.

        A number replaces a number only (an int field stays int); anything else is a ValueError
        naming the parameter, raised here rather than deep inside a numba kernel.
        """
        top = {
            k: _typed(k, getattr(self, k), v)
            for k, v in changes.items()
            if k in self.__dataclass_fields__
        }
        for sub in ("robot", "sensing", "controller", "trajectory"):
            obj = getattr(self, sub)
            fields = obj.__dataclass_fields__
            subchanges = {
                k: _typed(k, getattr(obj, k), v)
                for k, v in changes.items()
                if k in fields and k not in top
            }
            if subchanges:
                top[sub] = replace(getattr(self, sub), **subchanges)
        unknown = (
            set(changes)
            - set(top)
            - {
                k
                for sub in ("robot", "sensing", "controller", "trajectory")
                for k in getattr(self, sub).__dataclass_fields__
            }
        )
        if unknown:
            raise ValueError(f"unknown scenario parameters: {sorted(unknown)}")
        return replace(self, **top)

    @property
    def dt(self) -> float:
        return self.sensing.control_period

    def param_hash(self) -> str:
        """Short SHA-256 of all parameters (stored in every artifact's metadata)."""
        blob = json.dumps(asdict(self), sort_keys=True, default=str).encode()
        return hashlib.sha256(blob).hexdigest()[:16]

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def flat_params(self) -> dict[str, Any]:
        """Every parameter as ``{"controller.D": 0.6, "eps": 0.15, ...}`` (dotted for the
        sub-objects, ``ks`` as a list): the resolved values an artifact's metadata records."""
        flat: dict[str, Any] = {}
        for key, value in asdict(self).items():
            if isinstance(value, dict):
                flat.update({f"{key}.{sub}": v for sub, v in value.items()})
            else:
                flat[key] = list(value) if isinstance(value, tuple) else value
        return flat


# The config keys Scenario.from_config reads: section -> keys (None: the whole section).
SCENARIO_KEYS: dict[str, tuple[str, ...] | None] = {
    "robot": None,
    "sensing": None,
    "controller": None,
    "trajectory": ("amplitude", "period"),
    "experiment": ("n_steps", "k_start"),
    "metrics": ("eps", "k"),
    "mma": ("motor_gain",),
}


def scenario_config(config: dict[str, Any]) -> dict[str, Any]:
    """The part of the validated config that :meth:`Scenario.from_config` reads, as plain
    dicts with sorted keys (its ``repr`` is what Snakemake compares to decide a rerun)."""

    def plain(node: Any) -> Any:
        if isinstance(node, dict):
            return {k: plain(node[k]) for k in sorted(node)}
        return list(node) if isinstance(node, (list, tuple)) else node

    out = {}
    for section, keys in SCENARIO_KEYS.items():
        part = config[section]
        out[section] = plain(dict(part) if keys is None else {k: part[k] for k in keys})
    return out


def _typed(name: str, old: Any, new: Any) -> Any:
    """``new`` converted to the type of the field's current value ``old``, or a ValueError."""
    if isinstance(old, bool):
        if not isinstance(new, (bool, np.bool_)):
            raise ValueError(f"scenario parameter {name!r} must be true or false, got {new!r}")
        return bool(new)
    if isinstance(old, int):
        if (
            isinstance(new, (bool, np.bool_))
            or not isinstance(new, numbers.Real)
            or float(new) != int(new)
        ):
            raise ValueError(f"scenario parameter {name!r} must be an integer, got {new!r}")
        return int(new)
    if isinstance(old, float):
        if (
            isinstance(new, (bool, np.bool_))
            or not isinstance(new, numbers.Real)
            or not math.isfinite(new)
        ):
            raise ValueError(f"scenario parameter {name!r} must be a finite number, got {new!r}")
        return float(new)
    if isinstance(old, str) and not isinstance(new, str):
        raise ValueError(f"scenario parameter {name!r} must be a string, got {new!r}")
    return new


def initial_positions(rng: np.random.Generator, n_robots: int, min_distance: float) -> np.ndarray:
    """Uniform positions in a sqrt(N) x sqrt(N) m square centred on 0, pairwise >= min_distance.

    Rejection sampling robot by robot (docs/scenario.md, Runs); raises if the square is too crowded.
    Accepted robots are kept in a grid of cells of side min_distance, so a candidate is compared
    with the robots of its 3 x 3 cells only (any other robot is farther than min_distance): the
    same draws and decisions as comparing with every robot, in O(N) instead of O(N^2).
    """
    if n_robots < 1:
        raise ValueError(f"need at least one robot, got N = {n_robots}")
    side = math.sqrt(n_robots)
    pts = np.empty((n_robots, 2))
    d2 = min_distance**2
    cell = min_distance if min_distance > 0 else side
    grid: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for i in range(n_robots):
        for _attempt in range(100_000):
            x, y = rng.uniform(-side / 2, side / 2, size=2)
            cx, cy = math.floor(x / cell), math.floor(y / cell)
            if all(
                (qx - x) ** 2 + (qy - y) ** 2 >= d2
                for gx in (cx - 1, cx, cx + 1)
                for gy in (cy - 1, cy, cy + 1)
                for qx, qy in grid.get((gx, gy), ())
            ):
                pts[i] = (x, y)
                grid.setdefault((cx, cy), []).append((x, y))
                break
        else:
            raise RuntimeError(f"could not place robot {i} of {n_robots} at >= {min_distance} m")
    return pts


def initial_poses(seed: int, traj: str, n_robots: int, n_runs: int, min_distance: float):
    """Initial (x, y, theta) for every run, each run from its own seeded stream; shape (R, N, 3).

    The stream of run r is keyed (seed, N, trajectory, r), without the model's name: every
    spatial model starts run r of (N, trajectory) from the same placement, so that two models'
    runs differ only by the models (docs/scenario.md, Runs). Noise streams stay keyed by model
    (:func:`flockpipe.rng.kernel_states`).
    """
    from flockpipe.rng import generator

    poses = np.empty((n_runs, n_robots, 3))
    for run in range(n_runs):
        rng = generator(seed, "init", n_robots, traj, run)
        poses[run, :, :2] = initial_positions(rng, n_robots, min_distance)
        poses[run, :, 2] = rng.uniform(-math.pi, math.pi, size=n_robots)
    return poses
