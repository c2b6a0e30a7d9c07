# Sweep: u_max x K, 8 x 8 = 64 points of the proposed method (synthesis, all-t
# certificate, unsaturated simulation, MCAP log each); the batching benchmark
# (benchmarks/sweep.py: at most 60 s with -j2 on 2 cores).
#   snakemake -j2 --configfile config/sweeps/u_max_x_K.yaml
# Spec format: see config/sweeps/u_max.yaml.
sweep:
  name: u_max_x_K
  parameters:
    controller.u_max: [0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5]
    controller.K: [0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0]
  methods: [proposed]
  batch_size: 32
  plot:
    x: K
    hue: u_max
    ys: [u1_peak, u2_peak, u1_sum_sq, u2_sum_sq]
    title: "u_max x K (proposed)"
