"""Fit uM-A's motor coefficient and sensor sigmas from the sub-uM logs (Section 3.2)."""

import pandas as pd

from flockpipe.calibration.motor import KIND, fit_motor_calibration
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job
from flockpipe.models.submicro import LOG_KIND

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    frames = []
    for path in sm.input:
        meta = read_metadata(path)
        frame = read_table(path, LOG_KIND)
        frame["n"] = int(meta["n"])
        frame["traj"] = meta["traj"]
        frames.append(frame)
    logs = pd.concat(frames, ignore_index=True)
    table = fit_motor_calibration(logs, sm.params.k_start, run_columns=("n", "traj", "run"))
    log.info("fitted from %d logs:\n%s", len(frames), table.to_string(index=False))
    write_table(
        table, sm.output[0], KIND, k_start=sm.params.k_start, sources=[str(p) for p in sm.input]
    )
