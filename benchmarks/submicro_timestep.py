"""Convergence check of the sub-uM physics timestep (the choice: config submicro.physics_timestep).

    python benchmarks/submicro_timestep.py [--steps 1200] [--runs 4] [--n 10] [--timesteps ...]
        [--contact-timeconst S]

The contact time constant is held fixed (MuJoCo raises it to 2 timesteps where it is smaller).
The check behind config submicro.physics_timestep:
    python benchmarks/submicro_timestep.py --runs 20 --timesteps 0.001 0.005 0.00625 \
        --contact-timeconst 0.01

1. Open loop, one robot: steady speed of a straight command and yaw rate of a turn, and the pose
   reached after a 5 s manoeuvre, for each timestep, against the finest one.
2. Closed loop, N robots: eq. 5 means of M_c and M_d over runs (mean and std) for each timestep.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from flockpipe.metrics import summary_over_runs, time_mean
from flockpipe.models.submicro import Physics, open_loop, simulate
from flockpipe.scenario import Scenario

TIMESTEPS = (0.001, 0.0025, 0.005, 0.00625, 0.01)


def manoeuvre(n_periods: int = 100) -> np.ndarray:
    """Straight at 0.3 m/s for 2 s, then a turn (0.1, 0.4) m/s, then a reversal at full speed."""
    cmd = np.empty((n_periods, 2))
    cmd[:40] = (0.3, 0.3)
    cmd[40:80] = (0.1, 0.4)
    cmd[80:] = (-0.81, -0.81)
    return cmd


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=1200)
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--timesteps", type=float, nargs="+", default=list(TIMESTEPS))
    ap.add_argument("--contact-timeconst", type=float, default=Physics.contact_timeconst)
    args = ap.parse_args()
    timesteps = sorted(args.timesteps)
    scen = Scenario()
    cmd = manoeuvre()
    ref = open_loop(
        scen, cmd, physics=Physics(timestep=timesteps[0], contact_timeconst=args.contact_timeconst)
    )
    print(
        "open loop (one robot): steady v [m/s] (cmd 0.3), yaw rate [rad/s] (kin 2.846), "
        f"pose error vs dt={timesteps[0]} after 5 s [m]"
    )
    for dt in timesteps:
        out = open_loop(
            scen, cmd, physics=Physics(timestep=dt, contact_timeconst=args.contact_timeconst)
        )
        v = np.hypot(*(out[40, :2] - out[20, :2])) / (20 * scen.dt)
        w = (np.unwrap(out[:, 2])[80] - np.unwrap(out[:, 2])[60]) / (20 * scen.dt)
        err = np.hypot(*(out[-1, :2] - ref[-1, :2]))
        print(f"  dt={dt:<6} v={v:.4f} omega={w:.4f} pose_err={err:.4f}")
    print(f"closed loop: N={args.n}, {args.runs} runs x {args.steps} steps, eq. 5 from step 400")
    for traj in ("static", "eight"):
        s = scen.with_(kind=traj, n_steps=args.steps)
        for dt in timesteps:
            t0 = time.perf_counter()
            res = simulate(
                s,
                args.n,
                args.runs,
                2023,
                mode="full",
                record_traj=False,
                physics_timestep=dt,
                contact_timeconst=args.contact_timeconst,
            )
            wall = time.perf_counter() - t0
            sm = summary_over_runs(time_mean(res.metrics, 400)).iloc[0]
            print(
                f"  {traj:6} dt={dt:<6} Mc={sm.mc_mean:.4f}+-{sm.mc_std:.4f} "
                f"Md={sm.md_mean:.3f}+-{sm.md_std:.3f}  wall {wall:.1f} s"
            )


if __name__ == "__main__":
    main()
