"""Mann-Whitney tests (Section 3.2), model errors and the sensitivity subset (Section 6)."""

import pandas as pd

from flockpipe import stats
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    frames = [read_table(p, "summary") for p in sm.input]
    per_run = (
        pd.concat(frames, ignore_index=True)
        if frames
        else pd.DataFrame(columns=["model", "traj", "n", "run", "k", "mc", "md"])
    )
    errors = stats.model_errors(per_run)
    kin = stats.kinematics_test(per_run, traj=sm.params.traj, k=sm.params.k)
    sens = stats.sensitivity(errors, sm.params.sens_n, sm.params.sens_k, traj=sm.params.traj)
    meta = {"traj": sm.params.traj, "k": sm.params.k, "models": sorted(per_run["model"].unique())}
    for table, key in ((errors, "errors"), (kin, "kinematics"), (sens, "sensitivity")):
        write_table(table, sm.output[key], "comparison", **meta)
        table.to_csv(sm.output[f"{key}_csv"], index=False)
        log.info("%s: %d rows", key, len(table))
