# A small study of your own: a stronger navigational feedback (k_nav 0.2 instead of 0.1) on
# flocks of 4 and 20 robots, 30 s runs, few repetitions. It takes a few minutes on two cores.
# Apply it on top of config/config.yaml (the target comes first: --configfile takes every word
# after it as a config file):
#   snakemake -j2 all --configfile config/examples/small-study.yaml --directory /tmp/small-study
# Only the keys below differ from the paper's experiment; lists replace the paper's lists.
controller:
  k_nav: 0.2

experiment:
  n_robots: [4, 20]
  n_steps: 600 # 30 s
  k_start: 100 # eq. 5 averages over k >= 100 (5 s)
  repetitions:
    submicro: 2
    mma: 4
    mmc: 8
    mmr: 8
    perturbation: 3

metrics:
  sensitivity:
    n_robots: 20
    k: [3, 5, 10]

mmc:
  n_robots: [4, 8, 20] # must contain every N of experiment.n_robots (Table 1 adds N = 8)
  sysid:
    n_robots: [4]
    n_eval: [20]
    max_calls: 200
    tolerance: 0.001

mmr:
  gmm:
    n_init: 2
    max_iter: 50
    subsample: 2000
    silhouette_sample: 500

analysis:
  speedup_min_time: 0.05 # time each model for 0.05 s instead of 2 s
  gif_frames: 10
