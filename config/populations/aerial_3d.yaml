# Population: the claims over seeded 3-D rooms of the aerial scenario's kind (m = 3).
# Merged over the scenario, which is merged over config/config.yaml (later files win,
# nested keys merge, lists are replaced):
#   snakemake -j2 --configfile config/scenarios/aerial_3d.yaml config/populations/aerial_3d.yaml
# Results: results/populations/aerial_3d/{summary.csv,timings.csv,claims.json} and
# results/populations/aerial_3d/envs/<env>/{config.yaml,tubes,certificates,logs};
# paper_figures/aerial_3d/{population.md,reduction_cdf,peak_hist,gallery_C1..C5}.{png,pdf}.
# The spec format is documented in config/populations/paper.yaml. Every environment keeps the
# scenario's room, S, T, t_c, K, u_max and disturbance; only its obstacles are drawn.
population:
  name: aerial_3d
  # About 17 s per environment on one core (each of the two proposed syntheses 2-10 s in 3-D),
  # so 24 environments in 4 jobs of 6 take about 4 minutes with -j2.
  size: 24
  seed: 3
  batch_size: 6
  methods: [proposed, proposed-conservative, proposed-sound, das, das-authors-0.6]
  obstacles:
    # Boxes in the room, 0.4-1.2 m on each side (x, y and z), centred between S and T and up
    # to 1 m off the straight line along each of the two directions across it (the horizontal
    # one and the one that points up).
    count: [1, 3]
    side: [0.4, 1.2]
    along: [0.2, 0.8]
    lateral: [-1.0, 1.0]
    clearance: 0.1
    # The proposed tube needs w_min + d_safe + ln(6)/k = 0.4 + 0.1 + 0.09 m of half-room in
    # each direction, so the guaranteed passage holds a cube of half-width w_min + 0.2 m.
    passage_margin: 0.2
    # A 0.1 m grid over the 6 m x 6 m x 3 m room (the passage search is 3-D, 6-neighbour moves).
    grid_m: 0.1
    max_attempts: 200
  robustness:
    n_random: 1
    hold_s: [1.0]
  bootstrap: {n: 1000, seed: 0}
  gallery: 6
