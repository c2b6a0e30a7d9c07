# Population: the claims over seeded environments of the paper's kind, on the robot driven
# by accelerations (N = 2, config/scenarios/omni_acceleration.yaml). Merged over the
# scenario, which is merged over config/config.yaml (later files win, nested keys merge,
# lists are replaced):
#   snakemake -j2 --configfile config/scenarios/omni_acceleration.yaml config/populations/omni_acceleration.yaml
# Results: results/populations/omni_acceleration/{summary.csv,timings.csv,claims.json} and
# results/populations/omni_acceleration/envs/<env>/{config.yaml,tubes,certificates,logs};
# paper_figures/omni_acceleration/{population.md,reduction_cdf,peak_hist,gallery_C1..C5}.{png,pdf}.
# The spec format is documented in config/populations/paper.yaml. The obstacles are drawn as
# for config/populations/small.yaml; peaks are judged against the actuator's limit (the
# acceleration limit of controller.stages); a run whose velocity error leaves its funnel is
# counted as `funnel_exit`.
population:
  name: omni_acceleration
  size: 40
  seed: 11
  batch_size: 10
  methods: [proposed, proposed-conservative, das, das-authors-0.6]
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
