$schema: "https://json-schema.org/draft/2020-12/schema"
title: flockpipe configuration
description: >-
  The experiment of Baumann & Martinoli (2023) with the decisions of docs/scenario.md. Every number
  lives here; the library never hard-codes one. Units are SI (m, s, kg, rad).
type: object
additionalProperties: false
required: [seed, robot, sensing, controller, trajectory, experiment, metrics, submicro, mma, mmc, mmr, analysis]
properties:
  seed:
    type: integer
    minimum: 0
    default: 2023
    description: Root entropy of every random stream (SeedSequence(seed, spawn_key=(model, N, traj, run))).

  robot:
    type: object
    additionalProperties: false
    description: Khepera IV (Webots Khepera4 PROTO, K-Team libkhepera headers).
    required: [body_radius, body_height, body_mass, wheel_radius, wheel_width, wheel_mass,
               axle_length, caster_radius, caster_offset, caster_lift, diameter, max_wheel_speed,
               max_wheel_acceleration]
    properties:
      body_radius: {type: number, exclusiveMinimum: 0, default: 0.0704, description: "Body cylinder radius [m]."}
      body_height: {type: number, exclusiveMinimum: 0, default: 0.053, description: "Body cylinder height [m]."}
      body_mass: {type: number, exclusiveMinimum: 0, default: 0.566, description: "Body mass [kg]."}
      wheel_radius: {type: number, exclusiveMinimum: 0, default: 0.021, description: "Wheel radius [m]."}
      wheel_width: {type: number, exclusiveMinimum: 0, default: 0.003, description: "Wheel width [m]."}
      wheel_mass: {type: number, exclusiveMinimum: 0, default: 0.01, description: "Mass of one wheel [kg]."}
      axle_length: {type: number, exclusiveMinimum: 0, default: 0.1054, description: "Distance between the wheels L [m]."}
      caster_radius: {type: number, exclusiveMinimum: 0, default: 0.005, description: "Radius of the two frictionless caster spheres [m]."}
      caster_offset: {type: number, exclusiveMinimum: 0, default: 0.05, description: "Caster position along the heading, front and back [m]."}
      caster_lift: {type: number, minimum: 0, maximum: 0.01, default: 0.001, description: "Casters are lifted this much so the wheels carry the weight [m]."}
      diameter: {type: number, exclusiveMinimum: 0, default: 0.14, description: "Robot diameter: smallest centre distance of two robots, z clamp of u(z), initial spacing [m]."}
      max_wheel_speed: {type: number, exclusiveMinimum: 0, default: 0.81, description: "Wheel speed limit (paper) [m/s]."}
      max_wheel_acceleration: {type: number, exclusiveMinimum: 0, default: 130.45, description: "Wheel angular acceleration limit (PROTO) [rad/s^2], sub-uM only."}

  sensing:
    type: object
    additionalProperties: false
    required: [range, control_period, board, aggregated]
    description: Range-and-bearing board (Pugh et al. 2009) and the aggregated sensor of uM-A/uM-R.
    properties:
      range: {type: number, exclusiveMinimum: 0, default: 1.5, description: "Sensing range R_w [m]; also R_S of uM-C."}
      control_period: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: "Control period T [s]."}
      board:
        type: object
        additionalProperties: false
        required: [range_noise, bearing_noise, loss_probability, max_missed]
        description: Board model, used by sub-uM only.
        properties:
          range_noise: {type: number, minimum: 0, maximum: 1, default: 0.08, description: "Multiplicative Gaussian range noise, sigma as a fraction of z."}
          bearing_noise: {type: number, minimum: 0, maximum: 3.14159, default: 0.1, description: "Additive Gaussian bearing noise sigma [rad]."}
          loss_probability: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "Probability that a message is lost (the last reading is held)."}
          max_missed: {type: integer, minimum: 1, default: 3, description: "A neighbour is dropped after this many missed periods."}
      aggregated:
        type: object
        additionalProperties: false
        required: [range_noise, bearing_noise]
        description: >-
          Aggregated sensor of uM-A and uM-R. These are the uncalibrated defaults; when
          mma.calibrate is true the rules use the sigmas fitted by calibrate_motor instead.
        properties:
          range_noise: {type: number, minimum: 0, maximum: 1, default: 0.08, description: "Multiplicative range noise sigma (fraction of z)."}
          bearing_noise: {type: number, minimum: 0, maximum: 3.14159, default: 0.1, description: "Bearing noise sigma [rad]."}

  controller:
    type: object
    additionalProperties: false
    required: [D, z_min, k_u, k_w, k_mig, k_nav]
    description: The shared controller (docs/scenario.md, Controller); gains chosen as described in config/README.md.
    properties:
      D: {type: number, exclusiveMinimum: 0, default: 0.6, description: "Desired inter-robot distance D of eq. 2 [m]."}
      z_min: {type: number, exclusiveMinimum: 0, default: 0.14, description: "Lower clamp of z in u(z) (robot diameter) [m]."}
      k_u: {type: number, exclusiveMinimum: 0, default: 0.6, description: "Forward gain K_u [m/s per unit of |X|]."}
      k_w: {type: number, exclusiveMinimum: 0, default: 2.0, description: "Angular gain K_w [rad/s per rad]."}
      k_mig: {type: number, minimum: 0, default: 2.0, description: "Migration gain k_mig [1/(m/s)] on the reference velocity (feed-forward)."}
      k_nav: {type: number, minimum: 0, default: 0.0, description: "Navigational feedback gain k_nav on s(p_ref - p_i) = e / sqrt(1 + |e|^2) (Olfati-Saber's gamma-agent term); 0 is the velocity-only migration."}

  trajectory:
    type: object
    additionalProperties: false
    required: [kinds, amplitude, period]
    properties:
      kinds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [static, eight]}
        default: [static, eight]
        description: Trajectories simulated (eight = lemniscate of Gerono; static = no migration).
      amplitude: {type: number, exclusiveMinimum: 0, default: 2.0, description: "A of the figure eight [m]."}
      period: {type: number, exclusiveMinimum: 0, default: 120.0, description: "P, one lap of the figure eight [s]."}

  experiment:
    type: object
    additionalProperties: false
    required: [n_robots, n_steps, k_start, repetitions]
    properties:
      n_robots:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 2, maximum: 100000}
        default: [4, 10, 20, 40, 100]
        description: Flock sizes N of the comparisons.
      n_steps: {type: integer, minimum: 1, default: 2400, description: "k_max: control steps per run (2400 = 120 s)."}
      k_start: {type: integer, minimum: 0, default: 400, description: "First step of the eq. 5 average (400 = 20 s); must be < n_steps."}
      repetitions:
        type: object
        additionalProperties: false
        required: [submicro, mma, mmc, mmr, perturbation]
        properties:
          submicro: {type: integer, minimum: 1, default: 20, description: "Runs of sub-uM per N and trajectory."}
          mma: {type: integer, minimum: 1, default: 20, description: "Runs of uM-A per N and trajectory."}
          mmc: {type: integer, minimum: 1, default: 40, description: "Runs of uM-C per N."}
          mmr: {type: integer, minimum: 1, default: 80, description: "Runs of uM-R per N."}
          perturbation: {type: integer, minimum: 1, default: 20, description: "L, uM-A perturbation runs per N for system identification."}

  metrics:
    type: object
    additionalProperties: false
    required: [eps, k, sensitivity]
    properties:
      eps: {type: number, exclusiveMinimum: 0, default: 0.15, description: "Half-width eps of the ideal range [D - eps, D + eps] [m]."}
      k:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
        default: [3]
        description: Neighbour counts k of M_c,k and M_d,k recorded for every N (each must be <= N - 1).
      sensitivity:
        type: object
        additionalProperties: false
        required: [n_robots, k]
        properties:
          n_robots: {type: integer, minimum: 2, default: 20, description: "N of the sensitivity analysis (Section 6); must be one of experiment.n_robots."}
          k:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1}
            default: [3, 5, 10, 19]
            description: k values of the sensitivity analysis (each <= n_robots - 1).

  submicro:
    type: object
    additionalProperties: false
    required: [modes, physics_timestep, floor_friction, threads, wheel_kv, wheel_torque, contact_timeconst]
    properties:
      modes:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [full, kin]}
        default: [full, kin]
        description: "full: MuJoCo contact dynamics; kin: poses integrated from wheel speeds (the paper's sub-uM (kin))."
      physics_timestep: {type: number, exclusiveMinimum: 0, maximum: 0.05, default: 0.00625, description: "MuJoCo timestep [s] (the control period must be a multiple): the largest step of the convergence check of benchmarks/submicro_timestep.py that meets its criteria, open-loop steady speed and yaw rate within 1 % of those at 0.001 s and, N = 10 flocks, 20 runs, both trajectories, eq. 5 means of M_c and M_d within 2 standard errors of those at 0.001 s. 0.00625 s: speed -0.17 %, yaw rate -0.35 %, eq. 5 means within 1.6 standard errors; 0.005 s passes too (within 1.9) but takes 20 % more physics steps (sub-uM N = 4 at about 197x real time instead of 240x); 0.01 s fails: the wheels chatter (speed ripple 0.05 m/s, mean 5.5 % low)."}
      floor_friction: {type: number, minimum: 0, default: 1.0, description: "Sliding friction coefficient of wheel on floor."}
      threads: {type: integer, minimum: 1, default: 2, description: "Processes used for independent runs of one sub-uM job."}
      wheel_kv: {type: number, exclusiveMinimum: 0, default: 0.05, description: "Gain of the wheel velocity servos [N m s/rad] (MuJoCo velocity actuator kv): the loaded wheel's time constant (m/2) r^2 / kv = 2.6 ms, well inside one control period, like the Khepera's motor PID."}
      wheel_torque: {type: number, exclusiveMinimum: 0, default: 0.05, description: "Wheel torque limit [N m] (actuator forcerange). Not published for the Khepera IV: chosen 3x the 0.017 N m that the PROTO acceleration limit needs, so the ramp, not the torque, limits acceleration."}
      contact_timeconst: {type: number, exclusiveMinimum: 0, default: 0.0125, description: "Time constant of every contact (MuJoCo solref, critically damped) [s]; must be >= 2 physics timesteps (checked), the smallest MuJoCo accepts: 0.0125 at the 0.00625 s timestep. MuJoCo's default 0.02 lets the wheels chatter (0.04 m/s speed ripple at a 0.005 s timestep); at 0.0125 the per-period speed ripple of a straight drive is 0.0018 m/s."}

  mma:
    type: object
    additionalProperties: false
    required: [motor_gain, calibrate, motor_protocol, motor_hold, motor_levels]
    properties:
      motor_gain: {type: number, exclusiveMinimum: 0, maximum: 2, default: 1.0, description: "Uncalibrated linear motor-command-to-displacement coefficient of uM-A."}
      calibrate: {type: boolean, default: true, description: "Use results/calibration/motor.parquet (fitted from sub-uM) for the coefficient and sensor sigmas."}
      motor_protocol:
        type: string
        enum: [open_loop, closed_loop]
        default: open_loop
        description: >-
          How calibrate_motor fits the coefficient: open_loop = a dedicated sub-uM experiment, one
          robot driven by piecewise-constant wheel commands (steady motion plus ramps); closed_loop =
          the per-period slope over the flock runs, which measures how much command jitter the
          rate-limited wheels pass (about 0.2) rather than how far robots go (see calibration/motor.py).
      motor_hold: {type: number, exclusiveMinimum: 0, default: 2.0, description: "Open-loop experiment: seconds each wheel command is held (longer = more steady motion, less ramp)."}
      motor_levels: {type: integer, minimum: 1, default: 40, description: "Open-loop experiment: number of command levels (half straight, half turning)."}

  mmc:
    type: object
    additionalProperties: false
    required: [n_robots, R_p, init, sysid]
    properties:
      n_robots:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 2}
        default: [4, 8, 10, 20, 40, 100]
        description: Flock sizes of the recorded transition probabilities (Table 1).
      R_p: {type: number, exclusiveMinimum: 0, default: 0.14, description: "Innermost radius R_p of eq. 8 (robot diameter) [m]."}
      init:
        type: string
        enum: [paper, area]
        default: paper
        description: "Initial zone counts: eqs. 10-12 as printed (paper) or annulus area ratios (area)."
      sysid:
        type: object
        additionalProperties: false
        required: [n_robots, n_eval, max_calls, tolerance, gamma0]
        properties:
          n_robots:
            type: array
            minItems: 1
            items: {type: integer, minimum: 2}
            default: [4, 10, 20, 40]
            description: N of the perturbation experiments used in the fit (eq. 13).
          n_eval:
            type: array
            items: {type: integer, minimum: 2}
            default: [100]
            description: N at which the fitted model is evaluated without having been fitted there.
          max_calls: {type: integer, minimum: 1, default: 2000, description: "Nelder-Mead maximum number of function calls."}
          tolerance: {type: number, exclusiveMinimum: 0, default: 0.0001, description: "Nelder-Mead xatol and fatol."}
          gamma0:
            type: array
            minItems: 4
            maxItems: 4
            items: {type: number, minimum: 0, maximum: 1}
            default: [0.5, 0.5, 0.5, 0.5]
            description: Starting Gamma_R-F, Gamma_F-R, Gamma_F-A, Gamma_A-F (random-motion guess, Section 4.2.2).

  mmr:
    type: object
    additionalProperties: false
    required: [pdf, gmm, lattice]
    properties:
      pdf:
        type: object
        additionalProperties: false
        required: [bin_width]
        properties:
          bin_width: {type: number, exclusiveMinimum: 0, default: 0.05, description: "Side of the square bins of the body-frame neighbour PDFs over [-R_w, R_w]^2 (Figure 9) [m]."}
      gmm:
        type: object
        additionalProperties: false
        required: [n_init, max_iter, subsample, silhouette_sample]
        properties:
          n_init: {type: integer, minimum: 1, default: 4, description: "k-means initialisations per K (paper: 4)."}
          max_iter: {type: integer, minimum: 1, default: 100, description: "EM iterations per initialisation (paper: 100)."}
          subsample: {type: integer, minimum: 100, default: 8000, description: "Seeded uniform subsample (without replacement) of the pooled body-frame neighbour positions that every GMM of one N is fitted on. 8000 keeps >= 80 points per component at K = N = 100 and fits K = 23..100 at N = 100 in about 2.5 CPU minutes (fit_gmm benchmark: 140-145 s CPU; 10000 points took about 200 s CPU, 20000 would need more than 5 min)."}
          silhouette_sample: {type: integer, minimum: 100, default: 2000, description: "Seeded sample of the fit subsample on which the silhouette score of each K is computed (its cost grows with the square of this size)."}
      lattice:
        type: object
        additionalProperties: false
        required: [d0, noise]
        properties:
          d0: {type: number, exclusiveMinimum: 0, default: 0.5, description: "Nelder-Mead start of the lattice spacing d (eq. 21) [m]."}
          noise: {type: number, minimum: 0, default: 0.2, description: "Gaussian displacement sigma of lattice neighbours [m]."}

  analysis:
    type: object
    additionalProperties: false
    description: "Statistics, speed-ups, figures and the summary's criteria (Sections 3.2 and 6, Table 3)."
    required: [alpha, tolerance, bootstrap, gamma_resamples, kinematics_timing, speedup_repeat, speedup_min_time, speedup_max_steps, snapshot_n_robots, gif_frames, gif_fps]
    properties:
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05, description: "Significance level of the two-sided Mann-Whitney U tests (Section 3.2)."}
      tolerance: {type: number, exclusiveMinimum: 0, default: 0.2, description: "A model 'matches' its reference in results/summary.md when its relative error (model - reference) / |reference| is within +- this at every N, the bootstrap interval over runs included; the same for M_c and M_d and for every match claim. 0.2 reads the paper's 'quantitatively accurate' as the reference's value to its leading digit (docs/conclusions.md); the summary also gives every verdict at half and at twice it."}
      bootstrap:
        type: object
        additionalProperties: false
        required: [resamples, seed]
        description: "The 95 % percentile bootstrap over runs behind every interval of results/summary.md and of the comparison with the paper's numbers (rule compare_paper)."
        properties:
          resamples: {type: integer, minimum: 100, default: 2000, description: "Resamples of each interval (scipy.stats.bootstrap's n_resamples)."}
          seed: {type: integer, minimum: 0, default: 2023, description: "Seed of the resampling, numpy.random.default_rng(seed) (the summary offsets it by N)."}
      gamma_resamples: {type: integer, minimum: 10, default: 200, description: "Refits of Gamma (eq. 13) on perturbation runs resampled within each N, behind Table 2's 95 % percentile interval (rule gamma_interval; one refit costs what rule fit_gamma's fit costs, about 0.25 CPU s at the paper's settings), seeded from analysis.bootstrap.seed."}
      kinematics_timing:
        type: object
        additionalProperties: false
        required: [repeats, batch_s]
        description: "Section 3.2's cost saved by omitting uM-A's kinematics, timed in one job (rule kinematics_cost): uM-A with and without kinematics in alternating batches, A B A B, at every N, so that drift of the machine between jobs falls on both alike."
        properties:
          repeats: {type: integer, minimum: 2, default: 12, description: "Batches of each model at every N; the saving's interval is a bootstrap over them."}
          batch_s: {type: number, exclusiveMinimum: 0, default: 0.25, description: "A batch repeats one run (fresh seeds, the same for both models) as often as fills this many CPU seconds [s], so millisecond runs are timed reliably."}
      speedup_repeat: {type: integer, minimum: 1, default: 5, description: "Least number of timed runs per model and N in measure_speedups; every run is kept, Table 3 reports their median speed-up and range."}
      speedup_max_steps: {type: integer, minimum: 10, default: 2400, description: "A timed run simulates min(this, experiment.n_steps) steps and its speed-up is (steps x T) / wall; 2400 is the paper's full 120 s run, fewer shortens measure_speedups (sub-uM at N = 100) at equal cost per step."}
      speedup_min_time: {type: number, minimum: 0, default: 2.0, description: "Timed runs are repeated (at most 100) until they took this long together [s], so millisecond runs are timed reliably."}
      snapshot_n_robots: {type: integer, minimum: 2, default: 20, description: "N of the snapshots of Figures 2 and 3 (the closest of experiment.n_robots is used)."}
      gif_frames: {type: integer, minimum: 2, maximum: 500, default: 60, description: "Frames of the animated GIF of one run."}
      gif_fps: {type: integer, minimum: 1, maximum: 50, default: 10, description: "Frames per second of the GIF."}

  scale:
    type: object
    additionalProperties: false
    description: "Flocks of thousands: the optional `scale` target, not part of `all`."
    required: [n_robots, runs]
    properties:
      n_robots:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 2, maximum: 100000}
        default: [1000, 10000]
        description: "Flock sizes N of the scale target: uM-A (kinematics, cell list) on the figure eight, metrics only."
      runs: {type: integer, minimum: 1, maximum: 100, default: 2, description: "Runs per N of the scale target (a 10,000-robot run takes about 20 s on one thread)."}

  design:
    type: object
    additionalProperties: false
    description: "A controller parameter study through the model hierarchy: the optional `design` target, not part of `all` (docs/design-study.md)."
    required: [parameters, n_robots, trajectory, runs, models, min_one_group, resamples, optimiser]
    properties:
      parameters:
        type: array
        minItems: 1
        description: "The parameters studied, each varied alone over its values while every other key keeps its config value: a list of {name: controller.KEY, values: [at least 2 distinct numbers]}. Each value must be one the schema allows for that controller key (checked)."
        items:
          type: object
          additionalProperties: false
          required: [name, values]
          properties:
            name:
              type: string
              enum: [controller.D, controller.z_min, controller.k_u, controller.k_w, controller.k_mig, controller.k_nav]
            values:
              type: array
              minItems: 2
              uniqueItems: true
              items: {type: number}
        default:
          - {name: controller.k_u, values: [0.4, 0.5, 0.6, 0.7, 0.8]}
          - {name: controller.k_nav, values: [0.05, 0.075, 0.1, 0.15, 0.2]}
      n_robots: {type: integer, minimum: 2, maximum: 100000, default: 20, description: "Flock size N of the study (uM-R (GMM) places its neighbours from the GMM fitted to uM-A at this N and trajectory)."}
      trajectory: {type: string, enum: [static, eight], default: eight, description: "Reference trajectory of the study."}
      runs: {type: ["integer", "null"], minimum: 1, default: null, description: "Runs of every model at every setting; null: each model's experiment.repetitions (sub-uM 20, uM-A 20, uM-R 80 in the paper's config)."}
      models:
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: string, enum: [submicro, submicro-kin, mma, mma-nokin, mmr-gmm, mmr-lattice]}
        default: [submicro, submicro-kin, mma, mma-nokin, mmr-gmm]
        description: "Models run at each setting; must include submicro, the ground truth. uM-R runs only the parameters that reach its central robot (D, z_min, k_u, k_w: it has no migration term)."
      min_one_group: {type: number, minimum: 0, maximum: 1, default: 0.95, description: "Cohesion constraint: a setting is cohesive in a model when at least this fraction of its runs is one connected group (robots linked within the sensing range) at the last step, the first criterion of the gain sweep (docs/gain-sweep.md)."}
      resamples: {type: integer, minimum: 100, maximum: 1000000, default: 2000, description: "Bootstrap resamples of the agreement's intervals: each model's runs drawn with replacement (the same draw at all its settings) and Spearman's rho and the best setting recomputed; percentile intervals at 1 - analysis.alpha, seeded from the config seed."}
      optimiser:
        type: object
        additionalProperties: false
        required: [model, bounds, popsize, maxiter, runs, check_runs]
        description: "SciPy's differential evolution searching controller gains in a cheap model to maximise M_d (eq. 5 mean over runs, smallest metrics.k) under the cohesion constraint; its best setting and the config's are then run in sub-uM and compared by Mann-Whitney U."
        properties:
          model: {type: string, enum: [mma, mma-nokin], default: mma, description: "The model the optimiser runs."}
          bounds:
            type: array
            minItems: 1
            description: "The gains searched, a list of {name: controller.KEY, low, high}; the config's value of each must lie within its bounds (the config's setting is the first candidate). Gains not listed keep their config values."
            items:
              type: object
              additionalProperties: false
              required: [name, low, high]
              properties:
                name:
                  type: string
                  enum: [controller.k_u, controller.k_w, controller.k_mig, controller.k_nav]
                low: {type: number, minimum: 0}
                high: {type: number, minimum: 0}
            default:
              - {name: controller.k_u, low: 0.3, high: 1.0}
              - {name: controller.k_nav, low: 0.0, high: 0.3}
          popsize: {type: integer, minimum: 1, maximum: 100, default: 6, description: "Differential evolution's population: popsize x (gains searched) candidates per generation."}
          maxiter: {type: integer, minimum: 0, maximum: 1000, default: 10, description: "Differential evolution's largest number of generations after the first."}
          runs: {type: ["integer", "null"], minimum: 1, default: null, description: "Runs of each candidate; null: experiment.repetitions.mma."}
          check_runs: {type: ["integer", "null"], minimum: 1, default: null, description: "Runs of sub-uM at the optimiser's best setting and at the config's, compared by Mann-Whitney U; null: experiment.repetitions.submicro (20 in the paper's config)."}
