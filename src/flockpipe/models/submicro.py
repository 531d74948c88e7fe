"""sub-uM, the submicroscopic ground truth: Khepera IVs in MuJoCo (Section 2; docs/scenario.md).

Each robot is a cylinder body on two wheels (hinge joints driven by velocity servos with a torque
limit) and two frictionless casters, on an unbounded plane; robot bodies collide with each other.
Every control period T the range-and-bearing board (:func:`flockpipe.sensing.board_readings`:
range-proportional noise, bearing noise, message loss with last-reading hold and expiry) feeds the
shared controller (:func:`flockpipe.control.controller_step`); the wheel set-points then ramp
towards the commanded speeds at the wheel angular acceleration limit every physics step, like the
Khepera firmware.

``mode="kin"`` is the paper's "sub-uM (kin)": the same board, controller and acceleration-limited
wheel set-points, but poses are integrated from the set-points with
:func:`flockpipe.kinematics.diff_drive_step` at the physics timestep, without MuJoCo and without
contact dynamics (ideal motors, no slip, no collisions).

Besides metrics and trajectories every run keeps a per-period log for calibrating uM-A
(:mod:`flockpipe.calibration.motor`): sums over robots of commanded vs realised wheel displacement
and of the realised sensor errors.
"""

from __future__ import annotations

import functools
import math
import multiprocessing
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from typing import Any, NamedTuple

import numba as nb
import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.control import Gains, controller_step, gains, migration_vector
from flockpipe.io import register_schema
from flockpipe.kinematics import diff_drive_step, wrap_angle
from flockpipe.metrics import check_ks, flock_metrics, pairwise_d2
from flockpipe.models.base import Result, Runs, provenance, result, with_run_fields
from flockpipe.registry import names_by_option
from flockpipe.rng import kernel_states
from flockpipe.scenario import Robot, Scenario, initial_poses, reference_state
from flockpipe.sensing import board_readings, board_state, reading_errors

MODES = names_by_option(__name__, "mode")  # {"full": "submicro", "kin": "submicro-kin"}

# Per-period log of a run (one row per control period k = 0 .. k_max - 1), summed over robots:
# motor columns compare the wheel displacement c commanded at k (v_l,r T) with the one realised d
# by k + 1 (count, sum c, sum d, sum cd, sum c^2, sum d^2, over both wheels); sensor columns sum
# the realised errors of the readings used at k (see flockpipe.sensing.reading_errors).
LOG_KIND = "submicro_log"
LOG_COLUMNS = (
    "motor_n",
    "motor_c",
    "motor_d",
    "motor_cd",
    "motor_cc",
    "motor_dd",
    "sensor_n",
    "range_e",
    "range_e2",
    "bearing_e",
    "bearing_e2",
)
_SENSOR = LOG_COLUMNS.index("sensor_n")
register_schema(
    LOG_KIND, {"run": pa.int32(), "step": pa.int32(), **{c: pa.float64() for c in LOG_COLUMNS}}
)


class _Params(NamedTuple):
    """Constants of one run, passed to the numba kernels in one piece (SI units)."""

    gains: Gains  # the controller's numbers (flockpipe.control.gains)
    dt: float  # control period T [s]
    n_sub: int  # physics steps per control period
    traj_code: int  # reference trajectory: 0 static, 1 figure eight
    amp: float  # A of the figure eight [m]
    period: float  # P of the figure eight [s]
    wheel_radius: float  # [m]
    max_step: float  # wheel set-point change per physics step [rad/s]
    range2: float  # squared sensing range R_w^2 [m^2]
    sig_r: float  # the board's range noise sigma, a fraction of the range
    sig_b: float  # the board's bearing noise sigma [rad]
    p_loss: float  # probability that a message is lost
    max_missed: int  # periods a missed neighbour's last reading is held
    eps: float  # half-width of the zone D -+ eps of M_d,k (eq. 4) [m]


def _params(s: Scenario, physics_timestep: float) -> _Params:
    n_sub = round(s.dt / physics_timestep)
    if n_sub < 1 or abs(n_sub * physics_timestep - s.dt) > 1e-9:
        raise ValueError(
            f"control period {s.dt} s is not a multiple of the physics timestep "
            f"{physics_timestep} s"
        )
    r, se = s.robot, s.sensing
    return _Params(
        gains(s),
        s.dt,
        n_sub,
        s.trajectory.code,
        s.trajectory.amplitude,
        s.trajectory.period,
        r.wheel_radius,
        r.max_wheel_acceleration * physics_timestep,
        se.range**2,
        se.board_range_noise,
        se.board_bearing_noise,
        se.board_loss_probability,
        se.board_max_missed,
        s.eps,
    )


class _Work(NamedTuple):
    """Scratch and state arrays of one run: poses, distances, commands, board state."""

    x: np.ndarray
    y: np.ndarray
    th: np.ndarray
    d2: np.ndarray
    buf: np.ndarray
    pose_prev: np.ndarray
    cmd: np.ndarray
    setpoint: np.ndarray
    held_x: np.ndarray
    held_y: np.ndarray
    missed: np.ndarray
    rx: np.ndarray
    ry: np.ndarray
    idx: np.ndarray


def _work(pose0: np.ndarray, ks: np.ndarray) -> _Work:
    """Fresh work arrays for a run from initial poses (N, 3): robots at rest, board empty."""
    n = pose0.shape[0]
    held_x, held_y, missed = board_state(n)
    return _Work(
        pose0[:, 0].copy(), pose0[:, 1].copy(), pose0[:, 2].copy(), np.empty((n, n)),
        np.empty(max(int(ks[-1]), 1) if ks.size else 1), np.empty((n, 3)), np.zeros((n, 2)),
        np.zeros(2 * n), held_x, held_y, missed, np.empty(n), np.empty(n),
        np.empty(n, dtype=np.int64),
    )  # fmt: skip


# --- MJCF ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Physics:
    """MuJoCo settings of sub-uM (config ``submicro``): timestep, friction, motors, contacts."""

    timestep: float = 0.00625
    floor_friction: float = 1.0
    wheel_kv: float = 0.05
    wheel_torque: float = 0.05
    contact_timeconst: float = 0.0125


def mjcf(robot: Robot, poses: np.ndarray, physics: Physics) -> str:
    """MJCF of N Khepera IVs at ``poses`` (N, 3) on an unbounded plane (docs/scenario.md, Robot).

    Wheels (left at +y, right at -y) are hinge joints driven by velocity actuators of gain
    ``physics.wheel_kv`` [N m s/rad], torques limited to +-``wheel_torque`` [N m]. Casters are
    frictionless (condim 1, ``priority`` over the floor) and lifted ``caster_lift`` so the wheels
    carry the weight; the shell's bottom is at the casters' centre height. Robot bodies collide
    only with each other (contype/conaffinity 2), wheels and casters only with the floor (1).
    A wheel's collision shape is a sphere of the wheel radius: for the 3 mm wide Khepera wheel it
    has the same contact point and rolling radius as a cylinder, with one contact instead of two
    (20 % less physics time). Friction cones are elliptic: pyramidal ones are anisotropic, and a
    robot driving straight at a heading off the axes yawed. Contacts have the solref time
    constant ``contact_timeconst``, critically damped (MuJoCo raises it to 2 timesteps).
    """
    r = robot
    ph = physics
    body_z = r.caster_radius + r.caster_lift + 0.5 * r.body_height - r.wheel_radius
    caster_z = r.caster_radius + r.caster_lift - r.wheel_radius
    half = 0.5 * r.axle_length
    bodies = []
    for i, (x, y, th) in enumerate(np.asarray(poses, dtype=float)):
        bodies.append(f"""
    <body name="r{i}" pos="{x:.9g} {y:.9g} {r.wheel_radius:.9g}" euler="0 0 {th:.12g}">
      <freejoint/>
      <geom class="shell" pos="0 0 {body_z:.9g}"/>
      <geom class="caster" pos="{r.caster_offset:.9g} 0 {caster_z:.9g}"/>
      <geom class="caster" pos="{-r.caster_offset:.9g} 0 {caster_z:.9g}"/>
      <body pos="0 {half:.9g} 0"><joint name="jl{i}" class="wheel"/><geom class="wheel"/></body>
      <body pos="0 {-half:.9g} 0"><joint name="jr{i}" class="wheel"/><geom class="wheel"/></body>
    </body>""")
    motors = "".join(
        f'\n    <velocity class="motor" joint="jl{i}"/><velocity class="motor" joint="jr{i}"/>'
        for i in range(len(bodies))
    )
    return f"""<mujoco model="khepera-flock">
  <compiler angle="radian"/>
  <option timestep="{ph.timestep:.9g}" integrator="implicitfast" cone="elliptic"
          iterations="20" ls_iterations="8"/>
  <default>
    <geom contype="0" conaffinity="0" condim="3" solref="{ph.contact_timeconst:.9g} 1"
          friction="{ph.floor_friction:.9g} 0.005 0.0001"/>
    <default class="shell">
      <geom type="cylinder" size="{r.body_radius:.9g} {0.5 * r.body_height:.9g}"
            mass="{r.body_mass:.9g}" contype="2" conaffinity="2" condim="1" friction="0 0 0"/>
    </default>
    <default class="caster">
      <geom type="sphere" size="{r.caster_radius:.9g}" mass="0" conaffinity="1" condim="1"
            friction="0 0 0" priority="1"/>
    </default>
    <default class="wheel">
      <joint type="hinge" axis="0 1 0"/>
      <geom type="sphere" size="{r.wheel_radius:.9g}" mass="{r.wheel_mass:.9g}" conaffinity="1"/>
    </default>
    <default class="motor">
      <velocity kv="{ph.wheel_kv:.9g}" forcelimited="true"
                forcerange="{-ph.wheel_torque:.9g} {ph.wheel_torque:.9g}"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="1"/>{"".join(bodies)}
  </worldbody>
  <actuator>{motors}
  </actuator>
</mujoco>
"""


# --- numba kernels shared by both modes ----------------------------------------------------------


@nb.njit(cache=True)
def _observe(step, w, ks, p, mc, md, pose_out, record, log):
    """Metrics at step k (eqs. 3, 4, true distances), trajectory, motor log of period k-1."""
    x, y, th, prev = w.x, w.y, w.th, w.pose_prev
    pairwise_d2(x, y, w.d2)
    if ks.size:
        flock_metrics(w.d2, ks, p.gains.D, p.eps, w.buf, mc[step], md[step])
    if record:
        pose_out[step, :, 0] = x
        pose_out[step, :, 1] = y
        pose_out[step, :, 2] = th
    if step > 0:
        row = log[step - 1]
        half = 0.5 * p.gains.axle
        for i in range(x.size):
            dth = wrap_angle(th[i] - prev[i, 2])
            mid = prev[i, 2] + 0.5 * dth
            ds = (x[i] - prev[i, 0]) * math.cos(mid) + (y[i] - prev[i, 1]) * math.sin(mid)
            for c, d in (
                (w.cmd[i, 0] * p.dt, ds - half * dth),
                (w.cmd[i, 1] * p.dt, ds + half * dth),
            ):
                row[0] += 1.0
                row[1] += c
                row[2] += d
                row[3] += c * d
                row[4] += c * c
                row[5] += d * d
    prev[:, 0] = x
    prev[:, 1] = y
    prev[:, 2] = th


@nb.njit(cache=True)
def _control(step, w, p, state, log_row):
    """Board readings and the shared controller for every robot: commanded wheel speeds (m/s)."""
    x, y, th, g = w.x, w.y, w.th, p.gains
    ref = reference_state(step * p.dt, p.traj_code, p.amp, p.period)
    for i in range(x.size):
        n = board_readings(
            x,
            y,
            th,
            i,
            p.range2,
            p.sig_r,
            p.sig_b,
            p.p_loss,
            p.max_missed,
            w.held_x[i],
            w.held_y[i],
            w.missed[i],
            state,
            w.rx,
            w.ry,
            w.idx,
        )
        reading_errors(x, y, th, i, w.rx, w.ry, w.idx, n, log_row[_SENSOR:])
        mx, my = migration_vector(x[i], y[i], ref, g.k_mig, g.k_nav)
        w.cmd[i, 0], w.cmd[i, 1] = controller_step(
            w.rx, w.ry, n, th[i], mx, my, g.D, g.z_min, g.k_u, g.k_w, g.axle, g.v_max
        )


@nb.njit(cache=True)
def _ramp(setpoint, cmd, wheel_radius, max_step):
    """Move wheel set-points (rad/s, order l0, r0, l1, ...) towards the commands by <= max_step."""
    for i in range(cmd.shape[0]):
        for w in range(2):
            target = cmd[i, w] / wheel_radius
            delta = target - setpoint[2 * i + w]
            if delta > max_step:
                delta = max_step
            elif delta < -max_step:
                delta = -max_step
            setpoint[2 * i + w] += delta


@nb.njit(cache=True)
def _qpos_poses(qpos, qadr, x, y, th):
    """Planar poses (x, y, yaw) of the robots from their free-joint qpos (position, quaternion)."""
    for i in range(x.size):
        a = qadr[i]
        x[i] = qpos[a]
        y[i] = qpos[a + 1]
        qw, qx, qy, qz = qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]
        th[i] = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


@nb.njit(cache=True)
def _period_full(step, qpos, qadr, w, ks, p, mc, md, pose_out, record, log, state):
    """One control step of the MuJoCo mode: poses from qpos, observe, then sense and control."""
    _qpos_poses(qpos, qadr, w.x, w.y, w.th)
    _observe(step, w, ks, p, mc, md, pose_out, record, log)
    if step < log.shape[0]:
        _control(step, w, p, state, log[step])


@nb.njit(cache=True)
def _run_kin(w, state, n_steps, p, ks, mc, md, pose_out, record, log):
    """One run of sub-uM (kin): board, controller, ramped wheels; poses by exact arc integration."""
    for step in range(n_steps + 1):
        _observe(step, w, ks, p, mc, md, pose_out, record, log)
        if step == n_steps:
            break
        _control(step, w, p, state, log[step])
        _kin_advance(w.x, w.y, w.th, w.setpoint, w.cmd, p)


@nb.njit(cache=True)
def _kin_advance(x, y, th, setpoint, cmd, p):
    """One control period of the kinematic mode: ramped set-points are the realised wheel speeds."""
    h = p.dt / p.n_sub
    for _ in range(p.n_sub):
        _ramp(setpoint, cmd, p.wheel_radius, p.max_step)
        for i in range(x.size):
            vl = setpoint[2 * i] * p.wheel_radius
            vr = setpoint[2 * i + 1] * p.wheel_radius
            x[i], y[i], th[i] = diff_drive_step(x[i], y[i], th[i], vl, vr, p.gains.axle, h)


# --- runs ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Job:
    """Everything one run needs (picklable, so runs can go to worker processes)."""

    mode: str
    scenario: Scenario
    pose0: np.ndarray
    state: np.ndarray
    ks: np.ndarray
    record: bool
    physics: Physics
    native_step: bool = True


def _run_one(job: _Job):
    """Run one job: (mc, md, poses or None, log) of shapes (S+1, K) twice, (S+1, N, 3), (S, C)."""
    mc, md, poses, log, _ = _execute(job)
    return mc, md, poses, log


def _execute(job: _Job):
    """:func:`_run_one`, plus the MuJoCo data of the run (None in the kinematic mode)."""
    s = job.scenario
    n = job.pose0.shape[0]
    steps = s.n_steps
    p = _params(s, job.physics.timestep)
    mc = np.full((steps + 1, job.ks.size), np.nan)
    md = np.full((steps + 1, job.ks.size), np.nan)
    poses = np.empty((steps + 1 if job.record else 1, n, 3))
    log = np.zeros((steps, len(LOG_COLUMNS)))
    state = job.state.copy()
    w = _work(job.pose0, job.ks)
    data = None
    if job.mode == "kin":
        _run_kin(w, state, steps, p, job.ks, mc, md, poses, job.record, log)
    else:
        data = _run_full(job, p, w, state, mc, md, poses, log)
    return mc, md, (poses if job.record else None), log, data


def _run_full(job: _Job, p: _Params, w: _Work, state, mc, md, poses, log) -> None:
    """MuJoCo mode: the whole run in one jitted loop that calls MuJoCo's C ``mj_step`` itself
    (:func:`native_runner`), or, where MuJoCo's library cannot be loaded, a Python loop over
    the same kernels and ``mujoco.mj_step`` (identical numbers, slower for small flocks).
    Returns the MuJoCo data after the run (its timers are read by :func:`physics_share`)."""
    model, data, qadr = _physics(job.scenario.robot, job.pose0, job.physics)
    args = (qadr, w, job.ks, p, mc, md, poses, job.record, log, state)
    runner = native_runner() if job.native_step else None
    if runner is not None:
        runner(model._address, data._address, data.qpos, data.ctrl, *args)
        return data
    for step in range(log.shape[0] + 1):
        _period_full(step, data.qpos, *args)
        if step == log.shape[0]:
            break
        _mujoco_advance(model, data, w.cmd, p)
    return data


def physics_share(scenario: Scenario, n_robots: int, seed: int, physics: Physics | None = None):
    """Where one run of the MuJoCo mode spends its time: (wall seconds of the run, seconds in
    ``mj_step`` by MuJoCo's own timer). The rest is the board sensor, the shared controller,
    the metrics and the motor ramps, which the jitted loop interleaves with the physics steps
    (a Python profiler cannot see inside it). Run 0 of ``seed``; JIT warmed up beforehand."""
    import time

    import mujoco

    if native_runner() is None:
        raise RuntimeError("MuJoCo's shared library was not found: no native stepping")
    physics = physics or Physics()
    ks = check_ks(scenario.ks, n_robots) if n_robots > 1 else np.zeros(0, np.int64)
    pose0 = initial_poses(seed, scenario.trajectory.kind, n_robots, 1, scenario.robot.diameter)[0]
    state = kernel_states(seed, "submicro", n_robots, scenario.trajectory.kind, n_runs=1)[0]
    job = _Job("full", scenario, pose0, state, ks, False, physics)
    _execute(replace(job, scenario=scenario.with_(n_steps=2)))  # compile
    t0 = time.perf_counter()
    data = _execute(job)[-1]
    wall = time.perf_counter() - t0
    return wall, float(data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)].duration)


def _mujoco_library():
    """MuJoCo's shared library from the installed ``mujoco`` package, or None."""
    import ctypes
    import glob
    import os

    import mujoco

    folder = os.path.dirname(mujoco.__file__)
    names = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
    for path in sorted(p for pattern in names for p in glob.glob(os.path.join(folder, pattern))):
        try:
            return ctypes.CDLL(path)
        except OSError:
            continue
    return None


@functools.lru_cache(maxsize=1)
def native_runner():
    """A jitted run loop of the MuJoCo mode that calls ``mj_step(const mjModel*, mjData*)`` of
    MuJoCo's C API directly, ``n_sub`` times a control period: no Python between physics steps
    (the Python loop costs more than MuJoCo's own step for small flocks). None if the library
    or its ``mj_step`` cannot be found. Compiled once per process (a function that calls a
    ctypes pointer cannot go to numba's cache); the kernels it calls are cached.
    """
    import ctypes

    lib = _mujoco_library()
    if lib is None or not hasattr(lib, "mj_step"):
        return None
    c_step = lib.mj_step
    c_step.argtypes = (ctypes.c_size_t, ctypes.c_size_t)  # the two pointers, as addresses
    c_step.restype = None

    @nb.njit
    def run(m_addr, d_addr, qpos, ctrl, qadr, w, ks, p, mc, md, pose_out, record, log, state):
        steps = log.shape[0]
        for step in range(steps + 1):
            _period_full(step, qpos, qadr, w, ks, p, mc, md, pose_out, record, log, state)
            if step == steps:
                break
            for _ in range(p.n_sub):
                _ramp(ctrl, w.cmd, p.wheel_radius, p.max_step)
                c_step(m_addr, d_addr)

    return run


def _physics(robot: Robot, poses: np.ndarray, physics: Physics):
    """MuJoCo model and data of N robots, and the qpos address of each robot's free joint."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(mjcf(robot, poses, physics))
    data = mujoco.MjData(model)
    free = np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    return model, data, np.ascontiguousarray(model.jnt_qposadr[free], dtype=np.int64)


def _mujoco_advance(model, data, cmd: np.ndarray, p: _Params) -> None:
    """One control period of the MuJoCo mode: ramp the actuator set-points, step the physics."""
    ctrl = data.ctrl
    step = _mj_step()
    for _ in range(p.n_sub):
        _ramp(ctrl, cmd, p.wheel_radius, p.max_step)
        step(model, data)


def _mj_step():
    import mujoco

    return mujoco.mj_step


def open_loop(
    scenario: Scenario,
    commands: np.ndarray,
    *,
    pose0=(0.0, 0.0, 0.0),
    mode: str = "full",
    physics: Physics | None = None,
) -> np.ndarray:
    """One robot driven by given wheel-speed commands (S, 2) [m/s], one row per control period.

    Same motors (ramped set-points, servos) as :func:`simulate` but no sensing or controller, for
    motor tests and the timestep convergence check. Returns the poses (S + 1, 3) at every period.
    """
    commands = np.asarray(commands, dtype=float)
    physics = physics or Physics()
    p = _params(scenario, physics.timestep)
    pose = np.asarray(pose0, dtype=float).reshape(1, 3)
    out = np.empty((commands.shape[0] + 1, 3))
    out[0] = pose
    x, y, th = pose[:, 0].copy(), pose[:, 1].copy(), pose[:, 2].copy()
    setpoint = np.zeros(2)
    if mode == "full":
        model, data, qadr = _physics(scenario.robot, pose, physics)
    for k, row in enumerate(commands):
        cmd = row.reshape(1, 2)
        if mode == "full":
            _mujoco_advance(model, data, cmd, p)
            _qpos_poses(data.qpos, qadr, x, y, th)
        else:
            _kin_advance(x, y, th, setpoint, cmd, p)
        out[k + 1] = (x[0], y[0], th[0])
    return out


def log_frame(logs: np.ndarray) -> pd.DataFrame:
    """Long per-period log table (columns run, step, LOG_COLUMNS) from an array (R, S, C)."""
    n_runs, n_steps, _ = logs.shape
    run, step = np.meshgrid(np.arange(n_runs), np.arange(n_steps), indexing="ij")
    frame = pd.DataFrame(
        {"run": run.ravel().astype(np.int32), "step": step.ravel().astype(np.int32)}
    )
    for c, col in enumerate(LOG_COLUMNS):
        frame[col] = logs[:, :, c].ravel()
    return frame


def _each_run(outs: Iterable[tuple], progress: Callable[[], object] | None) -> list[tuple]:
    """The runs' outputs as a list, calling ``progress`` after each one."""
    done = []
    for out in outs:
        done.append(out)
        if progress is not None:
            progress()
    return done


class Setup(NamedTuple):
    """What the runs of a sub-uM run set share (:func:`setup`)."""

    scenario: Scenario
    n_robots: int
    mode: str
    ks: np.ndarray  # (K,) checked k; empty for a single robot
    record_traj: bool
    physics: Physics
    native_step: bool
    metadata: dict[str, Any]  # provenance, seed and runs still None


def setup(
    scenario: Scenario,
    n_robots: int,
    mode: str = "full",
    record_traj: bool = True,
    ks=None,
    physics_timestep: float = Physics.timestep,
    floor_friction: float = Physics.floor_friction,
    wheel_kv: float = Physics.wheel_kv,
    wheel_torque: float = Physics.wheel_torque,
    contact_timeconst: float = Physics.contact_timeconst,
    native_step: bool = True,
) -> Setup:
    """The checked mode, k and :class:`Physics` settings and the provenance of a sub-uM run set.

    The keyword arguments after ``ks`` are the :class:`Physics` settings (config ``submicro``).
    ``native_step=False`` steps MuJoCo from Python instead of the jitted loop (same numbers).
    """
    if mode not in MODES:
        raise ValueError(f"unknown sub-uM mode {mode!r}; choose from {sorted(MODES)}")
    karr = scenario.ks if ks is None else ks
    karr = check_ks(karr, n_robots) if n_robots > 1 else np.zeros(0, np.int64)
    physics = Physics(
        float(physics_timestep),
        float(floor_friction),
        float(wheel_kv),
        float(wheel_torque),
        float(contact_timeconst),
    )
    meta = provenance(MODES[mode], scenario, n_robots, None, None, mode=mode, **asdict(physics))
    return Setup(scenario, n_robots, mode, karr, record_traj, physics, native_step, meta)


def run(
    s: Setup,
    n_runs: int,
    seed: int,
    *,
    processes: int = 1,
    progress: Callable[[], object] | None = None,
) -> Runs:
    """sub-uM: ``n_runs`` independent runs of ``n_robots`` Khepera IV robots.

    Run r draws its placement and its sensor noise from the streams (model, N, traj, r) of
    ``seed``; ``processes > 1`` spreads runs over worker processes with identical results.
    ``progress``, when given, is called once per finished run, in run order (a progress bar:
    it sees no state and changes no number). The log is (R, S, len(LOG_COLUMNS)).
    """
    scen, n, model = s.scenario, s.n_robots, s.metadata["model"]
    traj = scen.trajectory.kind
    poses0 = initial_poses(seed, traj, n, n_runs, scen.robot.diameter)
    states = kernel_states(seed, model, n, traj, n_runs=n_runs)
    jobs = [
        _Job(s.mode, scen, poses0[r], states[r], s.ks, s.record_traj, s.physics, s.native_step)
        for r in range(n_runs)
    ]
    if processes > 1 and n_runs > 1:
        ctx = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(max_workers=min(processes, n_runs), mp_context=ctx) as pool:
            outs = _each_run(pool.map(_run_one, jobs), progress)
    else:
        outs = _each_run(map(_run_one, jobs), progress)
    mc = np.stack([o[0] for o in outs])
    md = np.stack([o[1] for o in outs])
    poses = np.stack([o[2] for o in outs]) if s.record_traj else None
    meta = with_run_fields(s.metadata, seed=seed, runs=n_runs)
    return Runs(mc, md, s.ks, scen.dt, meta, poses, np.stack([o[3] for o in outs]))


def simulate(
    scenario: Scenario,
    n_robots: int,
    n_runs: int,
    seed: int,
    *,
    processes: int = 1,
    progress: Callable[[], object] | None = None,
    **options: Any,
) -> Result:
    """sub-uM's run set as tables, its calibration log included: :func:`run` of :func:`setup`
    (whose keywords ``options`` are; ``processes`` and ``progress`` are :func:`run`'s)."""
    runs = run(
        setup(scenario, n_robots, **options), n_runs, seed, processes=processes, progress=progress
    )
    return replace(result(runs), log=log_frame(runs.log))
