"""Gather the design study's run sets into one table of runs and one of responses."""

from flockpipe.design.study import response, study_table
from flockpipe.io import read_metadata, read_table, write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    parts = [(read_table(f, "design_runs"), read_metadata(f)["cpu_s"]) for f in sm.input]
    study, cost = study_table(parts, [tuple(row) for row in sm.params.rows])
    write_table(study, sm.output.runs, "design_study")
    write_table(response(study, cost), sm.output.response, "design_response")
