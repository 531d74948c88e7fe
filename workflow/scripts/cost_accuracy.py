"""The cost-accuracy map (Section 6): every model's Table 3 speed-up against its error, the
Pareto front, the table of its points (Parquet and CSV) and its figure."""

import pandas as pd

import flockpipe.analysis.speedups  # noqa: F401  (registers the speedups table kind)
from flockpipe.analysis import costmap
from flockpipe.analysis.figures import common, hierarchy
from flockpipe.io import read_checked, read_table, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    frames, metas = [], []
    for path in sm.input.runs:  # the models compared were run with the same parameters
        own = metas[0]["params"] if metas else {}
        frame, meta = read_checked(path, "summary", own, sm.output.table)
        frames.append(frame)
        metas.append(meta)
    per_run = pd.concat(frames, ignore_index=True)
    speedups = read_table(sm.input.speedups, "speedups")
    p = sm.params
    points = costmap.cost_accuracy_points(per_run, speedups, traj=p.traj, k=p.k)
    write_table(
        points,
        sm.output.table,
        "cost_accuracy",
        traj=p.traj,
        k=p.k,
        params=shared_params(metas),
        sources=[*map(str, sm.input.runs), str(sm.input.speedups)],
    )
    points.to_csv(sm.output.csv, index=False)
    common.save(hierarchy.figure_cost_accuracy(points), sm.output.png[: -len(".png")])
    log.info("%d points, %d on the front", len(points), int(points["on_front"].sum()))
