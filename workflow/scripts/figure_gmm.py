"""Figure 10: the selected GMM of one N and trajectory over its neighbour PDF."""

from flockpipe.analysis.figures import common, mmr
from flockpipe.calibration import neighbourhood  # noqa: F401  (registers the pdf, gmm kinds)
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    fig = mmr.figure_gmm(
        read_table(sm.input.gmm, "gmm"), read_table(sm.input.pdf, "pdf"), p.traj, p.n, p.radius
    )
    common.save(fig, sm.output.png[: -len(".png")])
