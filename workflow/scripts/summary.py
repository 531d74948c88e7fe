"""Write results/summary.md from the statistics, the speed-ups and the calibration tables."""

from pathlib import Path

import pandas as pd

import flockpipe.analysis.paper_compare  # noqa: F401  (registers the paper_* table kinds)
import flockpipe.analysis.speedups  # noqa: F401  (registers the speedups table kind)
import flockpipe.analysis.stats  # noqa: F401  (registers the comparison table kind)
from flockpipe.analysis.causes import claim_causes, conclusions_markdown
from flockpipe.analysis.costmap import summary_section
from flockpipe.analysis.markdown import nested
from flockpipe.analysis.split_time import split_markdown
from flockpipe.analysis.summary.document import build_summary
from flockpipe.analysis.summary.inputs import Inputs
from flockpipe.io import read_table
from flockpipe.jobs import job
from flockpipe.versions import versions_text

sm = snakemake  # noqa: F821


def any_table(path):
    return pd.read_csv(path) if path.endswith(".csv") else pd.read_parquet(path)


with job(sm.log[0]):
    p = sm.params
    why = Path(sm.input.why).read_text()
    inp = Inputs(
        errors=read_table(sm.input.errors, "comparison"),
        kinematics=read_table(sm.input.kinematics, "comparison"),
        speedups=read_table(sm.input.speedups, "speedups"),
        kinematics_timing=read_table(sm.input.kinematics_timing, "kinematics_timing"),
        sensitivity=read_table(sm.input.sensitivity, "comparison"),
        models=list(p.models),
        runs=pd.concat([read_table(path, "summary") for path in sm.input.runs], ignore_index=True),
        alpha=p.alpha,
        tolerance=p.tolerance,
        seed=p.bootstrap["seed"],
        resamples=p.bootstrap["resamples"],
        traj=p.traj,
        k=p.k,
        cost_accuracy=summary_section(
            read_table(sm.input.cost_accuracy, "cost_accuracy"), traj=p.traj, k=p.k
        ),
        paper_claims=read_table(sm.input.paper_claims, "paper_claims"),
        sections={
            "The paper's numbers beside ours": nested(Path(sm.input.paper_md).read_text()),
            "Why our numbers differ": conclusions_markdown(why),
            "Split time": nested(split_markdown(read_table(sm.input.split_time, "split_time"))),
        },
        causes=claim_causes(why),
        versions=versions_text(sm.input),
        extra_tables={
            name: any_table(path) for name, path in zip(p.table_names, sm.input.tables, strict=True)
        },
    )
    text = build_summary(inp)
    tmp = Path(sm.output[0] + ".tmp")
    tmp.write_text(text)
    tmp.replace(sm.output[0])
