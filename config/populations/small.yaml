# A small fixed population (40 environments) for the tests and the cluster test:
#   snakemake -j2 --configfile config/populations/small.yaml
# The spec format is documented in config/populations/paper.yaml. The same generator
# settings as paper.yaml; fewer methods and disturbance runs, so it runs in about a minute.
population:
  name: small
  size: 40
  seed: 11
  batch_size: 10
  methods: [proposed, proposed-conservative, proposed-sound, das, das-authors-0.6]
  obstacles:
    count: [1, 3]
    side: [0.4, 1.2]
    along: [0.2, 0.8]
    lateral: [-1.0, 1.0]
    clearance: 0.1
    passage_margin: 0.2
    grid_m: 0.05
    max_attempts: 200
  robustness:
    n_random: 1
    hold_s: [1.0]
  bootstrap: {n: 1000, seed: 0}
  gallery: 6

synthesis:
  das:
    timeout_s: 30
