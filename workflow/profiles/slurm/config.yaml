# Run the same workflow on a SLURM cluster (needs: pip install snakemake-executor-plugin-slurm):
#   snakemake --workflow-profile workflow/profiles/slurm
#   snakemake --workflow-profile workflow/profiles/slurm --config preset=quick
# Jobs are grouped (below), and each group job is submitted with sbatch: one CPU, running its jobs one after
# another; the resources below are per Snakemake job, and a group job asks for their sum (runtime) or
# maximum (memory). docs/cluster.md: the settings your cluster may need, and what was tested.
executor: slurm
jobs: 150                  # at most this many SLURM jobs queued or running at once
printshellcmds: true       # show the edqd command of each job
show-failed-logs: true     # print the log of a failed job
rerun-incomplete: true     # a simulate job killed by the scheduler resumes from its checkpoint
keep-going: true           # one failed run does not stop the others
retries: 1                 # resubmit a failed job once (e.g. after a node failure); runs resume from checkpoints
latency-wait: 60           # seconds to wait for outputs on the cluster's shared file system
# Job status from squeue, which works with and without SLURM accounting: the plugin's default, sacct, fails
# on a cluster without slurmdbd and the workflow then waits forever. squeue sees a finished job for the
# cluster's MinJobAge (300 s by default; `scontrol show config | grep MinJobAge`), which must be 120 s at
# least; below that the plugin falls back to sacct by itself where sacct works (docs/cluster.md).
slurm-status-command: squeue
# Grouping: every SLURM job starts Snakemake twice (about 10 s) and waits for the scheduler, which would be
# most of the time of a short job (a battery job is minutes in the paper's setup) or of any job of the smoke preset.
# So one run's simulation and its battery jobs form one component, five such runs one SLURM job
# (the paper: 30 jobs of about 8 minutes instead of 450 of 10-60 s), and the analysis steps two more.
groups:
  simulate: run
  battery_run: run           # the battery, one job per change: with its run's simulation
  optimum: analysis          # the paper's metrics, tests, tables and figures
  metrics: analysis
  authors_metrics: analysis  # the authors' measurement definition (and every view's stats and tables)
  stats: analysis
  tables: analysis
  view_tables: analysis
  definitions: analysis
  figures: analysis
  paper_comparison: analysis
  ablation_compare: analysis
  animate: report            # the battery's analyses, the animations and the config page: independent of
  battery_analyse: report    #   the analysis group, so the two SLURM jobs run side by side
  battery_figures: report
  battery_analyse_default_target: report
  battery_figures_default_target: report
  config_report: report
  authors_build: authors     # the authors' arm (target `authors`): its build, runs and conversions
  authors_run: authors
  authors_convert: authors
  authors_code_metrics: report
  authors_compare: report
group-components:
  run: 5                     # five runs (each with its battery jobs) per SLURM job
  analysis: 20               # everything of the group in one SLURM job (17 jobs at 31 seeds: 4 views)
  report: 10
  authors: 1                 # one run of the authors' code (about 5-10 min of one core) per SLURM job
cores: 1                     # a group job's width: its jobs run one after another on one CPU (this limits
                             #   the width of a group only, not how many jobs run on the cluster at once)
rerun-triggers: [mtime, params, input, software-env, code]
default-resources:
  # slurm_partition: ""    # uncomment and set to your cluster's partition
  # slurm_account: ""      # uncomment and set to your account, if the cluster needs one
  mem_mb: 2000             # MB per job
  runtime: 10              # minutes per job (the analysis steps take seconds)
  cpus_per_task: 1         # every rule is single-threaded (threads: 1)
set-resources:
  simulate:                # one run: 200 robots x 800 iterations x 1000 generations, under a minute at the
    runtime: 10            #   about 3 M robot-steps/s; 10 min leaves room for slower nodes
    mem_mb: 1024           #   peak memory well under 1 GiB (docs/performance.md)
  optimum:                 # reads all 150 run.npz files
    runtime: 10
    mem_mb: 2000
  metrics:                 # reads all runs and histories once
    runtime: 15
    mem_mb: 2000
  authors_metrics:         # reads all runs' run.npz and authors.npz once
    runtime: 15
    mem_mb: 2000
  stats:                   # 3 pairwise tables of at most 10 pairs
    runtime: 10
    mem_mb: 1000
  tables:
    runtime: 10
    mem_mb: 1000
  view_tables:             # the tables of one view (another definition or run count)
    runtime: 10
    mem_mb: 1000
  definitions:
    runtime: 5
    mem_mb: 500
  figures:                 # 7 figures, PNG and PDF
    runtime: 15
    mem_mb: 2000
  paper_comparison:
    runtime: 10
    mem_mb: 1000
  config_report:
    runtime: 5
    mem_mb: 500
  ablation_compare:        # the fidelity ablation's comparison (target `ablation`): two sets of stats CSVs
    runtime: 5
    mem_mb: 500
  battery_run:             # one run's final swarm after one change: 2 x K generations and the library (about
    runtime: 5             #   100 generations at K = 50)
    mem_mb: 1024
  battery_analyse:         # reads 11 changes x 150 experiments and the 150 runs
    runtime: 15
    mem_mb: 3000
  battery_figures:
    runtime: 10
    mem_mb: 1000
  battery_analyse_default_target:  # the default target's changes (vanish: 2 x 150 experiments) and the 150 runs
    runtime: 10
    mem_mb: 2000
  battery_figures_default_target:
    runtime: 10
    mem_mb: 1000
  animate:                 # one lifetime drawn frame by frame
    runtime: 15
    mem_mb: 1000
  authors_build:           # make in the user's checkout: about a minute
    runtime: 15
    mem_mb: 2000
  authors_run:             # one full run of the authors' code: 1005 generations, about 5-10 min of one core
    runtime: 30
    mem_mb: 1000
  authors_convert:         # reads one eog file of about 25 MB and log.pipe of about 95 MB
    runtime: 5
    mem_mb: 1000
  authors_code_metrics:
    runtime: 5
    mem_mb: 1000
  authors_compare:         # the arm beside our runs of the same N: reads 2 x N x 5 runs, a few seconds
    runtime: 5
    mem_mb: 1000
