"""Mann-Whitney tests (Section 3.2), model errors and the sensitivity subset (Section 6)."""

import pandas as pd

from flockpipe.analysis import stats
from flockpipe.io import read_checked, write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    frames, metas = [], []
    for path in sm.input:  # the models compared were run with the same parameters
        own = metas[0]["params"] if metas else {}
        frame, meta = read_checked(path, "summary", own, sm.output.errors)
        frames.append(frame)
        metas.append(meta)
    per_run = (
        pd.concat(frames, ignore_index=True)
        if frames
        else pd.DataFrame(columns=["model", "traj", "n", "run", "k", "mc", "md"])
    )
    errors = stats.model_errors(per_run)
    kin = stats.kinematics_test(per_run, traj=sm.params.traj, k=sm.params.k)
    sens = stats.sensitivity(errors, sm.params.sens_n, sm.params.sens_k, traj=sm.params.traj)
    models = sorted(per_run["model"].unique())
    # the rows say which N, k and trajectories each table covers; the kinematics test is taken
    # at one trajectory and k, the sensitivity subset at one trajectory and N
    at = {
        "errors": {},
        "kinematics": {"traj": sm.params.traj, "k": sm.params.k},
        "sensitivity": {"traj": sm.params.traj, "n": sm.params.sens_n},
    }
    for key, table in (("errors", errors), ("kinematics", kin), ("sensitivity", sens)):
        write_table(table, sm.output[key], "comparison", models=models, **at[key])
        table.to_csv(sm.output[f"{key}_csv"], index=False)
        log.info("%s: %d rows", key, len(table))
