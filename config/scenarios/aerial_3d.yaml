# A 3-D output task (m = 3), beyond the paper: an aerial robot flown as a first-order
# velocity-controlled point (system.model: single_integrator, ydot = u + d) through a
# room with two box obstacles. A complete config: `stt ... --config` reads it alone, and
# `snakemake -j2 --configfile` merges it over config/config.yaml (every key is set here).
# Not from the paper: every value below is a choice, made before any run.
run: aerial-3d
methods: [proposed, das]

task:
  # About 8 s to cross the room diagonally and climb (a multiple of control_period, 0.03 s).
  t_c: 8.1
  # Start and target: 0.8 m cubes on the floor-level corner and near the ceiling.
  start_set: {lower: [0.6, 0.6, 0.3], upper: [1.4, 1.4, 1.1]}
  target_set: {lower: [4.6, 4.6, 1.6], upper: [5.4, 5.4, 2.4]}
  # The start cube's centre, 1 cm off along x (as the paper run's y(0) is off its C0).
  y0: [0.99, 1.0, 0.7]
  # The room: 6 m x 6 m x 3 m.
  workspace: {lower: [0.0, 0.0, 0.0], upper: [6.0, 6.0, 3.0]}
  # A floor-to-ceiling column on the straight line's middle, and a crate that the straight
  # line (at z = 1.64 m above it) would clip: the tube must go round one and over the other.
  obstacles:
    - {name: column, lower: [2.6, 2.6, 0.0], upper: [3.4, 3.4, 3.0]}
    - {name: crate, lower: [3.6, 3.6, 0.0], upper: [4.2, 4.2, 1.6]}

# ydot = u + d: f = 0, g = I (the single integrator's bounds, checked by the model).
system:
  model: single_integrator
  f_up: [0.0, 0.0, 0.0]
  g_up: [1.0, 1.0, 1.0]
  g_low: [1.0, 1.0, 1.0]
  d_up: [0.1, 0.1, 0.1]

controller:
  K: [1.5, 1.5, 1.5]
  # Velocity limits of a small indoor quadrotor's velocity loop, m/s per axis.
  u_max: [1.5, 1.5, 1.0]

synthesis:
  proposed:
    degree: 7
    # Half the side of S and T, as in the paper run.
    w_min: 0.4
    delta: 0.011
    k: 20.0
    # ln(6 faces) / k = 0.09 m of log-sum-exp over-statement, absorbed by d_safe.
    d_safe: 0.1
    sample_dt: 0.05
    alpha_mode: paper
    ipopt: {max_iter: 3000, tol: 1.0e-8}
  das:
    degree: 5
    sample_dt: 0.5
    eta_min: 0.4
    eta_max: 0.8
    seed: 0
    timeout_s: 120

simulation:
  dt: 0.001
  control_period: 0.03
  initial_state: [0.99, 1.0, 0.7]
  disturbance:
    model: constant
    value: [-0.1, 0.05, -0.1]

# The Das et al. baseline over degree x sample step x Z3 seed against this run's proposed log
# (results/aerial-3d/claim_robustness.csv). The paper run's grid less its 0.25 s step: in 3-D
# a degree-5 solve at 0.25 s takes about 30 s (the whole 0.25 s column about 4 minutes, 80 %
# of the grid's Z3 time), at 0.4 s about 4 s.
claim_robustness:
  degrees: [3, 4, 5]
  sample_dts: [0.4, 0.5]
  seeds: [0, 1, 2, 3, 4]
