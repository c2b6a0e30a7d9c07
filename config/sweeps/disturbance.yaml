# Sweep: the disturbance bound. The simulation runs a seeded, bounded, piecewise-constant
# random disturbance |d_i| <= bound (changing every 0.25 s), and system.d_up (Assumption 2,
# the beta of the actuator constraint) follows the bound, so the proposed synthesis budgets
# for it. For a constant disturbance instead use
#   set: {simulation.disturbance: {model: constant}}
#   parameters: {simulation.disturbance.value: [...]}, follow: {system.d_up: simulation.disturbance.value}
#   snakemake -j2 --configfile config/sweeps/disturbance.yaml
# Spec format: see config/sweeps/u_max.yaml.
sweep:
  name: disturbance
  set:
    simulation.disturbance: {model: random, seed: 0, hold_s: 0.25}
  parameters:
    simulation.disturbance.bound: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
  follow:
    system.d_up: simulation.disturbance.bound
  methods: [proposed, das]
  batch_size: 4
  plot:
    ys: [u1_peak, u2_peak, peak_over_u_max, u1_sum_sq, u2_sum_sq]
    title: "disturbance sweep (random, seeded; d_up = bound)"
