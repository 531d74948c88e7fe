"""Table 1: recorded uM-C transition probabilities from uM-A trajectories, every N and traj,
and their counts per run (what a bootstrap over runs resamples)."""

import pandas as pd

from flockpipe.calibration.transitions import record_transitions, table1
from flockpipe.io import read_checked, traj_array, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    own = {
        "controller.D": p.D,
        "eps": p.eps,
        "sensing.range": p.R_S,
        "sensing.control_period": p.dt,
    }
    frames, run_frames, metas = [], [], []
    for path in sm.input.traj:
        traj, meta = read_checked(path, "traj", own, sm.output.table)
        metas.append(meta)
        poses = traj_array(traj)
        pooled, runs = record_transitions(
            poses, int(meta["n"]), p.D, p.eps, p.R_S, p.k_start, p.dt, traj=meta["traj"]
        )
        frames.append(pooled)
        run_frames.append(runs)
        log.info("transitions of %s", path)
    provenance = {
        "k_start": p.k_start,
        "params": {**shared_params(metas), **own},
        "sources": [str(path) for path in sm.input.traj],
    }
    table = pd.concat(frames, ignore_index=True)
    write_table(table, sm.output.table, "transitions", **provenance)
    write_table(
        pd.concat(run_frames, ignore_index=True), sm.output.runs, "transition_runs", **provenance
    )
    table1(table, p.main_traj).to_csv(sm.output.csv)
