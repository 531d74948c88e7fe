"""THE flocking controller, shared by every spatial model (sub-uM, uM-A, uM-R).

Per robot and control period T (docs/scenario.md, Controller):

1. flocking vector ``F = (1/N_seen) sum_j u(z_j) e_j`` with the pairwise control law
   ``u(z) = 1 - D^7 / z^7`` (eq. 2, the derivative of the potential of eq. 1), z clamped below
   at ``z_min`` (the robot diameter) so that u stays finite;
2. migration vector ``M = k_mig v_ref(t) + k_nav s(p_ref(t) - p_i)``, the navigational feedback
   of Olfati-Saber (2006, the gamma-agent term of his Algorithm 2) with velocity feed-forward,
   ``s(e) = e / sqrt(1 + |e|^2)`` bounded by 1, in the common frame, then rotated into the robot
   frame (each robot knows its pose); ``k_nav = 0`` is the velocity-only form;
3. target ``X = F + M``, converted to wheel speeds of a differential drive with
   curvature-preserving saturation, or, without kinematics, to a holonomic velocity.

All functions are numba-jitted so that the models' kernels call this very code.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

if TYPE_CHECKING:
    from flockpipe.scenario import Scenario


class Gains(NamedTuple):
    """The controller's numbers, as every model's kernels read them (:func:`gains`), SI units."""

    D: float  # desired inter-robot distance of eq. 2 [m]
    z_min: float  # lower clamp of z in u(z), the robot diameter [m]
    k_u: float  # forward gain K_u [m/s per unit of |X|]
    k_w: float  # angular gain K_w [rad/s per rad]
    k_mig: float  # migration gain on the reference velocity [1/(m/s)]
    k_nav: float  # navigational feedback gain on s(p_ref - p) (0: velocity-only migration)
    axle: float  # distance between the wheels L [m]
    v_max: float  # wheel speed limit [m/s]


def gains(scenario: Scenario) -> Gains:
    """The scenario's :class:`Gains`: its controller's, and its robot's axle and speed limit."""
    c, r = scenario.controller, scenario.robot
    return Gains(c.D, c.z_min, c.k_u, c.k_w, c.k_mig, c.k_nav, r.axle_length, r.max_wheel_speed)


@nb.njit(inline="always")
def potential(z, D):
    """Potential psi(z) = D^7 / (6 z^6) + z (eq. 1), minimal at z = D."""
    return D**7 / (6.0 * z**6) + z


@nb.njit(inline="always")
def action(z, D, z_min):
    """Pairwise control law u(z) = 1 - D^7 / z^7 (eq. 2); z is clamped below at z_min."""
    if z < z_min:
        z = z_min
    r = D / z
    r2 = r * r
    return 1.0 - r2 * r2 * r2 * r


@nb.njit
def flocking_vector(rx, ry, n, D, z_min):
    """F = (1/N_seen) sum_j u(z_j) r_j / z_j over the first n sensed relative positions.

    ``rx, ry`` are neighbour positions relative to the robot, in any frame; F is returned in the
    same frame. No neighbour (n = 0) gives F = 0. A neighbour at z = 0 has no bearing: it is
    skipped in the sum but still counted in N_seen (its direction is undefined, not its presence).
    """
    fx = 0.0
    fy = 0.0
    if n == 0:
        return fx, fy
    for j in range(n):
        tx, ty = flocking_term(rx[j], ry[j], math.sqrt(rx[j] * rx[j] + ry[j] * ry[j]), D, z_min)
        fx += tx
        fy += ty
    return fx / n, fy / n


@nb.njit(inline="always")
def flocking_term(rx, ry, z, D, z_min):
    """One neighbour's term u(z) r / z of the flocking vector, r = (rx, ry) sensed at range z.

    z is |r|, passed in because a caller often knows it without a square root. z = 0 (no
    bearing) gives a zero term. With z_c = max(z, z_min) (the clamp of :func:`action`),
    u(z_c) / z = (z_c^7 - D^7) / (z_c^7 z): one division instead of two (D / z_c, then u / z),
    which is what bounds a vectorised pass over readings.
    """
    if z > 0.0:
        zc = max(z, z_min)
        zc2 = zc * zc
        p7 = zc2 * zc2 * zc2 * zc
        d2 = D * D
        g = (p7 - d2 * d2 * d2 * D) / (p7 * z)
        return g * rx, g * ry
    return 0.0, 0.0


@nb.njit(inline="always")
def to_body_frame(vx, vy, theta):
    """Rotate a common-frame vector into the frame of a robot with heading theta."""
    c = math.cos(theta)
    s = math.sin(theta)
    return c * vx + s * vy, -s * vx + c * vy


@nb.njit(inline="always")
def bounded(ex, ey):
    """s(e) = e / sqrt(1 + |e|^2), the bounded error of the navigational feedback (|s| < 1)."""
    f = 1.0 / math.sqrt(1.0 + ex * ex + ey * ey)
    return ex * f, ey * f


@nb.njit(inline="always")
def migration_vector(x, y, ref, k_mig, k_nav):
    """M = k_mig v_ref(t) + k_nav s(p_ref(t) - p_i) in the common frame, for a robot at (x, y).

    ``ref`` is (v_ref x, v_ref y, p_ref x, p_ref y) at the step's time
    (:func:`flockpipe.scenario.reference_state`). With k_nav = 0 this is k_mig v_ref to the
    last bit (the feedback term adds a signed zero).
    """
    vrx, vry, prx, pry = ref
    sx, sy = bounded(prx - x, pry - y)
    return k_mig * vrx + k_nav * sx, k_mig * vry + k_nav * sy


@nb.njit(inline="always")
def wheel_speeds(xx, xy, k_u, k_w, axle, v_max):
    """Differential-drive conversion of a body-frame target X (docs/scenario.md, Controller).

    alpha = atan2(X_y, X_x), v = K_u |X| cos(alpha), omega = K_w alpha,
    v_l,r = v -+ omega L / 2; if a wheel exceeds v_max both are scaled by the same factor,
    which keeps the curvature omega / v of the commanded arc. |X| cos(alpha) is X_x itself,
    which is how v is computed (no hypot, no cosine). A zero target (no neighbour and no
    migration) gives alpha = 0, so the robot rests: atan2 of signed zeros is +-pi for
    X = (-0, +-0), which a robot heading into the third quadrant gets from rotating F + M = 0.
    """
    return wheel_speeds_at(xx, target_bearing(xx, xy), k_u, k_w, axle, v_max)


@nb.njit(inline="always")
def target_bearing(xx, xy):
    """alpha = atan2(X_y, X_x) of a body-frame target, 0 for X = 0 (see :func:`wheel_speeds`)."""
    return math.atan2(xy, xx) if xx != 0.0 or xy != 0.0 else 0.0


@nb.njit(inline="always")
def wheel_speeds_at(xx, alpha, k_u, k_w, axle, v_max):
    """:func:`wheel_speeds` given the target's bearing alpha: branch-free, so a loop over robots
    that has their bearings is vectorised (atan2, a libm call, is not)."""
    v = k_u * xx
    omega = k_w * alpha
    vl = v - 0.5 * omega * axle
    vr = v + 0.5 * omega * axle
    m = max(abs(vl), abs(vr))
    if m > v_max:
        f = v_max / m
        vl *= f
        vr *= f
    return vl, vr


@nb.njit(inline="always")
def holonomic_velocity(xx, xy, k_u, v_max):
    """Velocity K_u X of a holonomic point robot, norm capped at v_max (uM-A without kinematics)."""
    vx = k_u * xx
    vy = k_u * xy
    speed = math.hypot(vx, vy)
    if speed > v_max:
        f = v_max / speed
        vx *= f
        vy *= f
    return vx, vy


@nb.njit(inline="always")
def target_vector(rx, ry, n, theta, mx, my, D, z_min):
    """Target X = F + M in the robot frame, from neighbour readings in that frame and the
    common-frame migration vector M (:func:`migration_vector`)."""
    fx, fy = flocking_vector(rx, ry, n, D, z_min)
    bx, by = to_body_frame(mx, my, theta)
    return fx + bx, fy + by


@nb.njit(inline="always")
def body_target(fx, fy, cos_th, sin_th, mx, my):
    """Target X = F + M in the robot frame from a common-frame flocking vector F.

    The flocking vector is linear in the readings, so a model that senses in the common frame
    sums F there and rotates once per robot: X = R(-theta) (F + M), with the robot's
    cos(theta), sin(theta) and the common-frame migration vector M given.
    """
    wx = fx + mx
    wy = fy + my
    return cos_th * wx + sin_th * wy, -sin_th * wx + cos_th * wy


@nb.njit
def controller_step(rx, ry, n, theta, mx, my, D, z_min, k_u, k_w, axle, v_max):
    """One control period of one robot: body-frame sensed neighbours and the common-frame
    migration vector M -> wheel speeds (v_l, v_r)."""
    xx, xy = target_vector(rx, ry, n, theta, mx, my, D, z_min)
    return wheel_speeds(xx, xy, k_u, k_w, axle, v_max)


def action_np(z: np.ndarray, D: float, z_min: float) -> np.ndarray:
    """Vectorised u(z) for plots and tests (same law as :func:`action`)."""
    z = np.maximum(np.asarray(z, dtype=float), z_min)
    return 1.0 - (D / z) ** 7
