"""Motion models of a point robot over one control period (uM-A, uM-R, sub-uM kinematic mode)."""

from __future__ import annotations

import math

import numba as nb


@nb.njit(inline="always")
def diff_drive_step(x, y, theta, vl, vr, axle, dt):
    """Exact forward kinematics of a differential drive holding wheel speeds for dt.

    v = (v_l + v_r) / 2, omega = (v_r - v_l) / L; the robot follows a circular arc (a straight
    line when omega = 0), so a robot told to drive straight at v covers exactly v dt.
    """
    v = 0.5 * (vl + vr)
    omega = (vr - vl) / axle
    dth = omega * dt
    if abs(dth) < 1e-9:
        # second-order expansion of the arc, exact in the limit omega -> 0
        mid = theta + 0.5 * dth
        return x + v * dt * math.cos(mid), y + v * dt * math.sin(mid), theta + dth
    r = v / omega
    th1 = theta + dth
    return x + r * (math.sin(th1) - math.sin(theta)), y - r * (math.cos(th1) - math.cos(theta)), th1


@nb.njit(inline="always")
def wrap_angle(a):
    """Angle wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
