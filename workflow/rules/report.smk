# results/summary.md (tables, p-values, model errors, the paper's conclusions) and the
# Snakemake report: `snakemake --report results/report.html` after `snakemake -j2 all`.


report: "../report/workflow.rst"


# Tables of uM-C and uM-R; each is taken from the first candidate that a rule makes.
TABLE_CANDIDATES = {
    "Cohesion: runs that are one group (first and last step), per model and N": [
        "results/stats/cohesion.parquet"
    ],
    "Table 1: recorded uM-C transition probabilities": [
        "results/tables/table1.csv",
        "results/tables/table1_transitions.csv",
        "results/calibration/transitions.parquet",
    ],
    "Table 2: uM-C Gamma from system identification": [
        "results/tables/table2.csv",
        "results/tables/table2_gamma.csv",
        "results/calibration/gamma.parquet",
    ],
    "uM-C system identification, evaluated (Section 4.2.2)": [
        "results/tables/sysid_eval.csv"
    ],
    "uM-R lattice spacing d(N) (Section 5.2.2, eqs. 18, 21)": [
        "results/calibration/lattice.parquet"
    ],
}
EXTRA_TABLES = {
    name: next(p for p in paths if producer(p))
    for name, paths in TABLE_CANDIDATES.items()
    if any(producer(p) for p in paths)
}


rule summary:
    """results/summary.md: every table, p-value and model error, and each conclusion of the
    paper's Sections 3.2 and 6 marked reproduced or not, with the numbers behind it."""
    input:
        errors="results/stats/model_errors.parquet",
        kinematics="results/stats/kinematics_test.parquet",
        sensitivity="results/stats/sensitivity.parquet",
        speedups="results/speedups.parquet",
        tables=list(EXTRA_TABLES.values()),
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
        models=AVAILABLE_MODELS,
        table_names=list(EXTRA_TABLES),
        alpha=ANALYSIS["alpha"],
        tol=ANALYSIS["tolerance"],
        traj=MAIN_TRAJ,
        k=MAIN_K,
    script:
        "../scripts/summary.py"


ALL_TARGETS.append("results/summary.md")
