# Statistics (Section 3.2), model errors, sensitivity to k (Section 6), speed-ups (Table 3).


include: "analysis_helpers.smk"


rule model_statistics:
    """Mann-Whitney U tests of uM-A with vs without kinematics (Section 3.2), every model's error
    against its reference per N, k and metric, and the sensitivity subset (Section 6).
    """
    input:
        run_summaries(),
    output:
        errors="results/stats/model_errors.parquet",
        kinematics="results/stats/kinematics_test.parquet",
        sensitivity="results/stats/sensitivity.parquet",
        errors_csv=report(
            "results/tables/model_errors.csv",
            caption="../report/model_errors.rst",
            category="Tables",
        ),
        kinematics_csv=report(
            "results/tables/mann_whitney_kinematics.csv",
            caption="../report/kinematics_test.rst",
            category="Tables",
        ),
        sensitivity_csv=report(
            "results/tables/sensitivity.csv",
            caption="../report/sensitivity.rst",
            category="Tables",
        ),
    log:
        "logs/model_statistics/stats.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        traj=MAIN_TRAJ,
        k=MAIN_K,
        sens_n=SENS_N,
        sens_k=SENS_K,
        code=code_fingerprint("stats.py", "io.py"),
    script:
        "../scripts/statistics.py"


rule measure_speedups:
    """Table 3: one run of every model at every N, one thread, JIT excluded, nothing else running
    (the rule takes every core Snakemake has, so the scheduler runs it alone)."""
    input:
        lambda wc: sorted(
            {p for call in SPEEDUP_CALLS.values() for p in call["inputs"].values()}
        ),
        kernels=ancient(rules.warm_kernels.output),
    output:
        speedups="results/speedups.parquet",
        csv=report(
            "results/tables/table3_speedups.csv",
            caption="../report/table3.rst",
            category="Tables",
        ),
        md="results/tables/table3_speedups.md",
    log:
        "logs/measure_speedups/speedups.log",
    benchmark:
        "benchmarks/measure_speedups/speedups.tsv"
    conda:
        CONDA_ENV
    threads: workflow.cores
    resources:
        mem_mb=4000,
        runtime=30,
    params:
        calls=SPEEDUP_CALLS,
        repeat=ANALYSIS["speedup_repeat"],
        min_time=ANALYSIS["speedup_min_time"],
        max_steps=ANALYSIS["speedup_max_steps"],
        code=code_fingerprint(*CODE_CORE, "models", "speedups.py"),
    script:
        "../scripts/measure_speedups.py"


ALL_TARGETS.extend(
    [
        "results/stats/model_errors.parquet",
        "results/tables/mann_whitney_kinematics.csv",
        "results/tables/sensitivity.csv",
        "results/tables/table3_speedups.md",
    ]
)
