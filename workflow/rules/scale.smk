# Flocks of thousands: uM-A with the cell list on the figure eight, metrics only.
# Optional target `scale`, not part of `all`: snakemake -j1 scale

SCALE_N = lookup(dpath="scale/n_robots", within=config)


rule simulate_scale:
    input:
        calibration=model_motor,
    output:
        metrics="results/scale/{model}/{traj}/N{n}.metrics.parquet",
    log:
        "logs/simulate_scale/{model}_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_scale/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model="mma",
        traj="eight",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 1000 + int(wc.n) // 10,
        runtime=lambda wc: 10 + int(wc.n) // 200,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=lookup(dpath="scale/runs", within=config),
        ks=config["metrics"]["k"],
    script:
        "../scripts/simulate_model.py"


rule summarise_scale:
    input:
        [
            rules.simulate_scale.output.metrics.format(model="mma", traj="eight", n=n)
            for n in SCALE_N
        ],
    output:
        "results/scale/{model}.runs.parquet",
    log:
        "logs/summarise_scale/{model}.log",
    wildcard_constraints:
        model="mma",
    conda:
        CONDA_ENV
    params:
        k_start=config["experiment"]["k_start"],
    script:
        "../scripts/summarise_runs.py"


rule scale:
    input:
        "results/scale/mma.runs.parquet",
