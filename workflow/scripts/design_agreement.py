"""The design study against the ground truth: the agreement table with its bootstrap intervals,
the optimiser's check in sub-uM, and the summary section of both."""

from pathlib import Path

from flockpipe.design import optimise, report, study
from flockpipe.io import read_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    p = sm.params
    agreement = study.judged_agreement(
        read_table(sm.input.response, "design_response"),
        read_table(sm.input.runs, "design_study"),
        p.min_one_group,
        p.resamples,
        p.alpha,
        p.seed,
    )
    agreement.to_csv(sm.output.agreement, index=False)
    evaluations = read_table(sm.input.optimiser, "design_optimiser")
    check = optimise.check(
        read_table(sm.input.default, "design_runs"),
        read_table(sm.input.optimum, "design_runs"),
        optimise.predicted_differences(evaluations),
        1 - p.alpha,
    )
    check.to_csv(sm.output.check, index=False)
    context = {**p.context, "runs": report.runs_text(p.context["runs"])}
    text = report.summary_section(agreement, check, evaluations, context)
    tmp = Path(sm.output.summary + ".tmp")
    tmp.write_text(text)
    tmp.replace(sm.output.summary)
