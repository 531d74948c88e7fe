# uM-A (Section 3): every N and trajectory, with and without kinematics, and the per-run summary.


rule simulate_mma:
    input:
        unpack(model_tables),
        calibration=model_motor,
    output:
        metrics=SIM_METRICS,
        traj=SIM_TRAJ,
    log:
        "logs/simulate_mma/{model}_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_mma/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model=one_of(MMA_MODELS),
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 500 + int(wc.n) * 40,
        runtime=10,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["mma"],
        ks=lambda wc: metric_ks(wc.n),
    script:
        "../scripts/simulate_model.py"


rule simulate_mma_uncalibrated:
    """uM-A with coefficient 1 and the nominal sensor sigmas, no sub-uM calibration: the
    baseline against which calibration is judged (calibration_effect)."""
    output:
        metrics="results/sim/{model}-uncal/{traj}/N{n}.metrics.parquet",
    log:
        "logs/simulate_mma/{model}-uncal_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_mma/{model}-uncal_{traj}_N{n}.tsv"
    wildcard_constraints:
        model="mma",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 500 + int(wc.n) * 40,
        runtime=10,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["mma"],
        ks=lambda wc: metric_ks(wc.n),
    script:
        "../scripts/simulate_model.py"


rule calibration_effect:
    """sub-uM, uM-A calibrated and uM-A with coefficient 1 side by side (eq. 5, every N and
    trajectory): does the calibration of Section 3.2 bring uM-A closer to sub-uM?"""
    input:
        submicro=[sim_metrics("submicro", t, n) for t in TRAJS for n in N_ROBOTS],
        calibrated=[sim_metrics("mma", t, n) for t in TRAJS for n in N_ROBOTS],
        uncalibrated=[
            rules.simulate_mma_uncalibrated.output.metrics.format(
                model="mma", traj=t, n=n
            )
            for t in TRAJS
            for n in N_ROBOTS
        ],
    output:
        report(
            "results/tables/calibration_effect.csv",
            caption="../report/calibration_effect.rst",
            category="Tables",
        ),
    log:
        "logs/calibration_effect/effect.log",
    conda:
        CONDA_ENV
    params:
        cases=[[t, n] for t in TRAJS for n in N_ROBOTS],
        k_start=config["experiment"]["k_start"],
        k=min(config["metrics"]["k"]),
    script:
        "../scripts/calibration_effect.py"


rule summarise_runs:
    input:
        metrics=lambda wc: [
            sim_metrics(wc.model, t, n) for t in TRAJS for n in N_ROBOTS
        ],
        traj=lambda wc: (
            [sim_traj(wc.model, t, n) for t in TRAJS for n in N_ROBOTS]
            if wc.model in SPATIAL_MODELS
            else []
        ),
    output:
        "results/summary/{model}.runs.parquet",
    log:
        "logs/summarise_runs/{model}.log",
    conda:
        CONDA_ENV
    params:
        k_start=config["experiment"]["k_start"],
        sensing_range=config["sensing"]["range"],
        k=min(config["metrics"]["k"]),
        D=config["controller"]["D"],
        eps=config["metrics"]["eps"],
    script:
        "../scripts/summarise_runs.py"
