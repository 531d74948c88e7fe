# Figures 1-6, 14 and 15 of the paper (PNG + SVG; GIFs of one run); MODEL_FIGURES and
# SNAPSHOT_FIGURES are in common.smk.

SNAP_N = min(N_ROBOTS, key=lambda n: abs(n - ANALYSIS["snapshot_n_robots"]))


rule figure_potential:
    """Figure 1: potential (eq. 1) and action function (eq. 2) with the ideal range."""
    output:
        png=report(
            f"{FIGDIR}/fig01_potential.png",
            caption="../report/fig1.rst",
            category="Figures",
            subcategory="2 Scenario",
        ),
        svg=f"{FIGDIR}/fig01_potential.svg",
    log:
        "logs/figures/fig01.log",
    conda:
        CONDA_ENV
    params:
        D=config["controller"]["D"],
        eps=config["metrics"]["eps"],
        z_min=config["controller"]["z_min"],
        range=config["sensing"]["range"],
    script:
        "../scripts/figure_potential.py"


rule figure_snapshot:
    """Figures 2 (sub-uM) and 3 (uM-A): top-down view of a flock on the figure eight, and a GIF."""
    input:
        traj=lambda wc: sim_traj(wc.model, "eight", SNAP_N),
    output:
        png=report(
            f"{FIGDIR}/fig{{num}}_{{model}}_snapshot.png",
            caption="../report/fig_snapshot.rst",
            category="Figures",
            subcategory="2-3 Snapshots",
        ),
        svg=f"{FIGDIR}/fig{{num}}_{{model}}_snapshot.svg",
        gif=report(
            f"{FIGDIR}/fig{{num}}_{{model}}_animation.gif",
            caption="../report/fig_animation.rst",
            category="Figures",
            subcategory="2-3 Snapshots",
        ),
    log:
        "logs/figures/fig{num}_{model}.log",
    wildcard_constraints:
        num="|".join(SNAPSHOT_FIGURES),
        model="|".join(SNAPSHOT_FIGURES.values()),
    conda:
        CONDA_ENV
    params:
        scenario=SCENARIO,
        model=lambda wc: wc.model,
        number=lambda wc: paper_number(wc.num),
        n=SNAP_N,
        frames=ANALYSIS["gif_frames"],
        fps=ANALYSIS["gif_fps"],
    script:
        "../scripts/figure_snapshot.py"


rule figure_models:
    """Figures 4, 14 and 15: models side by side, mean and std over runs versus N or k."""
    input:
        lambda wc: run_summaries(MODEL_FIGURES[wc.fig][1]),
    output:
        png=report(
            f"{FIGDIR}/fig{{fig}}.png",
            caption="../report/fig_models.rst",
            category="Figures",
            subcategory="Comparisons",
        ),
        svg=f"{FIGDIR}/fig{{fig}}.svg",
    log:
        "logs/figures/fig{fig}.log",
    wildcard_constraints:
        fig="|".join(MODEL_FIGURES),
    conda:
        CONDA_ENV
    params:
        number=lambda wc: paper_number(wc.fig),
        metric=lambda wc: MODEL_FIGURES[wc.fig][0],
        models=lambda wc: MODEL_FIGURES[wc.fig][1],
        x=lambda wc: MODEL_FIGURES[wc.fig][2],
        traj=MAIN_TRAJ,
        k=MAIN_K,
        n=SENS_N,
    script:
        "../scripts/figure_models.py"


rule figure_kinematics:
    """Figure 5: uM-A with vs without kinematics on M_c, with the Mann-Whitney p-values."""
    input:
        runs=run_summaries(["mma", "mma-nokin"]),
        tests=rules.model_statistics.output.kinematics,
    output:
        png=report(
            f"{FIGDIR}/fig05_kinematics_mc.png",
            caption="../report/fig5.rst",
            category="Figures",
            subcategory="3 uM-A",
        ),
        svg=f"{FIGDIR}/fig05_kinematics_mc.svg",
    log:
        "logs/figures/fig05.log",
    conda:
        CONDA_ENV
    params:
        traj=MAIN_TRAJ,
        k=MAIN_K,
    script:
        "../scripts/figure_kinematics.py"


rule figure_zones:
    """Figure 6: the uM-C zones and transition zones to scale; V measured in uM-A at SNAP_N."""
    input:
        traj=sim_traj("mma", "eight", SNAP_N),
    output:
        png=report(
            f"{FIGDIR}/fig06_mmc_zones.png",
            caption="../report/fig6.rst",
            category="Figures",
            subcategory="4 uM-C",
        ),
        svg=f"{FIGDIR}/fig06_mmc_zones.svg",
    log:
        "logs/figures/fig06.log",
    conda:
        CONDA_ENV
    params:
        D=config["controller"]["D"],
        eps=config["metrics"]["eps"],
        R_S=config["sensing"]["range"],
        R_p=config["mmc"]["R_p"],
        T=config["sensing"]["control_period"],
        k_start=config["experiment"]["k_start"],
    script:
        "../scripts/figure_zones.py"
