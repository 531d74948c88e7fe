"""Motion models of a point robot over one control period (uM-A, uM-R, sub-uM kinematic mode)."""

from __future__ import annotations

import math

import numba as nb

from flockpipe.trig import cos_sin


@nb.njit(inline="always")
def diff_drive_step(x, y, theta, vl, vr, axle, dt):
    """Exact forward kinematics of a differential drive holding wheel speeds for dt.

    v = (v_l + v_r) / 2, omega = (v_r - v_l) / L; the robot follows a circular arc (a straight
    line when omega = 0), so a robot told to drive straight at v covers exactly v dt.
    """
    x1, y1, th1, _, _ = diff_drive_arc(
        x, y, theta, math.cos(theta), math.sin(theta), vl, vr, axle, dt
    )
    return x1, y1, th1


@nb.njit(inline="always")
def diff_drive_arc(x, y, theta, cos_th, sin_th, vl, vr, axle, dt):
    """:func:`diff_drive_step` for a caller that keeps cos(theta), sin(theta) of each robot.

    Returns (x, y, theta, cos theta, sin theta) after dt. The new heading's cosine and sine
    are those given rotated by the turn dth (angle addition, with :func:`flockpipe.trig.cos_sin`
    of the small dth): a few multiplications instead of libm's cos and sin of theta + dth,
    equal to them within a few units in the last place per step (a kernel that carries them
    over 2400 steps drifts by about 1e-14 from cos and sin of its heading).
    """
    cd, sd = cos_sin(turn(vl, vr, axle, dt)[1])
    return arc_turned(x, y, theta, cos_th, sin_th, vl, vr, axle, dt, cd, sd)


@nb.njit(inline="always")
def turn(vl, vr, axle, dt):
    """Turn rate omega = (v_r - v_l) / L and heading change dth = omega dt of one period."""
    omega = (vr - vl) / axle
    return omega, omega * dt


@nb.njit(inline="always")
def arc_turned(x, y, theta, cos_th, sin_th, vl, vr, axle, dt, cd, sd):
    """:func:`diff_drive_arc` given cd, sd = cos, sin of the turn dth (:func:`turn`): branch-free
    once inlined, so a loop over robots that has the cosines and sines is vectorised."""
    v = 0.5 * (vl + vr)
    omega, dth = turn(vl, vr, axle, dt)
    th1 = theta + dth
    c1 = cos_th * cd - sin_th * sd
    s1 = sin_th * cd + cos_th * sd
    if abs(dth) < 1e-9:
        # the arc to second order (exact as omega -> 0): a chord along the mid heading, whose
        # cosine and sine are those of theta rotated by dth / 2 (cos = 1, sin = dth / 2 here)
        h = 0.5 * dth
        step = v * dt
        return x + step * (cos_th - h * sin_th), y + step * (sin_th + h * cos_th), th1, c1, s1
    r = v / omega
    return x + r * (s1 - sin_th), y - r * (c1 - cos_th), th1, c1, s1


@nb.njit(inline="always")
def wrap_angle(a):
    """Angle wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi
