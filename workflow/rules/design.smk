# Design with the models (docs/design-study.md): each parameter of config `design` varied alone
# through the models that run the controller, each cheaper model's agreement with sub-uM, and
# an optimiser of the gains in uM-A whose best setting is checked in sub-uM.
# Optional target `design`, not part of `all`: snakemake -j2 design
include: "design_helpers.smk"


rule design_run:
    """One model at one setting of the study: per run, eq. 5 means of M_c and M_d and the
    flock's cohesion, and the CPU seconds of the simulation."""
    input:
        unpack(lambda wc: DESIGN_TABLES.get(wc.model, {})),
        calibration=model_motor,
    output:
        "results/design/runs/{model}/{setting}.parquet",
    log:
        "logs/design_run/{model}_{setting}.log",
    benchmark:
        "benchmarks/design_run/{model}_{setting}.tsv"
    wildcard_constraints:
        model="|".join(DESIGN["models"]),
        setting="|".join(map(re.escape, DESIGN_SETTINGS)),
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 1000 + DESIGN["n_robots"] * 60,
        runtime=lambda wc: 5 + DESIGN["n_robots"] // 2,
    params:
        **DESIGN_SCRIPT_PARAMS,
        runs=lambda wc: design_runs(wc.model),
        change=lambda wc: DESIGN_SETTINGS[wc.setting],
        options=lambda wc: design_options(wc.model),
        setting=lambda wc: wc.setting,
    script:
        "../scripts/design_run.py"


rule design_study:
    """Every run of the study in one table, and the response per model, parameter and value."""
    input:
        [f"results/design/runs/{m}/{s}.parquet" for m, s in DESIGN_RUN_SETS],
    output:
        runs="results/design/runs.parquet",
        response="results/design/response.parquet",
    log:
        "logs/design_study/study.log",
    conda:
        CONDA_ENV
    params:
        rows=[list(row) for row in DESIGN_ROWS],
    script:
        "../scripts/design_study.py"


rule design_optimise:
    """Differential evolution over the gains of design.optimiser.bounds in uM-A: the largest
    M_d under the cohesion constraint, every candidate recorded."""
    input:
        calibration=model_motor,
    output:
        "results/design/optimiser/{model}.parquet",
    log:
        "logs/design_optimise/{model}.log",
    benchmark:
        "benchmarks/design_optimise/{model}.tsv"
    wildcard_constraints:
        model=DESIGN_OPT["model"],
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 1000 + DESIGN["n_robots"] * 60,
        runtime=30,
    params:
        **DESIGN_SCRIPT_PARAMS,
        runs=DESIGN_OPT["runs"] or REPS["mma"],
        bounds=DESIGN_OPT["bounds"],
        popsize=DESIGN_OPT["popsize"],
        maxiter=DESIGN_OPT["maxiter"],
        min_one_group=DESIGN["min_one_group"],
    script:
        "../scripts/design_optimise.py"


rule design_check:
    """sub-uM at the optimiser's best setting, or at the config's (`default`)."""
    input:
        optimiser=lambda wc: DESIGN_OPTIMISER if wc.which == "optimum" else [],
    output:
        "results/design/check/{model}/{which}.parquet",
    log:
        "logs/design_check/{model}_{which}.log",
    benchmark:
        "benchmarks/design_check/{model}_{which}.tsv"
    wildcard_constraints:
        model=GROUND_TRUTH,
        which="default|optimum",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 1000 + DESIGN["n_robots"] * 60,
        runtime=lambda wc: 5 + DESIGN["n_robots"] // 2,
    params:
        **DESIGN_SCRIPT_PARAMS,
        runs=DESIGN_OPT["check_runs"] or REPS["submicro"],
        change={},
        options=lambda wc: design_options(wc.model),
        setting=lambda wc: wc.which,
    script:
        "../scripts/design_run.py"


rule design_agreement:
    """Each cheaper model against sub-uM (Spearman, best setting, CPU seconds, with bootstrap
    intervals over runs), the optimum against the default in sub-uM (Mann-Whitney U, a Wilson
    interval on cohesion), and the summary section of both."""
    input:
        response=rules.design_study.output.response,
        runs=rules.design_study.output.runs,
        optimiser=DESIGN_OPTIMISER,
        default=DESIGN_CHECKS[0],
        optimum=DESIGN_CHECKS[1],
    output:
        agreement=report(
            "results/design/agreement.csv",
            caption="../report/design_agreement.rst",
            category="Design",
        ),
        check="results/design/check.csv",
        summary="results/design/summary.md",
    log:
        "logs/design_agreement/agreement.log",
    conda:
        CONDA_ENV
    params:
        min_one_group=DESIGN["min_one_group"],
        alpha=config["analysis"]["alpha"],
        resamples=DESIGN["resamples"],
        seed=SEED,
        context={
            "resamples": DESIGN["resamples"],
            "n_robots": DESIGN["n_robots"],
            "trajectory": DESIGN["trajectory"],
            "k": DESIGN_K,
            "min_one_group": DESIGN["min_one_group"],
            "alpha": config["analysis"]["alpha"],
            "optimiser_model": DESIGN_OPT["model"],
            "check_model": GROUND_TRUTH,
            "runs": {m: design_runs(m) for m in DESIGN["models"]},
        },
    script:
        "../scripts/design_agreement.py"


rule figure_design:
    """M_c, M_d and cohesion against each parameter, one line per model, spread over runs."""
    input:
        rules.design_study.output.response,
    output:
        png=report(
            "results/figures/design_response.png",
            caption="../report/design_response.rst",
            category="Design",
        ),
        svg="results/figures/design_response.svg",
    log:
        "logs/figures/design_response.log",
    conda:
        CONDA_ENV
    params:
        min_one_group=DESIGN["min_one_group"],
        config_values={
            p["name"]: config["controller"][p["name"].split(".", 1)[1]]
            for p in DESIGN["parameters"]
        },
        models=DESIGN["models"],
    script:
        "../scripts/figure_design.py"


rule design:
    """The design study: its tables, the optimiser's check, the summary section and figure."""
    input:
        rules.design_study.output.runs,
        rules.design_agreement.output.agreement,
        rules.design_agreement.output.check,
        rules.design_agreement.output.summary,
        *figure_paths("design_response"),
