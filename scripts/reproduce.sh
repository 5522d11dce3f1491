#!/usr/bin/env bash
# The README's reproduce command: set up the environment, run the whole paper with Snakemake on 2 cores,
# and render the HTML report. Extra arguments go to snakemake (e.g. --config preset=quick).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
VENV="${EDQD_VENV:-.venv}"
export PATH="$PWD/$VENV/bin:$PATH"
if [ ! -f Snakefile ]; then
  echo "The workflow has not landed yet; running the simulator demo instead." >&2
  edqd snapshot --seed 1 --iterations 300 --out results/arena.png
  exit 0
fi
snakemake --cores 2 --workflow-profile workflow/profiles/default "$@"
for a in "$@"; do  # a dry run makes nothing to report on
  case "$a" in -n|--dry-run|--dryrun) exit 0 ;; esac
done
mkdir -p reports
snakemake --cores 2 --workflow-profile workflow/profiles/default --report reports/report.html "$@"
