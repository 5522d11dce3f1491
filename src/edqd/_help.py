"""What ``edqd COMMAND --help`` says above the flags: what the subcommand reads and writes, and an example.

Apart from cli.py so that the command's file stays its parser; like it, in no workflow step (edqd.stages). Each
text is short on purpose: the flags' own help gives the defaults, docs/ the reasons.
"""

from __future__ import annotations

ANALYSIS = ("An analysis step of the workflow (its rule calls it with --config-json); it writes exactly the --out "
            "files.")
"""Said after the description of every analysis step (``description``)."""

DESCRIPTIONS: dict[str, str] = {
    "run": """\
One run of one treatment and seed, into the directory --out: run.npz (final maps, swarm-map, genomes),
history.csv (one row per generation, 0 to G-1), run.json, authors.npz, authors_history.csv and final_state.npz
(the state before the last generation, which animate, robustness and battery replay). The same config and seed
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
    "robustness": """\
A run's final swarm (final_state.npz in --run-dir) in a world where one token colour vanished, evolved on for
--generations generations into --out: adaptation.csv, library.csv and experiment.json (docs/metrics.md,
"Robustness"). The config must be the run's (the same --config and --preset).""",
    "robustness-analyse": """\
The robustness experiment's metrics, curves, statistics, one table per metric and summary.html.""",
    "robustness-figures": """\
The robustness experiment's figures (PNG, PDF) from its metrics.csv and curves.csv.""",
    "battery": """\
A run's final swarm (final_state.npz in --run-dir) after each named --change, online and with its library
deployed, into one --out directory per change: library.csv, adaptation.csv, deployed.csv, experiment.json
(docs/metrics.md, "The battery"). The config must be the run's (the same --config and --preset).""",
    "battery-analyse": """\
The battery's metrics, curves, references, statistics, verdict per change, tests.html and summary.html.""",
    "battery-figures": """\
One figure per change of the battery (PNG, PDF) from its curves.csv and references.csv.""",
    "check-config": """\
Each FILE read as the workflow reads a --configfile: at most 1 MiB of UTF-8 YAML, no anchors or aliases, no key
given twice, a mapping at the top. Silent with status 0 when every file passes; otherwise one line naming the
file (and the line in it) and status 2. scripts/reproduce.sh runs it on every --configfile before Snakemake,
which would parse the files first and word a refusal its own way.

example: edqd check-config config.yaml""",
}
"""Each subcommand's description (``edqd COMMAND --help``), below its one-line help."""

ANALYSIS_STEPS = frozenset({"optimum", "metrics", "stats", "tables", "figures", "ablation-compare",
                            "robustness-analyse", "robustness-figures", "battery-analyse", "battery-figures"})


def description(name: str) -> str:
    """The description of ``edqd NAME``: its text, and for an analysis step the note on --out."""
    return DESCRIPTIONS[name] + (f"\n\n{ANALYSIS}" if name in ANALYSIS_STEPS else "")
