"""Figures 2 and 3: top-down snapshot of one run of a flock on the figure eight, and its GIF."""

import numpy as np

from flockpipe.analysis.figures import common, flock
from flockpipe.io import read_table, traj_array
from flockpipe.jobs import job
from flockpipe.registry import label
from flockpipe.scenario import MAIN_CASE, Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    scen = Scenario.from_config(sm.params.scenario, traj=MAIN_CASE.traj)
    traj = read_table(sm.input.traj, "traj")
    run0 = traj_array(traj[traj["run"] == traj["run"].min()])[0]
    reference = scen.trajectory.position(np.linspace(0.0, scen.trajectory.period, 400))
    step = run0.shape[0] - 1
    title = f"{label(sm.params.model)}: N = {sm.params.n}, run 0, t = {step * scen.dt:.0f} s"
    fig = flock.figure_snapshot(run0, reference, scen.robot.body_radius, step, title=title)
    common.save(fig, sm.output.png[: -len(".png")])
    flock.save_animation(
        run0,
        reference,
        scen.robot.body_radius,
        sm.output.gif,
        scen.dt,
        frames=sm.params.frames,
        fps=sm.params.fps,
    )
    log.info("snapshot of %s at step %d, GIF of %d frames", sm.params.model, step, sm.params.frames)
