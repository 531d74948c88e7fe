# Small settings for CI and the workflow tests: use on top of config/config.yaml,
#   snakemake -j2 all --configfile config/test.yaml --directory <scratch dir>
# Only the keys below differ from the paper's experiment.
experiment:
  n_robots: [4, 10]
  n_steps: 200
  k_start: 50
  repetitions:
    submicro: 2
    mma: 3
    mmc: 4
    mmr: 4
    perturbation: 3

metrics:
  eps: 0.15
  k: [3]
  sensitivity:
    n_robots: 10
    k: [3, 5]

mmc:
  n_robots: [4, 10]
  R_p: 0.14
  init: paper
  sysid:
    n_robots: [4, 10]
    n_eval: [10]
    max_calls: 200
    tolerance: 0.001
    gamma0: [0.5, 0.5, 0.5, 0.5]

mmr:
  gmm:
    n_init: 2
    max_iter: 50
    subsample: 2000
    silhouette_sample: 500
  lattice:
    d0: 0.5
    noise: 0.2

# Table 3 and the GIFs at test size: timed runs (at least 5) repeated for 0.05 s instead of 2 s
# (nine measure_speedups jobs, each alone on the machine), ten GIF frames instead of sixty;
# Table 2's interval from 20 refits instead of 200; the kinematics cost from 4 batches of 0.02 s
# instead of 12 of 0.25 s.
analysis:
  speedup_min_time: 0.05
  gamma_resamples: 20
  kinematics_timing:
    repeats: 4
    batch_s: 0.02
  gif_frames: 10
  bootstrap:
    resamples: 999
    seed: 2023

# The design target at test size: N = 10, three settings of K_u and one more of k_nav, the
# ground truth, uM-A and uM-R (which K_u reaches and k_nav does not), the test repetitions, an
# optimiser of two generations of four candidates.
design:
  parameters:
    - {name: controller.k_u, values: [0.4, 0.6, 0.8]}
    - {name: controller.k_nav, values: [0.05, 0.1]}
  n_robots: 10
  models: [submicro, mma, mmr-gmm]
  optimiser:
    popsize: 2
    maxiter: 1
