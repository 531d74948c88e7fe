# uM-C (Section 4): recorded transition probabilities (Table 1), perturbation experiments and the
# system identification of Gamma (Table 2), the stochastic uM-C and its mean-field counterpart,
# Figures 7 and 8 and the mean-field comparison.

SYSID = lookup(dpath="mmc/sysid", within=config)
MMC_TRAJ = "eight"  # the trajectory of Table 1, Table 2 and Figures 7, 8


# Perturbation experiments of the system identification, one pair of tables per N.
PERT_METRICS = "results/calibration/perturbation/N{n}.metrics.parquet"
PERT_SPEED = "results/calibration/perturbation/N{n}.speed.parquet"
# What eq. 13's fit reads, for Table 2 and for its interval alike.
SYSID_FIT = {
    "scenario": SCENARIO,
    "traj": MMC_TRAJ,
    "k": min(config["metrics"]["k"]),
    "gamma0": SYSID["gamma0"],
    "max_calls": SYSID["max_calls"],
    "tolerance": SYSID["tolerance"],
    "init": config["mmc"]["init"],
    "R_p": config["mmc"]["R_p"],
}


rule extract_transitions:
    """Table 1: p_R-F, p_F-R, p_F-A, p_A-F and their counts from uM-A trajectories (k >= k_start),
    and the counts of each run (for the bootstrap over runs of compare_paper)."""
    input:
        traj=[sim_traj("mma", t, n) for t in TRAJS for n in MMC_N],
    output:
        table="results/calibration/transitions.parquet",
        runs="results/calibration/transition_runs.parquet",
        csv=report(
            "results/tables/table1_transitions.csv",
            caption="../report/table1.rst",
            category="Tables",
        ),
    log:
        "logs/extract_transitions/transitions.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=4000,
        runtime=15,
    params:
        D=config["controller"]["D"],
        eps=config["metrics"]["eps"],
        R_S=config["sensing"]["range"],
        k_start=config["experiment"]["k_start"],
        dt=config["sensing"]["control_period"],
        main_traj=MMC_TRAJ,
    script:
        "../scripts/extract_transitions.py"


rule perturbation_mma:
    """Perturbation experiments (Section 4.2.2): L uM-A runs from random placement at one N,
    with the same motor calibration as the other uM-A runs."""
    input:
        calibration=motor_calibration,
    output:
        metrics=PERT_METRICS,
        speed=PERT_SPEED,
    log:
        "logs/perturbation_mma/N{n}.log",
    benchmark:
        "benchmarks/perturbation_mma/N{n}.tsv"
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 800 + int(wc.n) * 60,
        runtime=15,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["perturbation"],
        traj=MMC_TRAJ,
        ks=lambda wc: config["metrics"]["k"],
    script:
        "../scripts/perturbation_runs.py"


rule fit_gamma:
    """Table 2: Gamma by Nelder-Mead (eq. 13) on the fit N; evaluated at the unseen n_eval too."""
    input:
        metrics=expand(PERT_METRICS, n=SYSID["n_robots"]),
        speed=expand(PERT_SPEED, n=SYSID["n_robots"]),
        eval=expand(PERT_METRICS, n=SYSID["n_eval"]),
    output:
        gamma="results/calibration/gamma.parquet",
        csv=report(
            "results/tables/table2_gamma.csv",
            caption="../report/table2.rst",
            category="Tables",
        ),
        eval="results/tables/sysid_eval.csv",
    log:
        "logs/fit_gamma/gamma.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=15,
    params:
        **SYSID_FIT,
    script:
        "../scripts/fit_gamma.py"


rule gamma_interval:
    """Table 2's 95 % percentile interval: Gamma refitted (eq. 13) on the fit N's perturbation
    runs resampled within each N, V of eq. 8 recomputed from the resampled runs."""
    input:
        metrics=rules.fit_gamma.input.metrics,
        speed=rules.fit_gamma.input.speed,
        gamma=rules.fit_gamma.output.gamma,
    output:
        "results/calibration/gamma_interval.parquet",
    log:
        "logs/gamma_interval/gamma_interval.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        **SYSID_FIT,
        n_resamples=config["analysis"]["gamma_resamples"],
        seed=config["analysis"]["bootstrap"]["seed"],
    script:
        "../scripts/gamma_interval.py"


rule simulate_mmc:
    """uM-C (recorded or geometric) and the mean-field model at one N and trajectory."""
    input:
        unpack(model_tables),
        calibration=model_motor,
    output:
        metrics=SIM_METRICS,
    log:
        "logs/simulate_mmc/{model}_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_mmc/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model=one_of(MMC_MODELS),
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["mmc"],
        ks=lambda wc: metric_ks(wc.n),
        options={"init": config["mmc"]["init"], "R_p": config["mmc"]["R_p"]},
    script:
        "../scripts/simulate_model.py"


rule figure_mmc:
    """Figures 7 and 8 and the mean-field comparison; differences of uM-C to uM-A per N."""
    input:
        [sim_metrics(m, MMC_TRAJ, n) for m in ["mma", *MMC_MODELS] for n in MMC_N],
    output:
        fig07=report(
            "results/figures/fig07_mmc_recorded.png",
            caption="../report/fig07.rst",
            category="Figures",
            subcategory="4 uM-C",
        ),
        fig07_svg="results/figures/fig07_mmc_recorded.svg",
        fig08=report(
            "results/figures/fig08_mmc_geometric.png",
            caption="../report/fig08.rst",
            category="Figures",
            subcategory="4 uM-C",
        ),
        fig08_svg="results/figures/fig08_mmc_geometric.svg",
        meanfield=report(
            "results/figures/fig_meanfield_mmc.png",
            caption="../report/fig_meanfield.rst",
            category="Figures",
            subcategory="4 uM-C",
        ),
        meanfield_svg="results/figures/fig_meanfield_mmc.svg",
        csv="results/tables/mmc_accuracy.csv",
    log:
        "logs/figure_mmc/figures.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        k=min(config["metrics"]["k"]),
        k_start=config["experiment"]["k_start"],
        curve_n=min(MMC_N, key=lambda n: abs(n - 20)),
    script:
        "../scripts/figure_mmc.py"
