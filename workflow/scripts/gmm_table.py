"""Every fitted GMM (all N, trajectories and K) as one calibration table."""

import pandas as pd

from flockpipe.calibration import neighbourhood  # noqa: F401  (registers the gmm table kind)
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    table = pd.concat([read_table(f, "gmm") for f in sm.input], ignore_index=True)
    metas = [read_metadata(f) for f in sm.input]
    write_table(table, sm.output[0], "gmm", params=shared_params(metas))
