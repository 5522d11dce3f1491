# Default command-line options of this workflow (snakemake --help explains each key). Snakemake loads
# profiles/default by itself (next to the Snakefile or in the working directory), so `snakemake --cores 2` gets
# them; `--workflow-profile workflow/profiles/default` (a link to this folder) names it as before, and
# `--workflow-profile none` runs without it.
cores: all                 # one job per core; every rule is single-threaded (threads: 1)
printshellcmds: false      # one line per job (its message: what it makes, where its log is); -p shows commands
quiet: [host, reason]      # no host banner, no "reason" block per job
show-failed-logs: true     # print the log of a failed job (each rule logs to logs/)
rerun-incomplete: true     # a killed simulate job resumes from its checkpoint (results/runs/.../checkpoint.npz)
keep-going: true           # one failed run does not stop the other simulations
latency-wait: 10           # seconds to wait for output files on a slow shared file system
rerun-triggers:            # params: each step's settings file and a hash of the sources it imports (edqd.stages)
  - mtime
  - params
  - input
  - software-env
  - code
default-resources:
  mem_mb: 1024             # one run peaks well under 1 GiB (docs/performance.md)
  disk_mb: 1000            # Snakemake's default, max(2*input.size_mb, 1000), evaluated while --report builds its DAG,
                           # leaves "RuntimeWarning: coroutine ... never awaited" on the terminal; a number does not
  runtime: 30              # minutes
