"""Per-run eq. 5 means of one model over every N and trajectory, as one table.

For spatial models each run is also flagged when its flock broke apart (metrics.flock_split):
columns components_start, components, split_fraction and split; eq. 5 is taken a second time
over the steps at which the flock is one group (metrics.one_group_mean): columns mc_one_group,
md_one_group and one_group_steps; and one robot of it is scored as µM-R scores its central robot
(metrics.one_robot_means, main k): columns mc_robot and md_robot.
"""

import pandas as pd

from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.metrics import (
    flock_split,
    one_group_mean,
    one_robot_means,
    step_groups,
    time_mean,
)
from flockpipe.provenance import check_params, shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    trajs = list(sm.input.traj)
    frames, metas = [], []
    for i, path in enumerate(sm.input.metrics):
        meta = read_metadata(path)
        if metas:  # every run set of the model made with the same parameters
            check_params(meta, path, metas[0]["params"], sm.output[0])
        metas.append(meta)
        metrics = read_table(path, "metrics")
        per_run = time_mean(metrics, sm.params.k_start)
        if trajs:
            traj = read_table(trajs[i], "traj")
            groups = step_groups(traj, sm.params.sensing_range)
            split = flock_split(traj, sm.params.sensing_range, sm.params.k_start, groups)
            one = one_group_mean(metrics, groups, sm.params.k_start)
            robot = one_robot_means(
                traj, sm.params.k, sm.params.D, sm.params.eps, sm.params.k_start
            )
            per_run = per_run.merge(split, on="run", how="left")
            per_run = per_run.merge(one, on=["run", "k"], how="left")
            per_run = per_run.merge(robot, on="run", how="left")
        per_run.insert(0, "model", sm.wildcards.model)
        per_run.insert(1, "traj", meta["traj"])
        per_run.insert(2, "n", int(meta["n"]))
        frames.append(per_run)
    table = pd.concat(frames, ignore_index=True)
    write_table(
        table,
        sm.output[0],
        "summary",
        model=sm.wildcards.model,
        k_start=sm.params.k_start,
        params=shared_params(metas),
    )
