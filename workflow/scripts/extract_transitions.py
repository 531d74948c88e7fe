"""Table 1: recorded uM-C transition probabilities from uM-A trajectories, every N and traj."""

import pandas as pd

from flockpipe.calibration.transitions import fit_transitions, table1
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
    frames, metas = [], []
    for path in sm.input.traj:
        traj, meta = read_checked(path, "traj", own, sm.output.table)
        metas.append(meta)
        poses = traj_array(traj)
        frames.append(
            fit_transitions(
                poses, int(meta["n"]), p.D, p.eps, p.R_S, p.k_start, p.dt, traj=meta["traj"]
            )
        )
        log.info("transitions of %s", path)
    table = pd.concat(frames, ignore_index=True)
    write_table(
        table,
        sm.output.table,
        "transitions",
        k_start=p.k_start,
        params={**shared_params(metas), **own},
        sources=[str(path) for path in sm.input.traj],
    )
    table1(table, p.main_traj).to_csv(sm.output.csv)
