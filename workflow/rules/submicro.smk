# sub-uM (Section 2): the MuJoCo ground truth in both modes, and the uM-A motor calibration
# fitted from its logs (Section 3.2). Recalibrate with `snakemake -j2 calibrate_motor`.

SUBMICRO_PHYSICS = [
    "physics_timestep",
    "floor_friction",
    "wheel_kv",
    "wheel_torque",
    "contact_timeconst",
]


rule simulate_submicro:
    """REPS['submicro'] runs of one N and trajectory, spread over the job's threads as processes."""
    output:
        metrics=SIM_METRICS,
        traj=SIM_TRAJ,
        log="results/sim/{model}/{traj}/N{n}.log.parquet",
    log:
        "logs/simulate_submicro/{model}_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_submicro/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model=one_of(stage_models("submicro")),
    conda:
        CONDA_ENV
    threads: config["submicro"]["threads"]
    resources:
        mem_mb=lambda wc, threads: 600 * threads + int(wc.n) * 60,
        runtime=lambda wc: 5 + int(wc.n) // 2,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["submicro"],
        ks=lambda wc: metric_ks(wc.n),
        physics={k: config["submicro"][k] for k in SUBMICRO_PHYSICS},
    script:
        "../scripts/simulate_submicro.py"


rule calibrate_motor:
    """uM-A's motor coefficient and aggregated sensor sigmas from the full sub-uM logs (Section 3.2)."""
    input:
        [
            rules.simulate_submicro.output.log.format(model="submicro", traj=t, n=n)
            for t in TRAJS
            for n in N_ROBOTS
        ],
    output:
        "results/calibration/motor.parquet",
    log:
        "logs/calibrate_motor/motor.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        scenario=SCENARIO,
        seed=SEED,
        k_start=config["experiment"]["k_start"],
        protocol=config["mma"]["motor_protocol"],
        hold=config["mma"]["motor_hold"],
        levels=config["mma"]["motor_levels"],
        physics={k: config["submicro"][k] for k in SUBMICRO_PHYSICS},
    script:
        "../scripts/calibrate_motor.py"
