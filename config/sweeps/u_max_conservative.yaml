# Sweep: u_max with the conservative actuator constraint alpha = g_low
# (synthesis.proposed.alpha_mode: conservative, docs/design.md section 2), where the
# feasibility frontier falls inside the grid.
#   snakemake -j2 --configfile config/sweeps/u_max_conservative.yaml
# Spec format: see config/sweeps/u_max.yaml.
sweep:
  name: u_max_conservative
  parameters:
    controller.u_max: [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
  set:
    synthesis.proposed.alpha_mode: conservative
  methods: [proposed, das]
  batch_size: 6
  frontier:
    parameter: controller.u_max
    tol: 1.0e-3
  plot:
    ys: [feasible, u1_peak, u2_peak, peak_over_u_max, u1_sum_sq, u2_sum_sq]
    title: "u_max sweep, alpha = g_low (conservative)"
