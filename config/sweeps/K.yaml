# Sweep: the PPC gain K (both axes; Section Comparison uses K = diag(1.5, 1.5)).
# K changes only the tracking, so the tubes are the paper's at every point.
#   snakemake -j2 --configfile config/sweeps/K.yaml
# Spec format: see config/sweeps/u_max.yaml.
sweep:
  name: K
  parameters:
    controller.K: [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0]
  methods: [proposed, das]
  batch_size: 4
  plot:
    ys: [u1_peak, u2_peak, u1_sum_sq, u2_sum_sq, u1_int_sq_dt, u2_int_sq_dt]
    title: "gain sweep (unsaturated PPC, u_max = 1)"
