"""The uM-A scenario written as a Mesa 3 model: the peer that flockpipe's speed is compared with.

What a Python researcher would otherwise write: one Mesa ``Agent`` per robot in a
``ContinuousSpace``, neighbours from ``space.get_neighbors(pos, R_w)``, sensor noise from the
model's NumPy generator, a synchronous update (every agent plans from the same positions, then
all move). The controller and the kinematics are flockpipe's own source (``control.py``,
``kinematics.py``), not a copy: with ``controller="python"`` (the peer) the very same functions run
in the interpreter, as a researcher's Python would; with ``controller="compiled"`` Mesa calls the
numba-compiled versions, a variant that is kind to Mesa. Metrics per step use the compiled
``metrics.metrics_of_positions`` (eqs. 3, 4) in both.

    python benchmarks/mesa_peer.py --n 10 --runs 10     # metrics check against uM-A
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import types

import mesa
import numpy as np
import pandas as pd

import flockpipe.control
import flockpipe.kinematics
from flockpipe.metrics import check_ks, metrics_of_positions
from flockpipe.scenario import Scenario, initial_poses, reference_state


def _python_globals(module_name: str, done: dict[str, dict]) -> dict:
    """The globals of a module with every numba function in them replaced by its Python source
    function, itself running on the Python globals of the module that defines it (so a callee
    imported from another module, e.g. ``trig.cos_sin`` in ``kinematics``, is Python too)."""
    if module_name in done:
        return done[module_name]
    ns = dict(vars(sys.modules[module_name]))
    done[module_name] = ns
    for name, obj in list(ns.items()):
        func = getattr(obj, "py_func", None)
        if func is not None:
            home = _python_globals(func.__module__, done)
            ns[name] = types.FunctionType(func.__code__, home, name, func.__defaults__)
    return ns


def interpreted(module: types.ModuleType) -> types.SimpleNamespace:
    """The module's numba functions as plain Python: same code, callees rebound to Python."""
    return types.SimpleNamespace(**_python_globals(module.__name__, {}))


IMPLEMENTATIONS = {
    "python": (interpreted(flockpipe.control), interpreted(flockpipe.kinematics)),
    "compiled": (flockpipe.control, flockpipe.kinematics),
}


class Robot(mesa.Agent):
    """One Khepera IV of uM-A: aggregated range-and-bearing sensor, controller, diff drive."""

    def __init__(self, model: FlockModel, theta: float) -> None:
        super().__init__(model)
        self.theta = theta
        self.next_pose = (0.0, 0.0, theta)

    def plan(self) -> None:
        m = self.model
        s = m.scenario
        x, y = self.pos
        others = m.space.get_neighbors(self.pos, s.sensing.range, include_center=True)
        others = [a for a in others if a is not self]
        k = len(others)
        rx = ry = []
        if k:
            off = np.array([a.pos for a in others]) - (x, y)
            c, sn = math.cos(self.theta), math.sin(self.theta)
            bx = c * off[:, 0] + sn * off[:, 1]
            by = -sn * off[:, 0] + c * off[:, 1]
            # range noise z' = z (1 + sigma_r n1) (clipped at 0), bearing noise b' = b + sigma_b n2
            scale = np.maximum(1.0 + s.sensing.range_noise * m.rng.standard_normal(k), 0.0)
            delta = s.sensing.bearing_noise * m.rng.standard_normal(k)
            cd, sd = np.cos(delta) * scale, np.sin(delta) * scale
            rx = m.as_readings(cd * bx - sd * by)
            ry = m.as_readings(sd * bx + cd * by)
        c_, r_ = s.controller, s.robot
        mx, my = m.control.migration_vector(x, y, m.ref, c_.k_mig, c_.k_nav)
        vl, vr = m.control.controller_step(
            rx,
            ry,
            k,
            self.theta,
            mx,
            my,
            c_.D,
            c_.z_min,
            c_.k_u,
            c_.k_w,
            r_.axle_length,
            r_.max_wheel_speed,
        )
        g = s.motor_gain
        self.next_pose = m.kinematics.diff_drive_step(
            x, y, self.theta, g * vl, g * vr, r_.axle_length, s.dt
        )

    def move(self) -> None:
        x, y, self.theta = self.next_pose
        self.model.space.move_agent(self, (x, y))


class FlockModel(mesa.Model):
    """N robots of uM-A on the scenario's reference trajectory; metrics recorded every step."""

    def __init__(
        self, scenario: Scenario, poses0: np.ndarray, seed: int, controller: str = "python"
    ) -> None:
        super().__init__(seed=seed)
        self.scenario = scenario
        self.control, self.kinematics = IMPLEMENTATIONS[controller]
        # Python floats for interpreted code, NumPy arrays for compiled code
        self.as_readings = np.ndarray.tolist if controller == "python" else np.ascontiguousarray
        half = 1000.0 + float(np.abs(poses0[:, :2]).max())
        self.space = mesa.space.ContinuousSpace(half, half, torus=False, x_min=-half, y_min=-half)
        self.ref = (0.0, 0.0, 0.0, 0.0)
        self.robots = []
        for x, y, th in poses0:
            robot = Robot(self, float(th))
            self.space.place_agent(robot, (float(x), float(y)))
            self.robots.append(robot)
        self.ks = check_ks(scenario.ks, len(self.robots))
        self.k_step = 0
        self.rows: list[tuple[float, float]] = []
        self.record()

    def positions(self) -> np.ndarray:
        return np.array([r.pos for r in self.robots])

    def record(self) -> None:
        s = self.scenario
        mc, md = metrics_of_positions(self.positions(), self.ks, s.controller.D, s.eps)
        self.rows.append((mc[0], md[0]))

    def step(self) -> None:
        s = self.scenario
        tr = s.trajectory
        self.ref = reference_state(self.k_step * s.dt, tr.code, tr.amplitude, tr.period)
        self.agents.do("plan")
        self.agents.do("move")
        self.k_step += 1
        self.record()


def simulate(
    scenario: Scenario, n_robots: int, n_runs: int, seed: int, controller: str = "python"
) -> pd.DataFrame:
    """Per-step metrics (run, step, k, mc, md; first k of scenario.ks) of n_runs Mesa runs."""
    # the common initial placement of the same seed: the runs differ from uM-A's only in their
    # noise streams
    poses = initial_poses(seed, scenario.trajectory.kind, n_robots, n_runs, scenario.robot.diameter)
    frames = []
    for run in range(n_runs):
        model = FlockModel(scenario, poses[run], seed=seed * 1000 + run, controller=controller)
        for _ in range(scenario.n_steps):
            model.step()
        arr = np.array(model.rows)
        frames.append(
            pd.DataFrame(
                {
                    "run": run,
                    "step": np.arange(len(arr)),
                    "k": int(model.ks[0]),
                    "mc": arr[:, 0],
                    "md": arr[:, 1],
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def wall_of_one_run(
    scenario: Scenario, n_robots: int, seed: int, controller: str = "python"
) -> float:
    """Wall seconds of one Mesa run (model construction included, as for uM-A's simulate)."""
    t0 = time.perf_counter()
    simulate(scenario, n_robots, 1, seed, controller)
    return time.perf_counter() - t0


def same_distribution(ours: pd.DataFrame, peer: pd.DataFrame) -> pd.DataFrame:
    """Per-run eq. 5 means of uM-A against the Mesa peer: Mann-Whitney U and Kolmogorov-Smirnov.

    One row per metric (mc, md): means and standard deviations over runs, both p-values.
    """
    from scipy.stats import ks_2samp

    from flockpipe.analysis.stats import mann_whitney

    rows = []
    for metric in ("mc", "md"):
        a = ours[metric].to_numpy()
        b = peer[metric].to_numpy()
        rows.append(
            {
                "metric": metric,
                "runs": f"{a.size}/{b.size}",
                "flockpipe": f"{a.mean():.4f} +- {a.std(ddof=1):.4f}",
                "mesa": f"{b.mean():.4f} +- {b.std(ddof=1):.4f}",
                "p_mann_whitney": mann_whitney(a, b)[1],
                "p_ks": ks_2samp(a, b).pvalue,
            }
        )
    return pd.DataFrame(rows)


def main() -> None:
    from flockpipe.metrics import time_mean
    from flockpipe.models.absolute import simulate as mma

    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--n", type=int, default=10)
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--seed", type=int, default=2023)
    p.add_argument("--controller", choices=sorted(IMPLEMENTATIONS), default="python")
    a = p.parse_args()
    scen = Scenario()
    ours = time_mean(mma(scen, a.n, a.runs, a.seed, record_traj=False).metrics, scen.k_start)
    peer = time_mean(simulate(scen, a.n, a.runs, a.seed, a.controller), scen.k_start)
    print(same_distribution(ours, peer).to_string(index=False))


if __name__ == "__main__":
    main()
