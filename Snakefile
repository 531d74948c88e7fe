# flockpipe: the multi-level modelling study of Baumann & Martinoli (2023) as one DAG.
# `snakemake -j2 all` reproduces the paper; see README.md and config/README.md.
import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

min_version("9.0")

# The workflow runs the library of its own repository (workflow/own_library.py).
sys.path.insert(0, os.path.join(workflow.basedir, "workflow"))
from own_library import use_own_library

try:
    use_own_library(workflow.basedir)
except RuntimeError as exc:
    raise WorkflowError(str(exc)) from None


# The paper config, found relative to this file so `--directory` scratch runs work too.
configfile: os.path.join(workflow.basedir, "config", "config.yaml")


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/submicro.smk"
include: "workflow/rules/absolute.smk"
include: "workflow/rules/canonical.smk"
include: "workflow/rules/relative.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/scale.smk"
include: "workflow/rules/design.smk"


# Every script rule reruns when the library code its script imports changes (common.smk).
add_code_fingerprints(workflow.rules)


onstart:
    warm_kernels()


rule all:
    default_target: True
    input:
        final_outputs(),
