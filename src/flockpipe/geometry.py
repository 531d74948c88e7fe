"""Geometric reasoning on the ideal flock and the uM-C zones (eqs. 8, 10-12, 15-18).

The ideal flock is a hexagonal lattice of edge D (Section 5.2.1, after Winfield et al. 2008); the
uM-C zones are the discs and annuli R (z < D - eps), F (D - eps <= z <= D + eps) and A
(D + eps < z <= R_S) around a robot (Figure 6).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from flockpipe.scenario import Scenario

INIT_MODES = ("paper", "area")


def n_neighbours_max(D: float, R_w: float) -> int:
    """N_ngb^max = N_0 + 2 sum_{l=1}^{l_max} N_l - 1 (eq. 15), 23 for D = 0.6 m, R_w = 1.5 m.

    Eq. 16 is read as N_l = floor(sqrt(4 R_w^2 - 3 D^2 l^2) / D) + 1, the lattice points on row l
    of the sensing disc, and l_max is the largest integer with l_max < 2 R_w / (sqrt(3) D) (eq. 17).
    """
    if D <= 0 or R_w <= 0:
        raise ValueError(f"need D > 0 and R_w > 0, got D = {D}, R_w = {R_w}")
    bound = 2.0 * R_w / (math.sqrt(3.0) * D)
    l_max = math.ceil(bound) - 1
    rows = [
        math.floor(math.sqrt(4 * R_w**2 - 3 * D**2 * l**2) / D + 1e-12) + 1
        for l in range(l_max + 1)
    ]
    return rows[0] + 2 * sum(rows[1:]) - 1


def n_neighbours(n_robots: int, D: float, R_w: float) -> int:
    """N_ngb = min(N_ngb^max, N - 1) (eq. 18): neighbours of a robot in an ideal flock of N."""
    if n_robots < 2:
        raise ValueError(f"a flock needs N >= 2 robots, got {n_robots}")
    return min(n_neighbours_max(D, R_w), n_robots - 1)


def zone_radii(D: float, eps: float, R_S: float) -> tuple[float, float, float]:
    """(R_R, R_A, R_S): outer radii of zones R, F and A (Figure 6); zone F is the ideal range."""
    r_r, r_a = D - eps, D + eps
    if not 0 < r_r < r_a <= R_S:
        raise ValueError(f"zones need 0 < D - eps < D + eps <= R_S, got {r_r}, {r_a}, {R_S}")
    return r_r, r_a, R_S


def transition_zone_probabilities(
    speed: float, T: float, R_R: float, R_A: float, R_S: float, R_p: float
) -> np.ndarray:
    """P_T(X-Y)|X of eq. 8, in the order R-F, F-R, F-A, A-F.

    Area of the band of width 2 V T inside zone X next to zone Y, over the area of zone X; zone R
    is the annulus R_p <= z < R_R (no neighbour is closer than R_p). Clipped to [0, 1].
    """
    w = 2.0 * speed * T
    if w < 0:
        raise ValueError(f"speed must be >= 0, got {speed}")
    f_area = R_A**2 - R_R**2
    p = np.array(
        [
            (R_R**2 - max(R_R - w, 0.0) ** 2) / (R_R**2 - R_p**2),
            ((R_R + w) ** 2 - R_R**2) / f_area,
            (R_A**2 - max(R_A - w, 0.0) ** 2) / f_area,
            ((R_A + w) ** 2 - R_A**2) / (R_S**2 - R_A**2),
        ]
    )
    return np.clip(p, 0.0, 1.0)


def initial_fractions(R_R: float, R_A: float, R_S: float, mode: str = "paper") -> np.ndarray:
    """Initial zone fractions (R, F, A), summing to 1; times N_ngb they are eqs. 10-12.

    ``paper``: eqs. 10-12 as printed, R_R^2 / R_S^2, (R_A - R_R)^2 / R_S^2, (R_S - R_A)^2 / R_S^2.
    They sum to 0.38, not 1, for the paper's radii, so they are normalised (counts must add up to
    N_ngb, eq. 18). ``area``: the zones' area ratios R_R^2, R_A^2 - R_R^2, R_S^2 - R_A^2 over R_S^2.
    """
    if mode == "paper":
        raw = np.array([R_R**2, (R_A - R_R) ** 2, (R_S - R_A) ** 2]) / R_S**2
    elif mode == "area":
        raw = np.array([R_R**2, R_A**2 - R_R**2, R_S**2 - R_A**2]) / R_S**2
    else:
        raise ValueError(f"unknown init mode {mode!r}; choose from {INIT_MODES}")
    return raw / raw.sum()


# --- the same, from a scenario's numbers (uM-C, its mean field and the system identification)


def geometric_probabilities(scenario: Scenario, speed: float, gamma, R_p: float | None = None):
    """Eq. 9 per neighbour: P_T(X-Y)|X of eq. 8 at speed V times Gamma_X-Y."""
    r_r, r_a, r_s = scenario_radii(scenario)
    rp = scenario.robot.diameter if R_p is None else R_p
    pt = transition_zone_probabilities(speed, scenario.dt, r_r, r_a, r_s, rp)
    return pt * np.clip(np.asarray(gamma, dtype=np.float64), 0.0, 1.0)


def scenario_radii(scenario: Scenario) -> tuple[float, float, float]:
    """(R_R, R_A, R_S) of the scenario: D -+ eps and the sensing range R_w."""
    return zone_radii(scenario.controller.D, scenario.eps, scenario.sensing.range)


def chain_start(scenario: Scenario, n_robots: int, init: str) -> tuple[int, np.ndarray]:
    """(N_ngb of eq. 18, initial zone fractions of eqs. 10-12) of a robot in a flock of N."""
    c = scenario.controller
    n_ngb, fractions = _chain_start(n_robots, c.D, scenario.eps, scenario.sensing.range, init)
    return n_ngb, fractions.copy()


@functools.lru_cache(maxsize=64)
def _chain_start(n_robots: int, D: float, eps: float, R_w: float, init: str):
    """:func:`chain_start` of the scalars it depends on, once per process and value."""
    n_ngb = n_neighbours(n_robots, D, R_w)
    return n_ngb, initial_fractions(*zone_radii(D, eps, R_w), mode=init)
