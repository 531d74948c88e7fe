# results/summary.md (tables, p-values, model errors, the paper's conclusions) and the
# Snakemake report: `snakemake --report results/report.html` after `snakemake -j2 all`.


report: "../report/workflow.rst"


# Tables that results/summary.md prints beside the statistics: title -> artifact.
SUMMARY_TABLES = {
    "Cohesion: runs that are one group (first and last step), per model and N": (
        rules.cohesion.output.table
    ),
    "Table 1: recorded uM-C transition probabilities": rules.extract_transitions.output.csv,
    "Table 2: uM-C Gamma from system identification": rules.fit_gamma.output.csv,
    "uM-C system identification, evaluated (Section 4.2.2)": rules.fit_gamma.output.eval,
    "uM-R lattice spacing d(N) (Section 5.2.2, eqs. 18, 21)": (
        rules.lattice_geometry.output[0]
    ),
}


rule summary:
    """results/summary.md: every table, p-value and model error, and each conclusion of the
    paper's Sections 3.2 and 6 marked reproduced or not, with the numbers behind it."""
    input:
        errors=rules.model_statistics.output.errors,
        kinematics=rules.model_statistics.output.kinematics,
        sensitivity=rules.model_statistics.output.sensitivity,
        speedups=rules.table3.output.speedups,
        kinematics_timing=rules.kinematics_cost.output[0],
        cost_accuracy=rules.cost_accuracy.output.table,
        tables=list(SUMMARY_TABLES.values()),
        runs=run_summaries(),
        paper_claims=PAPER_STATS.format("claims"),
        paper_md=PAPER_MD,
        why=os.path.join(workflow.basedir, "docs", "why-models-miss.md"),
        split_time=rules.split_time.output.table,
    output:
        report(
            "results/summary.md",
            caption="../report/summary.rst",
            category="Summary",
        ),
    log:
        "logs/summary/summary.log",
    conda:
        CONDA_ENV
    params:
        models=list(MODELS),
        table_names=list(SUMMARY_TABLES),
        alpha=ANALYSIS["alpha"],
        tolerance=ANALYSIS["tolerance"],
        bootstrap=ANALYSIS["bootstrap"],
        traj=MAIN_TRAJ,
        k=MAIN_K,
    script:
        "../scripts/summary.py"
