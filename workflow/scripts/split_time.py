"""Split time (flockpipe.analysis.split_time): per spatial model and N, the fraction of steps after
k_start at which the flock is split, and the eq. 5 means over every step against those over the
one-group steps, from the per-run summaries."""

import pandas as pd

from flockpipe.analysis.split_time import N_RESAMPLES, split_table
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    runs = pd.concat([read_table(f, "summary") for f in sm.input.runs], ignore_index=True)
    table = split_table(runs, sm.params.traj, sm.params.k, seed=sm.params.seed)
    write_table(
        table,
        sm.output.table,
        "split_time",
        traj=sm.params.traj,
        k=sm.params.k,
        seed=sm.params.seed,
        n_resamples=N_RESAMPLES,
        params=shared_params([read_metadata(f) for f in sm.input.runs]),
        sources=list(map(str, sm.input.runs)),
    )
    table.to_csv(sm.output.csv, index=False)
