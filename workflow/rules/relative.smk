# uM-R (Section 5): neighbour PDFs and GMMs from uM-A trajectories (5.2.1), the lattice spacing
# d(N) (5.2.2), the relative model with either neighbourhood, and Figures 9A/B, 10, 11A/B, 13.

MMR = config["mmr"]
# Figures 9 and 10 show the smallest flock (N = 4 in the paper).
MMR_FIG_N = min(N_ROBOTS)
MMR_GMM_PART = "results/calibration/gmm/{traj}/N{n}.parquet"


rule neighbour_pdfs:
    """Binned PDFs of the neighbours' body-frame positions in uM-A, every N and trajectory (Fig. 9)."""
    input:
        [sim_traj("mma", t, n) for t in TRAJS for n in N_ROBOTS],
    output:
        "results/calibration/pdf.parquet",
    log:
        "logs/neighbour_pdfs/pdf.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=3000,
        runtime=15,
    params:
        k_start=config["experiment"]["k_start"],
        radius=config["sensing"]["range"],
        bin_width=MMR["pdf"]["bin_width"],
    script:
        "../scripts/neighbour_pdfs.py"


rule fit_gmm:
    """GMMs with K = N_ngb .. N on a seeded subsample of uM-A neighbour positions; best silhouette."""
    input:
        traj=sim_traj("mma", "{traj}", "{n}"),
    output:
        MMR_GMM_PART,
    log:
        "logs/fit_gmm/{traj}_N{n}.log",
    benchmark:
        "benchmarks/fit_gmm/{traj}_N{n}.tsv"
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=3000,
        runtime=lambda wc: 5 + int(wc.n) // 5,
    params:
        seed=SEED,
        k_start=config["experiment"]["k_start"],
        radius=config["sensing"]["range"],
        D=config["controller"]["D"],
        n_init=MMR["gmm"]["n_init"],
        max_iter=MMR["gmm"]["max_iter"],
        subsample=MMR["gmm"]["subsample"],
        silhouette_sample=MMR["gmm"]["silhouette_sample"],
    script:
        "../scripts/fit_gmm.py"


rule gmm_table:
    """One table of every GMM fitted (weights, means, covariances, silhouette of every K)."""
    input:
        [MMR_GMM_PART.format(traj=t, n=n) for t in TRAJS for n in N_ROBOTS],
    output:
        MMR_GMM,
    log:
        "logs/fit_gmm/gmm_table.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/gmm_table.py"


rule lattice_geometry:
    """N_ngb (eqs. 15-18) and the lattice spacing d(N) (eqs. 19-21, Nelder-Mead from d0)."""
    output:
        MMR_LATTICE,
    log:
        "logs/lattice_geometry/lattice.log",
    conda:
        CONDA_ENV
    params:
        ns=N_ROBOTS,
        D=config["controller"]["D"],
        radius=config["sensing"]["range"],
        d0=MMR["lattice"]["d0"],
    script:
        "../scripts/lattice_geometry.py"


rule simulate_mmr:
    """uM-R with the GMM or lattice neighbourhood: REPS['mmr'] runs of one N and trajectory."""
    input:
        unpack(model_tables),
        calibration=model_motor,
    output:
        metrics=SIM_METRICS,
    log:
        "logs/simulate_mmr/{model}_{traj}_N{n}.log",
    benchmark:
        "benchmarks/simulate_mmr/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model=one_of(MMR_MODELS),
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        scenario=SCENARIO,
        seed=SEED,
        runs=REPS["mmr"],
        ks=lambda wc: metric_ks(wc.n),
        options={"lattice_noise": MMR["lattice"]["noise"]},
    script:
        "../scripts/simulate_model.py"


rule figure_neighbour_pdf:
    """Figures 9A (static) and 9B (figure eight): neighbour PDF of the smallest flock."""
    input:
        rules.neighbour_pdfs.output[0],
    output:
        png=report(
            "results/figures/fig09{panel}_pdf_{traj}.png",
            caption="../report/fig09.rst",
            category="Figures",
            subcategory="5 uM-R",
        ),
        svg="results/figures/fig09{panel}_pdf_{traj}.svg",
    log:
        "logs/figures/fig09{panel}_{traj}.log",
    wildcard_constraints:
        panel="a|b",
    conda:
        CONDA_ENV
    params:
        n=MMR_FIG_N,
        radius=config["sensing"]["range"],
        title=lambda wc: f"Figure 9{wc.panel.upper()}",
    script:
        "../scripts/figure_neighbour_pdf.py"


rule figure_gmm:
    """Figure 10: the selected GMM of the smallest flock on the figure eight, over its PDF."""
    input:
        gmm=rules.gmm_table.output[0],
        pdf=rules.neighbour_pdfs.output[0],
    output:
        png=report(
            "results/figures/fig10_gmm_eight.png",
            caption="../report/fig10.rst",
            category="Figures",
            subcategory="5 uM-R",
        ),
        svg="results/figures/fig10_gmm_eight.svg",
    log:
        "logs/figures/fig10.log",
    conda:
        CONDA_ENV
    params:
        n=MMR_FIG_N,
        traj="eight",
        radius=config["sensing"]["range"],
    script:
        "../scripts/figure_gmm.py"


rule figure_mmr:
    """Figures 11A/B and 13: uM-R against uM-A versus N (k = 3, figure eight)."""
    input:
        lambda wc: run_summaries(MMR_FIGURES[wc.fig][1]),
    output:
        png=report(
            "results/figures/fig{fig}.png",
            caption="../report/fig_mmr.rst",
            category="Figures",
            subcategory="5 uM-R",
        ),
        svg="results/figures/fig{fig}.svg",
    log:
        "logs/figures/fig{fig}.log",
    wildcard_constraints:
        fig="|".join(MMR_FIGURES),
    conda:
        CONDA_ENV
    params:
        metric=lambda wc: MMR_FIGURES[wc.fig][0],
        models=lambda wc: MMR_FIGURES[wc.fig][1],
        traj="eight",
        k=min(config["metrics"]["k"]),
        title=lambda wc: f"Figure {wc.fig.split('_')[0].upper()}",
    script:
        "../scripts/figure_mmr.py"
