# flockpipe: the multi-level modelling study of Baumann & Martinoli (2023) as one DAG.
# `snakemake -j2 all` reproduces the paper; see README.md and config/README.md.
import os

from snakemake.utils import min_version, validate

min_version("9.0")


# The paper config, found relative to this file so `--directory` scratch runs work too.
configfile: os.path.join(workflow.basedir, "config", "config.yaml")


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/kernels.smk"
include: "workflow/rules/submicro.smk"
include: "workflow/rules/absolute.smk"
include: "workflow/rules/canonical.smk"
include: "workflow/rules/relative.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/scale.smk"


rule all:
    default_target: True
    input:
        ALL_TARGETS,
