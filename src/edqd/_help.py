"""What ``edqd COMMAND --help`` says above the flags: what the subcommand reads and writes, and an example.

Apart from cli.py so that the command's file stays its parser; like it, in no workflow step (edqd.stages). Each
text is short on purpose: the flags' own help gives the defaults, docs/ the reasons.
"""

from __future__ import annotations

OVERVIEW = """\
The ``edqd`` command: one run, pictures of the arena, and the analysis steps the workflow calls.

Pictures: ``edqd snapshot`` (PNG of the arena) and ``edqd animate`` (GIF of one lifetime of a run).
Progress of a workflow run (in a second terminal): ``edqd progress`` (``--watch 30`` to follow it).

Every subcommand checks its input before any simulation and exits with status 2 and a one-line
message naming the bad field (or, for a damaged run file, the file).

Analysis steps (the workflow's rules, in order; each writes exactly the files named by ``--out``, whose
names say what they hold):
    edqd optimum     run.npz of every run -> optimum.npz (best fitness per cell, docs/metrics.md)
    edqd metrics     runs + histories + optimum -> runs.csv, n_occ_history.csv, maps.npz, localmaps.csv
    edqd authors-metrics   runs + their authors.npz -> runs.csv under the authors' measurement definition
    edqd stats       runs.csv -> n_occ.csv, localmap_precision.csv, swarm_map_precision.csv, omnibus.csv
    edqd tables      runs.csv + stats -> uniqB, numBehaviours, precisionLM, swarmP, paper_comparison
                     (.csv, .tex, .html) and pairwise_tests.html
    edqd figures     runs.csv + n_occ_history.csv + maps.npz -> the paper's figures (.png, .pdf)
    edqd definitions     runs.csv + paper_z.csv of every view -> definitions.html (the tables side by side)
    edqd config-report   the resolved config -> config.yaml and config.html for the report
    edqd ablation-compare   runs.csv + stats of both readings of the fidelity ablation -> comparison
                     (.csv, .html, .tex): the paper's conclusions under the authors' code and the paper's text

The changed-world experiment, the battery (beyond the paper; docs/metrics.md, "The battery"):
    edqd battery             a run's final state and one named change -> library.csv, adaptation.csv,
                             deployed.csv, experiment.json
    edqd battery-analyse     every experiment -> metrics.csv, curves.csv, references.csv, stats.csv,
                             deploy.csv, cells.csv, tests.html and summary.html (with the verdict per change)
    edqd battery-figures     curves.csv + references.csv -> one figure per change (.png, .pdf)

The authors' arm (their code through our analysis; docs/authors-arm.md):
    edqd authors-build       make in the user's checkout of the authors' code
    edqd authors-run         one headless run of it for a treatment and seed -> logs/, authors_run.json
    edqd authors-convert     its logs -> authors.npz, authors_history.csv, authors_eog.npz
    edqd authors-code-metrics every converted run -> the per-run table of the authors' measurements
    edqd authors-compare     the authors' code's runs beside ours at the same N, under the authors' definition
"""
"""What ``edqd --help`` says above the list of commands."""

TREATMENT = "EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps"
METRICS_CSV = "runs.csv from `edqd metrics`"

ANALYSIS = ("An analysis step of the workflow (its rule calls it with --config-json); it writes exactly the --out "
            "files.")
"""Said after the description of every analysis step (``description``)."""

DESCRIPTIONS: dict[str, str] = {
    "run": """\
One run of one treatment and seed, into the directory --out: run.npz (final maps, swarm-map, genomes),
history.csv (one row per generation, 0 to G-1), run.json, authors.npz, authors_history.csv and final_state.npz
(the state before the last generation, which animate and battery replay). The same config and seed
give the same bytes; a killed run resumes from its checkpoint.npz.

example: edqd run --preset smoke --treatment EDQD-M3 --seed 7 --out /tmp/smoke-run""",
    "snapshot": """\
A PNG of the arena after --iterations iterations of random controllers (the ones a run of --seed starts with),
written to --out (its folder is made if missing).

example: edqd snapshot --seed 1 --iterations 300 --rays --zoom 500 500 60""",
    "animate": """\
A GIF (or MP4) of the lifetime of one generation of a run, robots coloured by the map cell of the behaviour
they have expressed so far, written to --out (its folder is made if missing). Generations are numbered from 0
as in history.csv: by default the run's last, run.generations - 1; with --state a run's final_state.npz
replays that lifetime exactly without running the generations before it (the config must be the run's: the
same --config and --preset).

example: edqd animate --preset smoke --treatment EDQD-M3 --seed 7 --state /tmp/smoke-run/final_state.npz""",
    "optimum": """\
The best fitness per map cell over every run of every treatment: the reference of the precision metrics
(docs/metrics.md, "Optimum").""",
    "metrics": """\
Per-run metrics (n_occ, precisions, coverage) into runs.csv, the n_occ of every generation into
n_occ_history.csv, the maps into maps.npz and localmaps.csv.""",
    "authors-metrics": """\
runs.csv with the columns of `edqd metrics`' under the authors' measurement definition: n_occ of the eog cells
(start-position normaliser), the swarm-map as the run-global elite map, every precision against the optimum
(elite) over exactly --runs (docs/metrics.md, "Measurement definitions"). authors.npz beside each run.npz.""",
    "definitions": """\
One HTML page of the paper's Tables 2-5 under every view (measurement definition, run count) side by side, each
pair with the paper's p and the view's dz/sqrt2 from its paper_z.csv (docs/metrics.md, "Measurement definitions").""",
    "stats": """\
The paper's test chain for every pair of treatments, one CSV per metric (docs/metrics.md).""",
    "tables": """\
The paper's tables as CSV, LaTeX and HTML, the comparison with the paper's published numbers and the pairwise
tests page.""",
    "figures": """\
The paper's figures (PNG, PDF) from runs.csv, n_occ_history.csv and maps.npz.""",
    "config-report": """\
The resolved config (the config file with its preset applied) as YAML and HTML, for the report.

example: edqd config-report --preset smoke --out /tmp/config.yaml /tmp/config.html""",
    "ablation-compare": """\
The fidelity ablation: the paper's conclusions under the authors' code and under the paper's text, side by
side (CSV, HTML, LaTeX).""",
    "progress": """\
Where the latest workflow run in --dir stands: jobs done per rule, the simulations running with their
generation and ETA, and the time left. Reads the workflow's logs only; run it in a second terminal.

example: edqd progress --watch 30""",
    "battery": """\
A run's final swarm (final_state.npz in --run-dir) after each named --change, online and with its library
deployed, into one --out directory per change: library.csv, adaptation.csv, deployed.csv, experiment.json
(docs/metrics.md, "The battery"). The config must be the run's (the same --config and --preset).""",
    "battery-analyse": """\
The battery's metrics, curves, references, statistics, verdict per change, tests.html and summary.html.""",
    "battery-figures": """\
One figure per change of the battery (PNG, PDF) from its curves.csv and references.csv.""",
    "authors-build": """\
Runs the Makefile of the user's checkout of the authors' code (asteyven/EDQD-GECCO2018, a modified roborobo3
with prj/EDQD) in that checkout; the Debian packages it needs: scripts/setup-authors.sh (docs/authors-arm.md).""",
    "authors-run": """\
One run of the authors' binary, headless (SDL's dummy video driver), with the treatment's GECCO properties file
and only gRandomSeed changed, its logs into --out/logs and its times into --out/authors_run.json. A full run is
1005 generations (docs/authors-arm.md).

example: edqd authors-run --code ../EDQD-GECCO2018 --treatment EDQD-M1 --seed 3 --out /tmp/authors-m1-3""",
    "authors-convert": """\
Reads one authors' run (eog_*.csv, bestmap_*_<G>.csv, properties_*.txt) strictly and writes what our analysis
reads of a run's authors' measurements: authors.npz, authors_history.csv (edqd.authors_record's format) and
authors_eog.npz (docs/authors-arm.md).""",
    "authors-code-metrics": """\
One row per converted authors' run: n_occ of the eog cells and the elite map's coverage, QD-score and
precision (the columns of edqd.analysis.AUTHORS_METRIC_COLUMNS; docs/authors-arm.md).""",
    "authors-compare": """\
Our runs (seeds 0..N-1) against the authors' code's N runs per treatment, both under the authors' definition (eog
n_occ, the elite map, each arm's optimum over its own runs): arm_runs.csv (per treatment and measure, medians,
A12 with a BCa interval, Mann-Whitney p, Holm over the table), arm_pairs.csv (the paper's Tables 2 and 5 on the
A12 scale: the paper's implied, ours, the authors' code's, ours minus theirs) and comparison.html
(docs/authors-arm.md).""",
    "check-config": """\
Each FILE read as the workflow reads a --configfile: at most 1 MiB of UTF-8 YAML, no anchors or aliases, no key
given twice, a mapping at the top. Silent with status 0 when every file passes; otherwise one line naming the
file (and the line in it) and status 2. scripts/reproduce.sh runs it on every --configfile before Snakemake,
which would parse the files first and word a refusal its own way.

example: edqd check-config config.yaml""",
}
"""Each subcommand's description (``edqd COMMAND --help``), below its one-line help."""

ANALYSIS_STEPS = frozenset({"optimum", "metrics", "authors-metrics", "stats", "definitions",
                            "tables", "figures", "ablation-compare", "battery-analyse", "battery-figures"})


def description(name: str) -> str:
    """The description of ``edqd NAME``: its text, and for an analysis step the note on --out."""
    return DESCRIPTIONS[name] + (f"\n\n{ANALYSIS}" if name in ANALYSIS_STEPS else "")
