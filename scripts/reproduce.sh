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
dry=0
configfiles=()  # every FILE of --configfile/--configfiles FILE... (or =FILE): Snakemake reads them first
collecting=0
for a in "$@"; do  # a dry run makes nothing to report on
  case "$a" in
    -n|--dry-run|--dryrun) dry=1; collecting=0 ;;
    --configfile=*|--configfiles=*) configfiles+=("${a#*=}"); collecting=0 ;;
    --configfile|--configfiles) collecting=1 ;;
    -*) collecting=0 ;;
    *) if [ "$collecting" = 1 ]; then configfiles+=("$a"); fi ;;
  esac
done
# Snakemake parses each --configfile before the workflow can check it: a YAML syntax error, bytes that are not
# UTF-8 or a missing file would stop it in its own words (docs/run-files.md). Our strict reader names file and line.
if [ "${#configfiles[@]}" -gt 0 ]; then
  edqd check-config "${configfiles[@]}"
fi
profile=(--cores 2 --workflow-profile workflow/profiles/default)
mkdir -p reports
# The paper first (its 150 runs, figures, tables and the comparison), with a report of it; then the rest of the
# default target (the battery's vanish change, battery.default_target_changes; the animations) and the whole report.
echo "reproduce.sh: the paper's runs and analysis; '.venv/bin/edqd progress --watch 60' in another terminal shows where they stand" >&2
snakemake "${profile[@]}" paper "$@"
if [ "$dry" = 0 ]; then
  snakemake "${profile[@]}" --report reports/report.html paper "$@"
  echo "reproduce.sh: the paper's part is in reports/report.html; now the changed world (the battery's vanish) and animations" >&2
fi
snakemake "${profile[@]}" "$@"
[ "$dry" = 1 ] && exit 0
snakemake "${profile[@]}" --report reports/report.html "$@"
echo "reproduce.sh: done; the whole report is reports/report.html" >&2
