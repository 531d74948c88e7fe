"""The design study's response: M_c, M_d and cohesion against each parameter, per model."""

import flockpipe.design.study  # noqa: F401  (registers the design_response table kind)
from flockpipe.analysis.figures import common, hierarchy
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    fig = hierarchy.figure_design_response(
        read_table(sm.input[0], "design_response"),
        list(p.models),
        dict(p.config_values),
        p.min_one_group,
    )
    common.save(fig, sm.output.png[: -len(".png")])
