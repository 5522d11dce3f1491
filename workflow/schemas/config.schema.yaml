$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  The workflow's configuration (config.yaml). Applied twice by edqd.workflow.resolve (called by
  workflow/rules/common.smk): to config.yaml with the --config values, and again after the preset is merged. Every section has `default: {}` so that its nested
  defaults are filled; `additionalProperties: false` makes a misspelt key an error. The sim and evo keys carry no
  defaults here: their defaults live in edqd.sim.SimConfig and edqd.evo.EvoConfig (one source of truth; the
  tests check that this schema lists exactly their fields), and docs/fidelity.md explains each switch (Qn).
type: object
additionalProperties: false
properties:
  preset:
    type: string
    default: paper
    description: >-
      Preset of `presets` to merge on top of the config: "paper" (none), "smoke" (CI), "quick". Values given with
      --config win over the preset's.
  presets:
    type: object
    default: {}
    description: Named overrides; each is a partial config, validated once merged.
    additionalProperties:
      type: object
      propertyNames:
        enum: [sim, evo, run, treatments, seeds, analysis, animation, battery]
  treatments:
    type: array
    default: [EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3, mEDEA-fps]
    description: The treatments to run, in table order (paper, Experiments; the variants of Table 1).
    minItems: 2
    uniqueItems: true
    items:
      enum: [EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3, mEDEA-fps]
  seeds:
    type: integer
    default: 31
    minimum: 1
    maximum: 10000
    description: "Runs per treatment; seeds 0..seeds-1 (paper, Experiments: 30 independent runs; its floors say 31). The tables are made at N = min(seeds, 30) and, where seeds allow, N = 31 (edqd.analysis._definitions)."
  run:
    type: object
    default: {}
    additionalProperties: false
    description: One run's length and bookkeeping (edqd.config.RunConfig).
    properties:
      lifetime:
        type: integer
        minimum: 2
        default: 800
        description: Iterations per generation (paper, Experiments; gEvaluationTime).
      generations:
        type: integer
        minimum: 1
        default: 1000
        description: Generations per run; figures and tables are at the last (paper, Experiments; Q25).
      checkpoint_every:
        type: integer
        minimum: 1
        default: 50
        description: Generations between checkpoints; a killed run resumes from its last one.
      log_every:
        type: integer
        minimum: 1
        default: 10
        description: Generations between progress lines in the log.
  analysis:
    type: object
    default: {}
    additionalProperties: false
    description: The analysis of finished runs (edqd.analysis; docs/metrics.md).
    properties:
      alpha:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05
        description: Significance level of every step of the test chain (paper, Experiments; "5%").
      drawn_seed:
        type: integer
        minimum: 0
        default: 0
        description: >-
          Seed of the single run drawn in the map figures (Figs. 4, 6, 8), in Fig. 5 (b) and in Table 3's "Count";
          must be below `seeds`.
      smoothing_span:
        type: number
        minimum: 0
        maximum: 1
        default: 0.05
        description: >-
          Fig. 5: the centred rolling mean spans this fraction of the generations (at least 1; the paper: "lines
          have been smoothed").
      dpi:
        type: integer
        minimum: 50
        maximum: 1200
        default: 200
        description: Resolution of the PNG figures (the PDFs are vector graphics).
  battery:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      The battery of changed worlds (target `battery`; docs/metrics.md, "The battery"): after each run one named
      change at a time, online adaptation, library reuse and the library deployed. The default target runs the
      changes of `default_target_changes`.
    properties:
      changes:
        type: array
        items:
          enum: [vanish, vanish_replace, poison, relocate, scarcity, neutral, relocate_distance]
        uniqueItems: true
        minItems: 1
        default: [vanish, vanish_replace, poison, relocate, scarcity, neutral, relocate_distance]
        description: >-
          The named changes; vanish, vanish_replace, poison and neutral (a token of the colour is worth 0, the
          other 1) run once per colour of `colours`.
      default_target_changes:
        type: array
        items:
          enum: [vanish, vanish_replace, poison, relocate, scarcity, neutral, relocate_distance]
        uniqueItems: true
        default: [vanish]
        description: >-
          The changes of the default target (`all`), each colour of `colours` where it has one ([]: no changed world
          in `all`); their per-run files are the target `battery`'s, which then adds only the other changes.
      colours:
        type: array
        items:
          enum: [green, red]
        uniqueItems: true
        minItems: 1
        default: [green, red]
        description: >-
          The colour that vanishes, is poisoned or made neutral, each in turn (green is token group 0, red group 1).
      poison_value:
        type: number
        exclusiveMaximum: 0
        default: -1.0
        description: "poison: the fitness of one token of the poisoned colour (the other still earns +1)."
      relocate_min_radius:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.7
        description: "relocate: every token respawns at once, and from then on, beyond this fraction of the arena's radius."
      relocate_distance_value:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000
        default: 10.0
        description: >-
          relocate_distance: the fitness per arena radius of a lifetime's maximum distance from its start (beside
          the tokens, which respawn as for relocate).
      scarcity_counts:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        default: [30, 30]
        description: "scarcity: tokens kept per colour (at most sim.token_counts)."
      generations:
        type: integer
        minimum: 1
        maximum: 1000000
        default: 50
        description: "K: generations of evolution after the change, online and deployed (recovery is censored at K)."
      deploy:
        type: boolean
        default: true
        description: Also run the library deployed (every robot starts from the library's best genome).
      deploy_maps:
        enum: [library, clear, keep]
        default: library
        description: >-
          What every LocalMap and MemoryMap holds when the library is deployed: the library as re-evaluated, each
          genome in its changed-world cell at its changed-world fitness (library), nothing (clear), or the old
          world's elites at their old fitness (keep). Fixed before the paper-size runs (docs/metrics.md).
      recovery_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.9
        description: Recovered when the mean fitness reaches this fraction of the change's new-world reference.
      reference_window:
        type: integer
        minimum: 1
        default: 10
        description: The reference is the best mean fitness over this many consecutive generations of any run.
      baseline_window:
        type: integer
        minimum: 1
        default: 10
        description: The level before the change (fitness after / before) is the mean over the run's last generations.
      plot_before:
        type: integer
        minimum: 0
        default: 50
        description: Generations before the change shown in each change's figure.
  animation:
    type: object
    default: {}
    additionalProperties: false
    description: Animations of the final lifetime of the drawn run (edqd animate), embedded in the report.
    properties:
      treatments:
        type: array
        items:
          enum: [EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3, mEDEA-fps]
        uniqueItems: true
        default: [EDQD-M3, mEDEA-fps]
        description: Treatments animated (empty for none); each must be one of `treatments`.
      every:
        type: integer
        minimum: 1
        default: 8
        description: Iterations between frames.
      fps:
        type: number
        exclusiveMinimum: 0
        default: 15
        description: Frames per second of the GIF.
      dpi:
        type: integer
        minimum: 10
        default: 60
        description: Resolution of the frames (100 gives 880 x 700 px).
  ablation:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      The fidelity ablation (target `ablation`, docs/fidelity.md §3): the preset `preset` run twice, as the authors'
      code behaves (sim and evo as configured) and with `paper_reading` merged on top (the paper's text).
    properties:
      preset:
        type: string
        default: quick
        description: "The preset of `presets` that both readings run (\"paper\": none)."
      paper_reading:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          The quirk switches (docs/fidelity.md §2) set to the paper's reading; each name must be a quirk switch of
          SimConfig or EvoConfig, each value is checked as in the sim and evo sections.
        properties:
          sim:
            $ref: "#/properties/sim"
            propertyNames:
              enum: [radio_mode, radio_disc_radius, token_distribution, token_body_radius, token_footprint_radius,
                     shared_token_credit, floor_input, max_dist_integer, collision_double_rotation,
                     collision_skip_sensor_refresh, group_names]
          evo:
            $ref: "#/properties/evo"
            propertyNames:
              enum: [dist_norm_from_end_position, dist_norm_radius, tie_break, insert_fit_epsilon, merge_fit_epsilon,
                     merge_tie_break, received_maps_live, inactive_insert_into_localmap, inactive_stale_distance,
                     inactive_keep_sigma, fps_all_zero, memory_map_requires_contact, m3_mode,
                     include_local_map_in_select, bin_scale, ratio_when_no_tokens, insert_fitness_lag,
                     sigma_update_prob, init_weights, mutation_bounds]
  sim:
    type: object
    default: {}
    additionalProperties: false
    description: The world (edqd.sim.SimConfig; authors-code §1, §3-8). Unset keys take SimConfig's defaults.
    properties:
      n_robots: {type: integer, minimum: 1, description: "Swarm size (paper: 200)."}
      world_size: {type: number, exclusiveMinimum: 0, description: "Side of the square world in px (1000)."}
      arena_centre:
        {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Centre of the arena disc (px)."}
      arena_radius:
        type: number
        exclusiveMinimum: 0
        description: "Radius of the free disc (px; 479.5, the paper's 956 px diameter, authors-code §3.1)."
      robot_radius: {type: number, exclusiveMinimum: 0, description: "Robot body radius (px; authors-code §3.3)."}
      robot_init_area:
        type: array
        items: {type: number}
        minItems: 4
        maxItems: 4
        description: "Box (x, y, width, height) of the robots' start positions (authors-code §3.4)."
      robot_init_min_gap: {type: number, minimum: 0, description: "Smallest gap between two start positions (px)."}
      placement_max_trials: {type: integer, minimum: 1, description: "Placement attempts per object."}
      token_counts:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "Tokens of group 0 and group 1 (paper: 150 and 150)."
      group_names:
        {type: array, items: {type: string}, minItems: 2, maxItems: 2, description: "Display names (Q22)."}
      token_body_radius: {type: number, exclusiveMinimum: 0, description: "Token body radius (px; Q28)."}
      token_footprint_radius:
        {type: number, exclusiveMinimum: 0, description: "Collection radius around a token (px; Q28)."}
      token_distribution:
        enum: [gaussian_polar, uniform_disc]
        description: "Token placement (Q27); uniform_disc is the paper's 'uniformly distributed'."
      token_init_centre:
        {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "Centre of token placement."}
      token_init_size:
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
        description: "Extent (width, height) of token placement (px)."
      shared_token_credit: {type: boolean, description: "Two robots on one footprint both count the token (Q29)."}
      token_values:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        description: "Fitness per collected token of group 0, 1 (the battery's poison: a negative value; the fitness is floored at 0)."
      token_min_radius:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        description: "Tokens are placed only beyond this fraction of the arena's radius (the battery's relocate; 0: anywhere)."
      distance_value:
        type: number
        minimum: -1000000
        maximum: 1000000
        description: "Fitness per arena radius of a lifetime's maximum distance from its start (the battery's relocate_distance; 0: none)."
      sensor_range: {type: number, exclusiveMinimum: 0, description: "Ray length (px)."}
      max_speed: {type: number, exclusiveMinimum: 0, description: "px per iteration."}
      max_speed_delta: {type: number, exclusiveMinimum: 0, description: "Largest change of speed per iteration."}
      max_rotation:
        {type: number, exclusiveMinimum: 0, maximum: 180, description: "Degrees per iteration, in (0, 180]."}
      collision_double_rotation: {type: boolean, description: "Q17."}
      collision_skip_sensor_refresh: {type: boolean, description: "Q18."}
      radio_mode: {enum: [sensor_rays, disc], description: "Who receives a broadcast (Q8)."}
      radio_disc_radius:
        type: [number, "null"]
        exclusiveMinimum: 0
        description: "Radio reach for radio_mode disc; null: the rays' reach."
      floor_input: {enum: [token_id_colour, display_colour], description: "Ground sensor input (Q30)."}
      max_dist_integer: {type: boolean, description: "Integer max distance (Q32)."}
      sensor_origins:
        type: array
        minItems: 1
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        description: "(forward, right) origin of each sensor ray (px; authors-code §4.1)."
      sensor_angles:
        {type: array, minItems: 1, items: {type: number}, description: "Ray angles (degrees; authors-code §4.1)."}
  evo:
    type: object
    default: {}
    additionalProperties: false
    description: Evolution (edqd.evo.EvoConfig; authors-code §10-15). Unset keys take EvoConfig's defaults.
    properties:
      n_bins: {type: integer, minimum: 2, description: "Bins per feature (paper: 15, so 225 cells)."}
      insert_fit_epsilon: {type: number, minimum: 0, description: "Q4 gEDQDFitEpsilon; the paper's reading is 0."}
      merge_fit_epsilon: {type: number, minimum: 0, description: "Q5."}
      merge_tie_break: {type: boolean, description: "Q5."}
      tie_break: {enum: [misscaled, cell_centre], description: "Q3; cell_centre is the paper's reading."}
      dist_norm_from_end_position: {type: boolean, description: "Q1."}
      dist_norm_radius: {type: number, exclusiveMinimum: 0, description: "Q2 gArenaRadius."}
      bin_scale: {enum: [14.5, 15], description: "Q19: 14.5 (authors) or 15 (15 equal bins)."}
      ratio_when_no_tokens: {type: number, minimum: 0, maximum: 1, description: "Q20."}
      insert_fitness_lag: {type: boolean, description: "Q31."}
      received_maps_live: {type: boolean, description: "Q6."}
      inactive_insert_into_localmap: {type: boolean, description: "Q9."}
      inactive_stale_distance: {type: boolean, description: "Q9."}
      inactive_keep_sigma: {type: boolean, description: "Q11."}
      fps_all_zero: {enum: [lowest_id, uniform], description: "Q12; uniform is the paper's reading."}
      memory_map_requires_contact: {type: boolean, description: "Q14."}
      m3_mode: {enum: [memory_into_local, paper], description: "Q15."}
      include_local_map_in_select: {type: boolean, description: "Q15."}
      sigma_ref: {type: number, exclusiveMinimum: 0, description: "Initial sigma (paper: 0.1)."}
      sigma_min: {type: number, exclusiveMinimum: 0, description: "Smallest sigma."}
      sigma_max: {type: number, exclusiveMinimum: 0, description: "Largest sigma."}
      sigma_update_step:
        {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "gUpdateSigmaStep, in (0, 1)."}
      sigma_update_prob: {type: number, minimum: 0, maximum: 1, description: "Q24."}
      init_weights: {enum: [discrete_800, uniform], description: "Q33."}
      mutation_bounds: {enum: [reflect, clip], description: "Q34."}
