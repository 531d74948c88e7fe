"""Table 1: recorded uM-C transition probabilities from uM-A trajectories, every N and traj."""

import pandas as pd

from flockpipe.calibration.transitions import fit_transitions, table1
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.models.base import traj_array

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    frames = []
    for path in sm.input.traj:
        meta = read_metadata(path)
        poses = traj_array(read_table(path, "traj"))
        frames.append(
            fit_transitions(
                poses, int(meta["n"]), p.D, p.eps, p.R_S, p.k_start, p.dt, traj=meta["traj"]
            )
        )
        log.info("transitions of %s", path)
    table = pd.concat(frames, ignore_index=True)
    write_table(table, sm.output.table, "transitions", k_start=p.k_start)
    table1(table, p.main_traj).to_csv(sm.output.csv)
