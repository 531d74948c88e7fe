"""Figure 1: potential psi(z) and action function u(z) with the ideal range."""

from flockpipe.analysis.figures import common, flock
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    fig = flock.figure_potential(p.D, p.eps, p.z_min, z_max=p.range)
    common.save(fig, sm.output.png[: -len(".png")])
