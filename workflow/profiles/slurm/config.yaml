# Run the same workflow on a SLURM cluster (needs: pip install snakemake-executor-plugin-slurm):
#   snakemake --workflow-profile workflow/profiles/slurm
#   snakemake --workflow-profile workflow/profiles/slurm --config preset=quick
# Every job is submitted with sbatch; the resources below are per job (one rule's one job).
executor: slurm
jobs: 150                  # at most this many jobs queued or running at once: the 150 simulations at once
printshellcmds: true       # show the edqd command of each job
show-failed-logs: true     # print the log of a failed job
rerun-incomplete: true     # a simulate job killed by the scheduler resumes from its checkpoint
keep-going: true           # one failed run does not stop the others
retries: 1                 # resubmit a failed job once (e.g. after a node failure); runs resume from checkpoints
latency-wait: 60           # seconds to wait for outputs on the cluster's shared file system
rerun-triggers: [mtime, params, input, software-env, code]
default-resources:
  # slurm_partition: ""    # uncomment and set to your cluster's partition
  # slurm_account: ""      # uncomment and set to your account, if the cluster needs one
  mem_mb: 2000             # MB per job
  runtime: 10              # minutes per job (the analysis steps take seconds)
  cpus_per_task: 1         # every rule is single-threaded (threads: 1)
set-resources:
  simulate:                # one run: 200 robots x 800 iterations x 1000 generations, under a minute at the
    runtime: 30            #   about 3 M robot-steps/s; 30 min leaves room for slower nodes
    mem_mb: 1024           #   peak memory well under 1 GiB (README, "Speed")
  optimum:                 # reads all 150 run.npz files
    runtime: 10
    mem_mb: 2000
  metrics:                 # reads all runs and histories once
    runtime: 15
    mem_mb: 2000
  stats:                   # 3 pairwise tables of at most 10 pairs
    runtime: 10
    mem_mb: 1000
  tables:
    runtime: 10
    mem_mb: 1000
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
  robustness:              # one run's final swarm after a change: 200 generations (a fifth of a run) and the library
    runtime: 15
    mem_mb: 1024
  robustness_analyse:      # reads the 300 experiments and the 150 runs
    runtime: 10
    mem_mb: 2000
  robustness_figures:
    runtime: 10
    mem_mb: 1000
  animate:                 # one lifetime drawn frame by frame
    runtime: 15
    mem_mb: 1000
