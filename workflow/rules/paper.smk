# The paper's numbers beside ours (paper_numbers.py, analysis/paper_compare.py): Table 1
# (Section 4.2) with its rows' trends over N, Table 2 (Section 4.2.2), the Section 3.2
# p-values and Table 3 (Section 6), each ratio with a bootstrap interval over runs where the
# runs are kept.


rule compare_paper:
    """Our Table 1, Table 2, Section 3.2 p-values and Table 3 beside the paper's: ratios with
    percentile bootstrap intervals over runs, Table 1's trends over N and its two claims.
    """
    input:
        runs=rules.extract_transitions.output.runs,
        gamma=rules.fit_gamma.output.gamma,
        gamma_interval=rules.gamma_interval.output[0],
        kinematics=rules.model_statistics.output.kinematics,
        speedups=rules.table3.output.speedups,
    output:
        **{key: PAPER_STATS.format(key) for key in PAPER_COMPARISONS},
        **{
            f"{key}_csv": report(
                PAPER_TABLES.format(key),
                caption=f"../report/paper_{key}.rst",
                category="Tables",
                subcategory="The paper's numbers",
            )
            for key in PAPER_COMPARISONS
        },
        md=PAPER_MD,
    log:
        "logs/compare_paper/compare_paper.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        traj=MMC_TRAJ,
        alpha=ANALYSIS["alpha"],
        n_resamples=ANALYSIS["bootstrap"]["resamples"],
        gamma_resamples=ANALYSIS["gamma_resamples"],
        seed=ANALYSIS["bootstrap"]["seed"],
    script:
        "../scripts/compare_paper.py"
