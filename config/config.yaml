# flockpipe: the paper's experiment (Baumann & Martinoli, 2023); docs/scenario.md gives the reasons.
# Every key is typed, ranged and described in workflow/schemas/config.schema.yaml and explained in
# config/README.md. The Snakefile validates this file before any job runs.

seed: 2023

robot:
  body_radius: 0.0704
  body_height: 0.053
  body_mass: 0.566
  wheel_radius: 0.021
  wheel_width: 0.003
  wheel_mass: 0.01
  axle_length: 0.1054
  caster_radius: 0.005
  caster_offset: 0.05
  caster_lift: 0.001
  diameter: 0.14
  max_wheel_speed: 0.81
  max_wheel_acceleration: 130.45

sensing:
  range: 1.5
  control_period: 0.05
  board:
    range_noise: 0.08
    bearing_noise: 0.1
    loss_probability: 0.1
    max_missed: 3
  aggregated:
    range_noise: 0.08
    bearing_noise: 0.1

controller:
  D: 0.6
  z_min: 0.14
  k_u: 0.6
  k_w: 2.0
  k_mig: 2.0
  k_nav: 0.1

trajectory:
  kinds: [static, eight]
  amplitude: 2.0
  period: 120.0

experiment:
  n_robots: [4, 10, 20, 40, 100]
  n_steps: 2400
  k_start: 400
  repetitions:
    submicro: 20
    mma: 20
    mmc: 40
    mmr: 80
    perturbation: 20

metrics:
  eps: 0.15
  k: [3]
  sensitivity:
    n_robots: 20
    k: [3, 5, 10, 19]

submicro:
  modes: [full, kin]
  physics_timestep: 0.00625
  floor_friction: 1.0
  threads: 2
  wheel_kv: 0.05
  wheel_torque: 0.05
  contact_timeconst: 0.0125

mma:
  motor_gain: 1.0
  calibrate: true
  motor_protocol: open_loop
  motor_hold: 2.0
  motor_levels: 40

mmc:
  n_robots: [4, 8, 10, 20, 40, 100]
  R_p: 0.14
  init: paper
  sysid:
    n_robots: [4, 10, 20, 40]
    n_eval: [100]
    max_calls: 2000
    tolerance: 0.0001
    gamma0: [0.5, 0.5, 0.5, 0.5]

mmr:
  pdf:
    bin_width: 0.05
  gmm:
    n_init: 4
    max_iter: 100
    subsample: 8000
    silhouette_sample: 2000
  lattice:
    d0: 0.5
    noise: 0.2

analysis:
  alpha: 0.05
  tolerance: 0.2
  bootstrap:
    resamples: 2000
    seed: 2023
  gamma_resamples: 200
  kinematics_timing:
    repeats: 12
    batch_s: 0.25
  speedup_repeat: 5
  speedup_min_time: 2.0
  speedup_max_steps: 2400
  snapshot_n_robots: 20
  gif_frames: 60
  gif_fps: 10

scale:
  n_robots: [1000, 10000]
  runs: 2

# The optional `design` target (snakemake -j2 design), not part of `all`: each parameter varied
# alone through the models, their agreement with sub-uM, and an optimiser checked in sub-uM
# (docs/design-study.md). To study another parameter, replace `parameters`.
design:
  parameters:
    - {name: controller.k_u, values: [0.4, 0.5, 0.6, 0.7, 0.8]}
    - {name: controller.k_nav, values: [0.05, 0.075, 0.1, 0.15, 0.2]}
  n_robots: 20
  trajectory: eight
  runs: null
  models: [submicro, submicro-kin, mma, mma-nokin, mmr-gmm]
  min_one_group: 0.95
  resamples: 2000
  optimiser:
    model: mma
    bounds:
      - {name: controller.k_u, low: 0.3, high: 1.0}
      - {name: controller.k_nav, low: 0.0, high: 0.3}
    popsize: 6
    maxiter: 10
    runs: null
    check_runs: null
