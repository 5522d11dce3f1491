# edqd-repro: every parameter of the paper's experiment (Hart, Steyven, Paechter, GECCO 2018).
# Defaults reproduce the authors' code (docs/authors-code.md); switches named Qn select the
# paper's reading instead (docs/fidelity.md). Presets below change a few values:
#   snakemake --workflow-profile workflow/profiles/default --config preset=smoke   (tiny, CI)
#   snakemake --workflow-profile workflow/profiles/default --config preset=quick   (full swarm, fewer generations)

# Which preset of `presets` below to apply; "paper" applies none. Set it on the command line. The order: this file,
# then the preset, then each --configfile, then --config (the last wins). A --configfile that overrides some of the
# preset's values is announced; one that sets all of them back to this file's values (a copy of it) is refused.
# Config files are read strictly: no YAML anchors or aliases, no key given twice, at most 1 MiB.
preset: paper

# The world (edqd.sim.SimConfig); every key and its default is listed in docs/fidelity.md.
sim:
  n_robots: 200
  arena_radius: 479.5            # equivalent radius of the authors' circular arena image (authors-code §3.1)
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
seeds: 31                # seeds 0..30; tables at N = 30 (seeds 0..29, the paper's stated count; today's paths)
                         # and N = 31 (results/n31/: what the paper's Kruskal-Wallis floors reveal; docs/metrics.md)

# The analysis (edqd.analysis; definitions in docs/metrics.md).
analysis:
  alpha: 0.05            # one significance level for every test of the chain (paper, Experiments: "5%")
  drawn_seed: 0          # the single run drawn in the map figures, Fig. 5 (b) and Table 3's "Count"
  smoothing_span: 0.05   # Fig. 5: centred rolling mean over this fraction of the generations (paper: "smoothed")
  dpi: 200               # resolution of the PNG figures

# The changed-world experiment, the battery (beyond the paper, issue 12; docs/metrics.md, "The battery"): after every
# run one named change at a time, from the run's final state: vanish (every token of one colour vanishes for good),
# vanish_replace (its count respawns as the other colour), poison (collecting a colour costs fitness: the optimum
# moves along the ratio axis), relocate (tokens respawn only in an outer ring: along the distance axis), scarcity
# (fewer tokens of both colours: a control), neutral (one colour is worth 0, the other 1: the other colour's
# specialists are optimal, issue 34), relocate_distance (relocate, and the fitness also pays for the distance
# travelled: the far travellers are optimal, issue 34). Per run and change: online adaptation for `generations`,
# library reuse, and the library deployed (every robot starts from its best genome). The target `battery` runs every
# change; the default target runs those of `default_target_changes` (the schema's default: [vanish], each colour of
# `colours`; [] for none), from the same per-run files, into results/battery/default_target/.
battery:
  changes: [vanish, vanish_replace, poison, relocate, scarcity, neutral, relocate_distance]
  colours: [green, red]  # vanish, vanish_replace, poison and neutral act on each colour in turn
  poison_value: -1.0     # fitness per token of the poisoned colour (the other earns +1; the fitness is floored at 0)
  relocate_min_radius: 0.7   # tokens only beyond 70 % of the arena's radius (relocate, relocate_distance)
  relocate_distance_value: 10.0  # relocate_distance: fitness per arena radius of the maximum distance travelled
  scarcity_counts: [30, 30]  # tokens kept per colour
  generations: 50        # K: generations after the change, online and deployed (docs/metrics.md: why 50)
  deploy: true           # also the library deployed
  deploy_maps: library   # the maps at deployment: the library at its new-world fitness (keep: old elites; clear: empty)
  recovery_fraction: 0.9 # recovered: the mean fitness reaches this fraction of the change's new-world reference
  reference_window: 10   # reference: the best 10-generation mean fitness of any run of any treatment
  baseline_window: 10    # fitness after / before: the level before is the mean over the run's last generations
  plot_before: 50        # generations before the change in each change's figure

# Animations of one lifetime at the final generation (edqd animate), embedded in the report.
animation:
  treatments: [EDQD-M3, mEDEA-fps]   # of the drawn run (analysis.drawn_seed)
  every: 8               # iterations between frames
  fps: 15
  dpi: 60

# The fidelity ablation (docs/fidelity.md §3), not part of the default target:
#   snakemake --cores 2 --workflow-profile workflow/profiles/default ablation
# runs the preset below twice, as the authors' code behaves (the sim and evo values above) and with the switches
# of `paper_reading` on top (the paper's text), each through simulate -> optimum -> metrics -> stats under
# results/ablation/{authors,paper}/, then compares the paper's conclusions under both (results/ablation/comparison.*).
# Values given with --config or --configfile apply to both readings, as to the main workflow.
ablation:
  preset: quick          # the preset both readings run ("paper": none)
  paper_reading:         # the paper's reading of every quirk that has a switch and a value in the paper's text
    sim:
      radio_mode: disc                     # Q8: "received ... by any robot within range"
      token_distribution: uniform_disc     # Q27: tokens "uniformly distributed"
      shared_token_credit: false           # Q29: a token is consumed by one robot
      floor_input: display_colour          # Q30: "3 inputs for the RGB ground colour"
      max_dist_integer: false              # Q32: "the maximum Euclidean distance from starting point"
    evo:
      dist_norm_from_end_position: false   # Q1: the distance from the starting point
      dist_norm_radius: 478.0              # Q2: "the arena has a diameter of 956 pixels"
      tie_break: cell_centre               # Q3: keep the behaviour closer to the cell centre
      insert_fit_epsilon: 0.0              # Q4: replace only on strictly higher fitness (MAP-Elites)
      merge_tie_break: false               # Q5: take the other entry only if strictly higher
      received_maps_live: false            # Q6: a copy of the broadcast map
      inactive_insert_into_localmap: false # Q9: an inactive robot holds no genome
      inactive_stale_distance: false       # Q9
      fps_all_zero: uniform                # Q12: fitness-proportionate, uniform without information
      memory_map_requires_contact: false   # Q14: the MemoryMap "it can use to select a new genome from"
      m3_mode: paper                       # Q15: SelectMap = merge(ReceivedMapList, LocalMap), no MemoryMap
      bin_scale: 15.0                      # Q19: 15 equal bins per dimension
    # Left out: Q20 (the paper leaves the ratio of no tokens undefined) and Q28 (no size or radius follows from
    # "the same size as robots"); the other quirks have no switch or the paper says nothing (docs/fidelity.md §2).

presets:
  smoke:                 # the whole workflow on a tiny swarm (CI)
    sim: {n_robots: 20, arena_radius: 110.0, robot_init_area: [420, 420, 160, 160], token_counts: [15, 15],
          token_init_size: [220, 220]}
    evo: {dist_norm_radius: 110.0}
    run: {lifetime: 200, generations: 8, checkpoint_every: 2, log_every: 2}
    seeds: 2
    battery: {generations: 3, baseline_window: 2, reference_window: 2, plot_before: 4, scarcity_counts: [5, 5]}
  quick:                 # the full swarm, enough to see EDQD above mEDEA-fps in n_occ
    run: {generations: 400}   # at 100 generations mEDEA-fps has not yet lost its diversity
    seeds: 5
    battery: {generations: 20}
