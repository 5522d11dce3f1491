# edqd-repro: every parameter of the paper's experiment (Hart, Steyven, Paechter, GECCO 2018).
# Defaults reproduce the authors' code (../shared/spec/authors-code.md); switches named Qn select the
# paper's reading instead (docs/fidelity.md). Presets below change a few values:
#   snakemake --workflow-profile workflow/profiles/default --config preset=smoke   (tiny, CI)
#   snakemake --workflow-profile workflow/profiles/default --config preset=quick   (full swarm, fewer generations)

# Which preset of `presets` below to apply; "paper" applies none. Set it on the command line.
preset: paper

# The world (edqd.sim.SimConfig); every key and its default is listed in docs/fidelity.md.
sim:
  n_robots: 200
  arena_radius: 479.5            # equivalent radius of the authors' circular arena image (spec §3.1)
  token_counts: [150, 150]       # group 0 (displayed green), group 1 (red)
  token_distribution: gaussian_polar   # Q27; uniform_disc is the paper's "uniformly distributed"
  sensor_range: 16
  radio_mode: sensor_rays        # Q8; disc: every robot within reach receives
  collision_double_rotation: true      # Q17
  collision_skip_sensor_refresh: true  # Q18
  shared_token_credit: true      # Q29

# Evolution (edqd.evo.EvoConfig): the quirk switches that can move results.
evo:
  dist_norm_from_end_position: true    # Q1
  dist_norm_radius: 500.0              # Q2
  tie_break: misscaled                 # Q3; cell_centre
  insert_fit_epsilon: 1.0              # Q4; 0
  merge_fit_epsilon: 0.0               # Q5
  merge_tie_break: true                # Q5; false
  received_maps_live: true             # Q6; false
  inactive_insert_into_localmap: true  # Q9; false
  inactive_stale_distance: true        # Q9; false
  fps_all_zero: lowest_id              # Q12; uniform
  memory_map_requires_contact: true    # Q14; false
  m3_mode: memory_into_local           # Q15; paper
  bin_scale: 14.5                      # Q19; 15
  ratio_when_no_tokens: 0.5            # Q20
  sigma_ref: 0.1
  sigma_update_prob: 0.01              # Q24

# One run's length and bookkeeping.
run:
  lifetime: 800          # iterations per generation
  generations: 1000      # the paper's figures and tables are at generation 1000 (the authors ran 1005, Q25)
  checkpoint_every: 50   # a killed run resumes from its last checkpoint
  log_every: 10          # a progress line every 10 generations

treatments: [EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3, mEDEA-fps]
seeds: 30                # seeds 0..29

# The analysis (edqd.analysis; definitions in docs/metrics.md).
analysis:
  alpha: 0.05            # one significance level for every test of the chain (paper, Experiments: "5%")
  drawn_seed: 0          # the single run drawn in the map figures, Fig. 5 (b) and Table 3's "Count"
  smoothing_span: 0.05   # Fig. 5: centred rolling mean over this fraction of the generations (paper: "smoothed")
  dpi: 200               # resolution of the PNG figures

presets:
  smoke:                 # the whole workflow in a few minutes (CI)
    sim: {n_robots: 20, arena_radius: 110.0, robot_init_area: [420, 420, 160, 160], token_counts: [15, 15],
          token_init_size: [220, 220]}
    evo: {dist_norm_radius: 110.0}
    run: {lifetime: 200, generations: 8, checkpoint_every: 2, log_every: 2}
    seeds: 2
  quick:                 # the full swarm, enough to see EDQD above mEDEA-fps in n_occ (about 6 minutes)
    run: {generations: 400}   # at 100 generations mEDEA-fps has not yet lost its diversity
    seeds: 5
