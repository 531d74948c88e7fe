"""Figure 5: uM-A with vs without kinematics on M_c, Mann-Whitney p-values above each N."""

import pandas as pd

import flockpipe.analysis.stats  # noqa: F401  (registers the comparison table kind)
from flockpipe.analysis.figures import common, flock
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    per_run = pd.concat([read_table(f, "summary") for f in sm.input.runs], ignore_index=True)
    tests = read_table(sm.input.tests, "comparison")
    fig = flock.figure_kinematics(common.select_runs(per_run, sm.params.traj, k=sm.params.k), tests)
    common.save(fig, sm.output.png[: -len(".png")])
