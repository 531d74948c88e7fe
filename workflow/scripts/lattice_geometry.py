"""N_ngb and the lattice spacing d(N) of the ideal flock (eqs. 15-21) for every N."""

from flockpipe.calibration.neighbourhood import lattice_table
from flockpipe.io import write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    p = sm.params
    table = lattice_table(p.ns, p.D, p.radius, p.d0)
    log.info("\n%s", table.to_string(index=False))
    params = {"controller.D": p.D, "sensing.range": p.radius}
    write_table(table, sm.output[0], "lattice", D=p.D, radius=p.radius, d0=p.d0, params=params)
