"""The limit: the least work one uM-A run cannot avoid, as a minimal numba kernel.

Per step and robot: the distance to every other robot and, for those within R_w, the control
law u(z) of eq. 2 (``control.action``) summed into the flocking vector; then a holonomic move.
No sensor noise, no heading, no wheel conversion, no metrics, no neighbour lists. What uM-A does
on top of this (two normal draws and a rotation per reading, per-robot trigonometry of the
differential drive, the k nearest for eqs. 3-4) is what separates the two.
"""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np

from flockpipe.control import action, holonomic_velocity
from flockpipe.scenario import Scenario, initial_poses


@nb.njit(cache=True)
def limit_kernel(x0, y0, n_steps, range2, D, z_min, k_u, v_max, dt):
    """All pair distances and the potential for N robots, n_steps times; returns final x, y."""
    n = x0.size
    x = x0.copy()
    y = y0.copy()
    nx = np.empty(n)
    ny = np.empty(n)
    for _ in range(n_steps):
        for i in range(n):
            fx = 0.0
            fy = 0.0
            cnt = 0
            for j in range(n):
                dx = x[j] - x[i]
                dy = y[j] - y[i]
                d2 = dx * dx + dy * dy
                if d2 <= range2 and j != i:
                    z = math.sqrt(d2)
                    g = action(z, D, z_min) / z
                    fx += g * dx
                    fy += g * dy
                    cnt += 1
            if cnt:
                fx /= cnt
                fy /= cnt
            vx, vy = holonomic_velocity(fx, fy, k_u, v_max)
            nx[i] = x[i] + vx * dt
            ny[i] = y[i] + vy * dt
        x, nx = nx, x
        y, ny = ny, y
    return x, y


def time_limit(scenario: Scenario, n_robots: int, seed: int, repeat: int = 3) -> float:
    """Best wall seconds of one limit run (scenario.n_steps steps) after a compiling warm-up."""
    pos = initial_poses(seed, "static", n_robots, 1, scenario.robot.diameter)[0]
    c, r = scenario.controller, scenario.robot
    args = (scenario.sensing.range**2, c.D, c.z_min, c.k_u, r.max_wheel_speed, scenario.dt)
    x0 = np.ascontiguousarray(pos[:, 0])
    y0 = np.ascontiguousarray(pos[:, 1])
    limit_kernel(x0, y0, 2, *args)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        limit_kernel(x0, y0, scenario.n_steps, *args)
        best = min(best, time.perf_counter() - t0)
    return best
