# Sweep: the Bernstein degree of the proposed tube (Section Result uses 7). The Das et al.
# tube does not depend on it; it is kept as the reference line.
#   snakemake -j2 --configfile config/sweeps/degree.yaml
# Spec format: see config/sweeps/u_max.yaml.
sweep:
  name: degree
  parameters:
    synthesis.proposed.degree: [5, 6, 7, 8, 9]
  methods: [proposed, das]
  batch_size: 3
  plot:
    ys: [u1_peak, u2_peak, u1_sum_sq, u2_sum_sq]
    title: "Bernstein degree sweep (proposed)"
