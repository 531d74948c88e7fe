"""The paper's Tables 1-3 and Section 3.2 p-values beside ours, with bootstrap intervals."""

import flockpipe.analysis.speedups  # noqa: F401  (registers the speedups table kind)
import flockpipe.analysis.stats  # noqa: F401  (registers the comparison table kind)
import flockpipe.calibration.sysid_bootstrap  # noqa: F401  (registers gamma_interval)
from flockpipe.analysis import paper_compare as pc
from flockpipe.analysis.paper_markdown import comparison_markdown
from flockpipe.io import read_table, write_table
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    p = sm.params
    boot = {"traj": p.traj, "n_resamples": p.n_resamples, "seed": p.seed}
    boot |= {"confidence": pc.CONFIDENCE, "sources": [str(sm.input.runs)]}
    runs = read_table(sm.input.runs, "transition_runs")
    trends = pc.table1_trends(runs, p.n_resamples, p.seed, p.alpha, traj=p.traj)
    # each comparison (kind paper_<key>) and the metadata it is written with
    tables = {
        "table1": (pc.table1_comparison(runs, p.n_resamples, p.seed, traj=p.traj), boot),
        "trends": (trends, {**boot, "alpha": p.alpha}),
        "claims": (pc.table1_claims(trends), {**boot, "alpha": p.alpha}),
        "table2": (
            pc.table2_comparison(
                read_table(sm.input.gamma, "gamma"),
                read_table(sm.input.gamma_interval, "gamma_interval"),
            ),
            {
                "sources": [str(sm.input.gamma), str(sm.input.gamma_interval)],
                "gamma_resamples": p.gamma_resamples,
            },
        ),
        "pvalues": (
            pc.pvalue_comparison(read_table(sm.input.kinematics, "comparison"), p.alpha),
            {"alpha": p.alpha, "metric": "mc", "sources": [str(sm.input.kinematics)]},
        ),
        "table3": (
            pc.table3_comparison(read_table(sm.input.speedups, "speedups")),
            {"sources": [str(sm.input.speedups)]},
        ),
    }
    for key, (table, meta) in tables.items():
        write_table(table, getattr(sm.output, key), f"paper_{key}", **meta)
        table.to_csv(getattr(sm.output, f"{key}_csv"), index=False)
        log.info("%s: %d rows", key, len(table))
    with open(sm.output.md, "w") as fh:
        fh.write(
            comparison_markdown(
                *(tables[k][0] for k in ("table1", "trends", "table2", "pvalues", "table3")),
                p.alpha,
                p.n_resamples,
                p.seed,
                p.gamma_resamples,
            )
        )
