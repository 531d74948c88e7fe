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
    script:
        "../scripts/statistics.py"


rule measure_speedups:
    """Table 3: one run of one model at every N, one thread, JIT excluded, nothing else running
    (the rule takes every core Snakemake has, so the scheduler runs it alone). One job a model,
    so a change to one model re-times only that model. The model runs as its simulation jobs
    run it: its calibration tables and, where it takes it, the motor table."""
    input:
        unpack(model_tables),
        calibration=model_motor,
    output:
        "results/speedups/{model}.parquet",
    log:
        "logs/measure_speedups/{model}.log",
    benchmark:
        "benchmarks/measure_speedups/{model}.tsv"
    wildcard_constraints:
        model="|".join(MODELS),
    conda:
        CONDA_ENV
    threads: lambda wildcards: workflow.cores
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        scenario=SCENARIO,
        seed=SEED,
        calls=lambda wc: SPEEDUP_CALLS[wc.model],
        repeat=ANALYSIS["speedup_repeat"],
        min_time=ANALYSIS["speedup_min_time"],
        max_steps=ANALYSIS["speedup_max_steps"],
    script:
        "../scripts/measure_speedups.py"


rule kinematics_cost:
    """Section 3.2's cost saved by omitting the kinematics: uM-A with and without kinematics
    timed in alternating batches in one job at every N, one thread, JIT excluded, so that the
    machine's drift between jobs falls on both models alike (the rule takes every core, so the
    scheduler runs it alone)."""
    input:
        unpack(pair_inputs),
    output:
        "results/speedups/kinematics_cost.parquet",
    log:
        "logs/kinematics_cost/kinematics_cost.log",
    benchmark:
        "benchmarks/kinematics_cost/kinematics_cost.tsv"
    conda:
        CONDA_ENV
    threads: lambda wildcards: workflow.cores
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        scenario=SCENARIO,
        seed=SEED,
        calls={m: SPEEDUP_CALLS[m] for m in KINEMATICS_PAIR},
        repeats=ANALYSIS["kinematics_timing"]["repeats"],
        batch_s=ANALYSIS["kinematics_timing"]["batch_s"],
        max_steps=ANALYSIS["speedup_max_steps"],
    script:
        "../scripts/kinematics_cost.py"


rule table3:
    """Table 3 from every model's speed-ups, with the paper's values beside ours."""
    input:
        expand(rules.measure_speedups.output[0], model=MODELS),
    output:
        speedups="results/speedups.parquet",
        csv=report(
            "results/tables/table3_speedups.csv",
            caption="../report/table3.rst",
            category="Tables",
        ),
        md="results/tables/table3_speedups.md",
    log:
        "logs/table3/table3.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/table3.py"


rule cohesion:
    """Is each flock one flock? Runs that are one connected group at the first and the last
    step, per spatial model, trajectory and N (from the per-run summaries), and its figure.
    """
    input:
        runs=run_summaries(SPATIAL_MODELS),
    output:
        table="results/stats/cohesion.parquet",
        png=report(
            "results/figures/cohesion.png",
            caption="../report/cohesion.rst",
            category="Figures",
            subcategory="Cohesion",
        ),
        svg="results/figures/cohesion.svg",
    log:
        "logs/cohesion/cohesion.log",
    conda:
        CONDA_ENV
    params:
        link=config["sensing"]["range"],
    script:
        "../scripts/cohesion.py"


rule cost_accuracy:
    """The cost-accuracy map (Section 6): every model at its Table 3 speed-up against its error
    (stats.compare's abs_error at the main trajectory and k) against sub-uM and, for the models
    calibrated on uM-A, against uM-A, per N and metric, with the Pareto front marked."""
    input:
        runs=run_summaries(),
        speedups=rules.table3.output.speedups,
    output:
        table="results/stats/cost_accuracy.parquet",
        csv=report(
            "results/tables/cost_accuracy.csv",
            caption="../report/cost_accuracy_table.rst",
            category="Tables",
        ),
        png=report(
            f"{FIGDIR}/cost_accuracy.png",
            caption="../report/cost_accuracy.rst",
            category="Figures",
            subcategory="Comparisons",
        ),
        svg=f"{FIGDIR}/cost_accuracy.svg",
    log:
        "logs/cost_accuracy/cost_accuracy.log",
    conda:
        CONDA_ENV
    params:
        traj=MAIN_TRAJ,
        k=MAIN_K,
    script:
        "../scripts/cost_accuracy.py"


rule split_time:
    """How long is each flock split? Per spatial model and N, the fraction of steps after
    k_start at which the flock is in more than one group, and the eq. 5 means over every step
    against those over the one-group steps (flockpipe.analysis.split_time), at the main trajectory and k.
    """
    input:
        runs=run_summaries(SPATIAL_MODELS),
    output:
        table="results/stats/split_time.parquet",
        csv=report(
            "results/tables/split_time.csv",
            caption="../report/split_time.rst",
            category="Tables",
        ),
    log:
        "logs/split_time/split_time.log",
    conda:
        CONDA_ENV
    params:
        traj=MAIN_TRAJ,
        k=MAIN_K,
        seed=SEED,
    script:
        "../scripts/split_time.py"
