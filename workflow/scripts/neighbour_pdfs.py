"""Body-frame neighbour PDFs of uM-A for every N and trajectory (Section 5.2.1, Figure 9)."""

import pandas as pd

from flockpipe.calibration.neighbourhood import neighbour_pdf
from flockpipe.io import read_checked, traj_array, write_table
from flockpipe.jobs import job
from flockpipe.provenance import shared_params

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    own = {"sensing.range": p.radius}
    frames, metas = [], []
    for path in sm.input:
        traj, meta = read_checked(path, "traj", own, sm.output[0])
        metas.append(meta)
        poses = traj_array(traj)
        pdf = neighbour_pdf(poses, p.k_start, p.radius, p.bin_width)
        pdf.insert(0, "traj", meta["traj"])
        pdf.insert(1, "n", int(meta["n"]))
        frames.append(pdf)
        log.info("pdf %s N=%s: %d offsets", meta["traj"], meta["n"], pdf["count"].sum())
    write_table(
        pd.concat(frames, ignore_index=True),
        sm.output[0],
        "pdf",
        k_start=p.k_start,
        radius=p.radius,
        bin_width=p.bin_width,
        params={**shared_params(metas), **own},
    )
