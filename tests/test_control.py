"""The shared controller: potential (eq. 1), u(z) (eq. 2), flocking vector, wheel conversion."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flockpipe.control import (
    action,
    action_np,
    body_target,
    bounded,
    controller_step,
    flocking_term,
    flocking_vector,
    holonomic_velocity,
    migration_vector,
    potential,
    target_bearing,
    target_vector,
    to_body_frame,
    wheel_speeds,
    wheel_speeds_at,
)
from flockpipe.kinematics import diff_drive_step
from flockpipe.models import absolute
from flockpipe.scenario import Scenario

D, ZMIN, AXLE, VMAX = 0.6, 0.14, 0.1054, 0.81


def test_action_zero_at_desired_distance():
    assert action(D, D, ZMIN) == pytest.approx(0.0, abs=1e-15)
    assert flocking_term(D, 0.0, D, D, ZMIN) == (0.0, 0.0)  # exactly, in the one-division form


@given(st.floats(1e-3, 3.0), st.floats(-math.pi, math.pi))
def test_flocking_term_is_u_of_z_over_z_times_r(z, b):
    """u(z) r / z with one division (clamp at z_min included) against eq. 2 as written."""
    rx, ry = z * math.cos(b), z * math.sin(b)
    tx, ty = flocking_term(rx, ry, z, D, ZMIN)
    g = action(z, D, ZMIN) / z
    # u = 1 - (D / z_c)^7 is a difference of two terms, so the float error of either form is
    # a few roundings of each term, not of u, which vanishes at z = D. One form rounds
    # z_c^7 and D^7 (six roundings each), their difference, the product p7 z and the
    # quotient; the other D / z_c, its seventh power (r^7 carries seven times the error of r
    # plus four products), 1 - r^7 and the quotient by z. Both then multiply by r_x (or r_y).
    # Each error of either is then at most about 16 eps (1 + (D / z_c)^7) |r_x| / z: an
    # absolute part (the 1 of u) plus a part relative to (D / z_c)^7.
    term = (1.0 + (D / max(z, ZMIN)) ** 7) / z
    tol = 32 * np.finfo(float).eps * term
    assert abs(tx - g * rx) <= tol * abs(rx) and abs(ty - g * ry) <= tol * abs(ry)


@given(st.floats(min_value=0.15, max_value=0.599))
def test_action_repulsive_inside(z):
    assert action(z, D, ZMIN) < 0.0


@given(st.floats(min_value=0.601, max_value=10.0))
def test_action_attractive_outside(z):
    assert 0.0 < action(z, D, ZMIN) < 1.0


def test_action_is_derivative_of_potential():
    z = np.linspace(0.3, 1.5, 50)
    h = 1e-6
    numeric = (np.array([potential(v + h, D) - potential(v - h, D) for v in z])) / (2 * h)
    assert np.allclose(numeric, action_np(z, D, ZMIN), atol=1e-5)
    # the potential is minimal at D
    assert np.argmin([potential(v, D) for v in z]) == np.argmin(np.abs(z - D))


def test_action_clamped_below_z_min():
    assert action(0.01, D, ZMIN) == action(ZMIN, D, ZMIN)
    assert math.isfinite(action(0.0, D, ZMIN))


def test_flocking_vector_hand_computed():
    # one neighbour ahead at 1.2 m: F = u(1.2) * [1, 0]; one behind at 0.3 m: u(0.3) * [-1, 0]
    rx = np.array([1.2, -0.3])
    ry = np.array([0.0, 0.0])
    fx, fy = flocking_vector(rx, ry, 2, D, ZMIN)
    expected = (action(1.2, D, ZMIN) - action(0.3, D, ZMIN)) / 2
    assert fx == pytest.approx(expected)
    assert fy == pytest.approx(0.0)


def test_flocking_vector_no_neighbour_is_zero():
    assert flocking_vector(np.zeros(3), np.zeros(3), 0, D, ZMIN) == (0.0, 0.0)


def test_flocking_vector_symmetric_neighbours_cancel():
    ang = np.linspace(0, 2 * np.pi, 7)[:-1]
    fx, fy = flocking_vector(0.9 * np.cos(ang), 0.9 * np.sin(ang), 6, D, ZMIN)
    assert abs(fx) < 1e-12 and abs(fy) < 1e-12


def test_migration_target_in_body_frame():
    # reference moves along +y; a robot facing +y, alone, sees the target straight ahead
    mx, my = migration_vector(0.0, 0.0, (0.0, 0.1, 0.0, 0.0), 2.0, 0.0)
    assert (mx, my) == (0.0, pytest.approx(0.2))
    xx, xy = target_vector(np.zeros(1), np.zeros(1), 0, math.pi / 2, mx, my, D, ZMIN)
    assert xx == pytest.approx(0.2) and xy == pytest.approx(0.0, abs=1e-12)


def test_navigational_feedback_hand_computed():
    """M = k_mig v_ref + k_nav s(p_ref - p), s(e) = e / sqrt(1 + |e|^2): a robot 3 m west and
    4 m south of the reference (|e| = 5) is pulled by k_nav (3, 4) / sqrt(26)."""
    mx, my = migration_vector(-3.0, -4.0, (0.1, -0.2, 0.0, 0.0), 2.0, 0.5)
    assert mx == pytest.approx(0.2 + 0.5 * 3 / math.sqrt(26), rel=1e-15)
    assert my == pytest.approx(-0.4 + 0.5 * 4 / math.sqrt(26), rel=1e-15)
    assert bounded(0.0, 0.0) == (0.0, 0.0)


@given(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6))
def test_navigational_error_is_bounded_and_points_at_the_reference(ex, ey):
    sx, sy = bounded(ex, ey)
    assert math.hypot(sx, sy) < 1.0
    assert sx * ex >= 0.0 and sy * ey >= 0.0  # same direction as e,
    assert sx * ey == pytest.approx(sy * ex, rel=1e-12, abs=1e-12)  # and parallel to it


@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-1, 1), st.floats(-1, 1))
def test_k_nav_zero_is_the_velocity_only_form_to_the_last_bit(x, y, vx, vy):
    assert migration_vector(x, y, (vx, vy, 1.5, -0.5), 2.0, 0.0) == (2.0 * vx, 2.0 * vy)


def test_wheel_speeds_straight_and_turning():
    vl, vr = wheel_speeds(0.5, 0.0, 0.6, 2.0, AXLE, VMAX)
    assert vl == pytest.approx(0.3) and vr == pytest.approx(0.3)
    vl, vr = wheel_speeds(0.0, 0.1, 0.6, 2.0, AXLE, VMAX)  # target to the left: turn in place
    assert vl == pytest.approx(-vr, abs=1e-12) and vr > 0


@given(st.floats(-50, 50), st.floats(-50, 50))
def test_wheel_saturation_preserves_curvature(xx, xy):
    if math.hypot(xx, xy) < 1e-6:
        return
    k_u, k_w = 0.6, 2.0
    vl, vr = wheel_speeds(xx, xy, k_u, k_w, AXLE, VMAX)
    assert max(abs(vl), abs(vr)) <= VMAX + 1e-12
    alpha = math.atan2(xy, xx)
    v = k_u * math.hypot(xx, xy) * math.cos(alpha)
    omega = k_w * alpha
    raw_l, raw_r = v - omega * AXLE / 2, v + omega * AXLE / 2
    # same direction in the (v_l, v_r) plane: the commanded arc's curvature is unchanged
    assert vl * raw_r - vr * raw_l == pytest.approx(0.0, abs=1e-9)
    assert vl * raw_l + vr * raw_r >= 0.0


def test_holonomic_velocity_capped():
    vx, vy = holonomic_velocity(10.0, 10.0, 0.6, VMAX)
    assert math.hypot(vx, vy) == pytest.approx(VMAX)
    assert vx == pytest.approx(vy)


def test_straight_drive_covers_v_t():
    x, y, th = 0.0, 0.0, 0.3
    for _ in range(100):
        x, y, th = diff_drive_step(x, y, th, 0.2, 0.2, AXLE, 0.05)
    assert math.hypot(x, y) == pytest.approx(0.2 * 5.0, rel=1e-12)
    assert th == 0.3 and math.atan2(y, x) == pytest.approx(0.3)


def test_turning_follows_the_arc():
    # v = 0.1, omega = 0.5 rad/s for 2 pi / omega: back to the start, heading advanced by 2 pi
    vl, vr = 0.1 - 0.25 * AXLE, 0.1 + 0.25 * AXLE
    x = y = th = 0.0
    steps = 1000
    dt = (2 * math.pi / 0.5) / steps
    for _ in range(steps):
        x, y, th = diff_drive_step(x, y, th, vl, vr, AXLE, dt)
    assert abs(x) < 1e-9 and abs(y) < 1e-9
    assert th == pytest.approx(2 * math.pi)


def test_um_a_controller_is_controller_step():
    """uM-A sums the flocking vector F in the common frame and rotates F + M into the body
    frame once (``body_target``, then ``target_bearing`` and ``wheel_speeds_at`` in
    absolute.move_block, ``wheel_speeds`` in absolute._robot_move); sub-uM and uM-R rotate each
    reading into the body frame and call ``controller_step``. Both give the same wheel speeds,
    and _robot_move the same new pose as a differential drive at controller_step's speeds, to
    rounding: for random readings, poses, reference states and nonzero k_mig and k_nav.
    (tests/test_absolute.py ties move_block's passes to _robot_move, to the last bit.)"""
    rng = np.random.default_rng(11)
    for case in range(300):
        k_mig, k_nav = rng.uniform(0.2, 3.0), rng.uniform(0.05, 1.5)
        k_u, k_w = rng.uniform(0.1, 1.5), rng.uniform(0.5, 8.0)
        scen = Scenario().with_(k_mig=k_mig, k_nav=k_nav, k_u=k_u, k_w=k_w, motor_gain=0.8)
        prm = absolute.kernel_params(scen)
        g = prm.gains
        n = case % 13  # 0 to 12 readings, some closer than z_min
        dx, dy = rng.uniform(-2.5, 2.5, (2, n))
        x, y = rng.uniform(-3.0, 3.0, 2)
        th = rng.uniform(-math.pi, math.pi)
        c, s = math.cos(th), math.sin(th)
        ref = tuple(rng.uniform(-2.0, 2.0, 4))  # (v_ref x, v_ref y, p_ref x, p_ref y)
        # uM-A: F in the common frame, one rotation of F + M
        fx, fy = flocking_vector(dx, dy, n, g.D, g.z_min)
        mx, my = migration_vector(x, y, ref, g.k_mig, g.k_nav)
        xx, xy = body_target(fx, fy, c, s, mx, my)
        got = wheel_speeds_at(xx, target_bearing(xx, xy), k_u, k_w, g.axle, g.v_max)
        # sub-uM and uM-R: readings in the body frame, controller_step
        bx = np.empty(n)
        by = np.empty(n)
        for j in range(n):
            bx[j], by[j] = to_body_frame(dx[j], dy[j], th)
        want = controller_step(bx, by, n, th, mx, my, g.D, g.z_min, k_u, k_w, g.axle, g.v_max)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15, err_msg=f"case {case}")
        assert wheel_speeds(xx, xy, k_u, k_w, g.axle, g.v_max) == got
        moved = absolute._robot_move.py_func(x, y, th, c, s, fx, fy, True, ref, prm)
        vl, vr = want
        gain = prm.motor_gain
        pose = diff_drive_step(x, y, th, gain * vl, gain * vr, g.axle, prm.dt)
        np.testing.assert_allclose(moved[:3], pose, rtol=1e-12, atol=1e-14, err_msg=f"{case}")


def test_controller_step_drives_towards_far_neighbour():
    vl, vr = controller_step(
        np.array([1.0]), np.array([0.0]), 1, 0.0, 0.0, 0.0, D, ZMIN, 0.6, 2.0, AXLE, VMAX
    )
    assert vl > 0 and vr > 0 and vl == pytest.approx(vr)


@given(st.floats(-0.5, 0.5))
def test_cos_sin_polynomials_agree_with_libm(a):
    from flockpipe.trig import cos_sin

    c, s = cos_sin(a)
    assert abs(c - math.cos(a)) <= 2.3e-16 and abs(s - math.sin(a)) <= 2.3e-16


def test_cos_sin_beyond_the_polynomials_is_libm():
    from flockpipe.trig import SMALL_ANGLE, cos_sin

    for a in (SMALL_ANGLE + 1e-9, -0.9, 3.0, -40.0):
        assert cos_sin(a) == (math.cos(a), math.sin(a))


@given(st.floats(-5.0, 5.0), st.floats(-0.81, 0.81), st.floats(-0.81, 0.81), st.floats(-20.0, 20.0))
def test_arc_with_kept_cos_sin_is_the_arc(theta, vl, vr, x0):
    """diff_drive_arc (cos / sin of heading kept by the caller) moves like diff_drive_step,
    and the cos / sin it returns (by angle addition) are those of the new heading."""
    from flockpipe.kinematics import diff_drive_arc

    x1, y1, th1, c1, s1 = diff_drive_arc(
        x0, 1.0, theta, math.cos(theta), math.sin(theta), vl, vr, AXLE, 0.05
    )
    assert (x1, y1, th1) == diff_drive_step(x0, 1.0, theta, vl, vr, AXLE, 0.05)
    assert abs(c1 - math.cos(th1)) <= 7e-16 and abs(s1 - math.sin(th1)) <= 7e-16


def test_kept_cos_sin_stay_on_the_heading_over_a_long_run():
    """A kernel carries cos / sin of heading from arc to arc: after 10,000 turning periods
    they are still those of the accumulated heading, and of norm 1."""
    from flockpipe.kinematics import diff_drive_arc

    x, y, th, c, s = 0.0, 0.0, 0.3, math.cos(0.3), math.sin(0.3)
    rng = np.random.default_rng(2)
    for vl, vr in rng.uniform(-0.81, 0.81, size=(10_000, 2)):
        x, y, th, c, s = diff_drive_arc(x, y, th, c, s, vl, vr, AXLE, 0.05)
    assert abs(c - math.cos(th)) < 1e-12 and abs(s - math.sin(th)) < 1e-12
    assert abs(c * c + s * s - 1.0) < 1e-13


@pytest.mark.parametrize("xx, xy", [(0.0, 0.0), (-0.0, 0.0), (-0.0, -0.0), (0.0, -0.0)])
def test_zero_target_gives_zero_wheel_speeds(xx, xy):
    assert wheel_speeds(xx, xy, 0.6, 2.0, AXLE, VMAX) == (0.0, 0.0)
