"""Figure 9A/B: body-frame neighbour PDF of one N and trajectory."""

from flockpipe.analysis.figures import common, mmr
from flockpipe.calibration import neighbourhood  # noqa: F401  (registers the pdf, gmm kinds)
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    pdf = read_table(sm.input[0], "pdf")
    fig = mmr.figure_neighbour_pdf(pdf, sm.wildcards.traj, p.n, p.radius, title=p.title)
    common.save(fig, sm.output.png[: -len(".png")])
