"""Fit uM-A's motor coefficient and sensor sigmas from the sub-uM logs (Section 3.2)."""

import pandas as pd

from flockpipe.calibration.motor import (
    KIND,
    fit_motor_calibration,
    fit_open_loop_gain,
    step_commands,
)
from flockpipe.io import read_checked, write_table
from flockpipe.jobs import job
from flockpipe.models.submicro import LOG_KIND, Physics, open_loop
from flockpipe.provenance import shared_params
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    own = Scenario.from_config(sm.params.scenario).flat_params()
    frames, metas = [], []
    for path in sm.input:
        frame, meta = read_checked(path, LOG_KIND, own, sm.output[0])
        frame["n"] = int(meta["n"])
        frame["traj"] = meta["traj"]
        frames.append(frame)
        metas.append(meta)
    logs = pd.concat(frames, ignore_index=True)
    gain = None
    if sm.params.protocol == "open_loop":
        scen = Scenario.from_config(sm.params.scenario)
        cmd = step_commands(
            scen.robot.max_wheel_speed, sm.params.levels, sm.params.hold, scen.dt, sm.params.seed
        )
        ph = dict(sm.params.physics)
        physics = Physics(ph.pop("physics_timestep"), **ph)
        poses = open_loop(scen, cmd, physics=physics)
        gain = fit_open_loop_gain(cmd, poses, scen.robot.axle_length, scen.dt)
        log.info("open-loop motor experiment: gain %.4f +- %.4f (%d samples)", *gain)
    table = fit_motor_calibration(
        logs, sm.params.k_start, run_columns=("n", "traj", "run"), open_loop=gain
    )
    log.info("fitted from %d logs:\n%s", len(frames), table.to_string(index=False))
    write_table(
        table,
        sm.output[0],
        KIND,
        k_start=sm.params.k_start,
        protocol=sm.params.protocol,
        hold=sm.params.hold,
        levels=sm.params.levels,
        physics=dict(sm.params.physics),
        seed=sm.params.seed,
        params=shared_params(metas),
        sources=[str(p) for p in sm.input],
    )
