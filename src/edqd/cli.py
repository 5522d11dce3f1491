"""The ``edqd`` command line: the parser and the dispatch to the step modules (``edqd --help`` lists them).

The overview it prints is ``edqd._help.OVERVIEW``; each subcommand's code, defaults and ranges are its step module's.
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
import sys
import traceback
from dataclasses import fields
from pathlib import Path
from types import ModuleType

import edqd._numba_cache  # noqa: F401  first, before a module with a kernel: shares Numba's cache across clones

# isort: split
from edqd._args import OUT_DIR, OUT_FILE, SEED, Help, Parser, finite, flag, settings_help
from edqd._help import METRICS_CSV, OVERVIEW, TREATMENT, description
from edqd._io import RunFileError
from edqd._usage import usage_line
from edqd.changes import DEFAULTS as CHANGES

# The parser and the dispatch only: each subcommand's code, defaults and ranges are its step module's (Settings,
# main), imported by name: this file is in no workflow step (edqd.stages), a step imports only what it needs.
STEPS: dict[str, str] = {name: "edqd.steps." + name.replace("-", "_") for name in (
    "run", "snapshot", "animate", "optimum", "metrics", "authors-metrics", "stats", "tables", "figures",
    "definitions", "config-report", "ablation-compare", "progress", "battery", "battery-analyse", "battery-figures",
    "authors-build", "authors-run", "authors-convert", "authors-code-metrics", "authors-compare", "check-config")}


def step(command: str) -> ModuleType:
    """The step module of ``edqd COMMAND`` (edqd.steps.<command>)."""
    return importlib.import_module(STEPS[command])


def _flag(p: argparse.ArgumentParser, command: str, name: str, help: str | None = None, **kw) -> None:
    flag(p, step(command).Settings, name, help, **kw)


def _config_args(p: argparse.ArgumentParser, command: str) -> None:
    _flag(p, command, "--config", "YAML config")
    p.add_argument("--preset", help="preset of the config to apply: smoke, quick, ... (default: paper)")
    p.add_argument("--config-json", help="the resolved config as JSON, or @FILE (used by the workflow)")


def _run_args(p: argparse.ArgumentParser, command: str, out: str | None = None) -> None:
    """The flags of a step that simulates one run: its config, treatment and seed."""
    _config_args(p, command)
    p.add_argument("--treatment", required=True, help=TREATMENT)
    p.add_argument("--seed", required=True, type=SEED, help="integer >= 0")
    if out:
        p.add_argument("--out", required=True, type=OUT_DIR, help=out)


def _final_state_args(p: argparse.ArgumentParser, command: str) -> None:
    """The flags of a job that goes on from a finished run's final state in a changed world (battery)."""
    _run_args(p, command)
    p.add_argument("--run-dir", required=True, type=Path, help="the run's directory (final_state.npz, run.npz, ...)")
    _flag(p, command, "--generations", "K: generations of evolution after the change", required=True)


def _analysis_args(p: argparse.ArgumentParser, command: str, inputs: dict[str, str], out: str, more: str = "",
                   after: str = "") -> None:
    """An analysis step's flags: ``inputs`` (flag -> help; ``...`` ends one of files), --config-json, ``--out``."""
    for name, text in inputs.items():
        p.add_argument(f"--{name}", required=True, type=Path, nargs="+" if text.endswith("...") else None,
                       help=text.removesuffix("..."))
    if any(f.metadata.get("ok") for f in fields(step(command).Settings)):
        p.add_argument("--config-json", help=settings_help(step(command).Settings, more) + after)
    p.add_argument("--out", required=True, nargs="+", type=OUT_FILE, help=out)


def build_parser() -> argparse.ArgumentParser:
    """The `edqd` command line: every subcommand with its arguments (the workflow's rules call them)."""
    ap = Parser(prog="edqd", description=OVERVIEW, formatter_class=Help)  # one line per subcommand
    ap.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser, title="commands", metavar="COMMAND")

    def add(name: str, help: str) -> argparse.ArgumentParser:  # its --help: the description, then the flags
        return sub.add_parser(name, help=help, description=f"{help}.\n\n{description(name)}",
                              formatter_class=argparse.RawDescriptionHelpFormatter)

    p = add("run", help="one run: run.npz, history.csv, final_state.npz")
    _run_args(p, "run", out="output directory of the run")
    _flag(p, "run", "--generations", "override run.generations")

    p = add("snapshot", help="PNG of the arena with random controllers")
    _config_args(p, "snapshot")
    _flag(p, "snapshot", "--seed", "integer >= 0: the random controllers' and the arena's", type=SEED)
    _flag(p, "snapshot", "--iterations", "iterations before the picture")
    p.add_argument("--rays", action="store_true", help="draw the 12 sensor rays of every robot")
    p.add_argument("--zoom", type=finite(), nargs=3, metavar=("X", "Y", "HALF_WIDTH"),
                   help="draw only the square of this centre and half-width, in world px (default: the whole arena)")
    _flag(p, "snapshot", "--out", "the PNG to write, its folder made if missing", type=OUT_FILE)

    p = add("animate", help="GIF of one generation's lifetime of a run")
    _config_args(p, "animate")
    p.add_argument("--treatment", required=True, help=TREATMENT)
    _flag(p, "animate", "--seed", "integer >= 0", type=SEED)
    _flag(p, "animate", "--out", ".gif, or .mp4 if ffmpeg is installed; its folder made if missing", type=OUT_FILE)
    _flag(p, "animate", "--generations", "the generation to animate, 0 to run.generations - 1 as in history.csv "
          "(default: the last, or the state's with --state)")
    p.add_argument("--state", type=Path, help="start from this final_state.npz or checkpoint.npz of `edqd run` (same "
                   "config, treatment and seed)")
    _flag(p, "animate", "--every", "iterations between frames")
    _flag(p, "animate", "--fps", "frames per second")
    _flag(p, "animate", "--dpi", "resolution: 100 gives 880 x 704 px")
    p.add_argument("--svg", type=OUT_FILE,
                   help="also write an SVG with the GIF inside (it plays in Snakemake's report and any browser)")

    p = add("optimum", help="best fitness per cell over all runs -> optimum.npz")
    p.add_argument("--runs", required=True, nargs="+", type=Path, help="run.npz of every run")
    p.add_argument("--out", required=True, type=OUT_FILE, help="optimum.npz to write")

    p = add("metrics", help="per-run metrics, n_occ history, maps of all runs")
    _analysis_args(p, "metrics", {"runs": "run.npz of every run...", "optimum": "optimum.npz from `edqd optimum`",
                                  "histories": "history.csv of each run, same order..."},
                   "runs.csv, n_occ_history.csv, maps.npz, localmaps.csv")

    p = add("authors-metrics", help="per-run metrics under the authors' measurement definition")
    _analysis_args(p, "authors-metrics", {"runs": "run.npz of every run (authors.npz beside each)..."},
                   "runs.csv (the columns of `edqd metrics`' runs.csv)")

    p = add("stats", help="the paper's tests for every pair of treatments")
    _analysis_args(p, "stats", {"metrics": METRICS_CSV},
                   "n_occ.csv, localmap_precision.csv, swarm_map_precision.csv, omnibus.csv")

    p = add("tables", help="the paper's tables and the comparison with them")
    _analysis_args(p, "tables", {"metrics": METRICS_CSV, "stats": "the CSV files of `edqd stats`..."},
                   "{uniqB,numBehaviours,precisionLM,swarmP,paper_comparison}.{csv,tex,html}, pairwise_tests.html")

    p = add("figures", help="the paper's figures (PNG, PDF)")
    _analysis_args(p, "figures", {"metrics": METRICS_CSV, "history": "n_occ_history.csv from `edqd metrics`",
                                  "maps": "maps.npz from `edqd metrics`",
                                  "runs": "run.npz of every run: the maps' geometry (n_bins, evo.bin_scale) is "
                                          "theirs..."}, "figure files, e.g. n_occ_violin.png")

    p = add("definitions", help="the paper's tables under every measurement definition, side by side")
    p.add_argument("--labels", required=True, nargs="+", help="one label per view, e.g. 'ours, N = 30'")
    _analysis_args(p, "definitions", {"metrics": "runs.csv of each view, in the order of --labels...",
                                      "paper-z": "paper_z.csv of each view, in the same order..."},
                   "definitions.html")

    p = add("config-report", help="the resolved config as YAML and HTML")
    _config_args(p, "config-report")
    p.add_argument("--out", required=True, nargs="+", type=OUT_FILE, help="config.yaml and/or config.html")

    p = add("ablation-compare", help="the paper's conclusions: authors' code vs its text")
    _analysis_args(p, "ablation-compare",
                   {"authors": "runs.csv and the pairwise stats CSVs of the authors' reading...",
                    "paper": "runs.csv and the pairwise stats CSVs of the paper's reading..."},
                   "comparison.csv, .html and/or .tex", after=', and for the captions "preset", "seeds", '
                   '"generations", "paper_reading", "authors_reading"')

    p = add("progress", help="where the latest workflow run stands, time left")
    _flag(p, "progress", "--dir", "the workflow's directory", type=Path)
    _flag(p, "progress", "--watch", "print again every SECONDS until the run is done", type=float, metavar="SECONDS")

    p = add("battery", help="a run's final swarm after named changes (issue 12)")
    _final_state_args(p, "battery")
    p.add_argument("--change", required=True, nargs="+",
                   help="one or more of vanish-{green,red}, vanish_replace-{green,red}, poison-{green,red}, "
                        "relocate, scarcity, neutral-{green,red}, relocate_distance (one after the other, each "
                        "from the run's final state)")
    p.add_argument("--no-deploy", action="store_true", help="skip the library deployed (no deployed.csv)")
    p.add_argument("--battery-json", help="the changes' parameters (their defaults: edqd.changes) and the maps at "
                   f'deployment, or @FILE: {json.dumps(CHANGES)[:-1]}, "deploy_maps": "library"}}')
    p.add_argument("--out", required=True, nargs="+", type=OUT_DIR,
                   help="output directory of each change's experiment, in the order of --change")

    p = add("battery-analyse", help="metrics, stats, verdicts and summary of the battery")
    _analysis_args(p, "battery-analyse", {"experiments": "directories of `edqd battery`..."},
                   "metrics.csv, curves.csv, references.csv, stats.csv, deploy.csv, cells.csv, summary.html, "
                   "tests.html", ', "changes": [...], "generations": G, "seeds": n')

    p = add("battery-figures", help="one figure per change of the battery (PNG, PDF)")
    _analysis_args(p, "battery-figures", {t: f"{t}.csv of `edqd battery-analyse`" for t in
                                          ("curves", "references")}, "{change}.png and/or .pdf")

    p = add("check-config", help="config files read strictly, as the workflow reads them")
    p.add_argument("files", nargs="+", metavar="FILE", help="YAML config files (e.g. each --configfile)")
    _authors_args(sub, add)
    return ap


def _authors_args(sub: argparse._SubParsersAction, add) -> None:
    """The authors' arm's subcommands (docs/authors-arm.md)."""
    code = "a checkout of the authors' repository asteyven/EDQD-GECCO2018 (with prj/EDQD)"
    p = add("authors-build", help="build the authors' code in the user's checkout")
    p.add_argument("--code", required=True, type=Path, help=code)
    p.add_argument("--setup", type=Path, help="a script to run first with bash (scripts/setup-authors.sh: the "
                   "Debian packages the build needs)")
    p.add_argument("--out", required=True, type=OUT_FILE, help="a JSON stamp naming the binary")
    p = add("authors-run", help="one headless run of the authors' code for a treatment and seed")
    p.add_argument("--code", required=True, type=Path, help=code + ", built")
    p.add_argument("--treatment", required=True, help=TREATMENT)
    p.add_argument("--seed", required=True, type=SEED, help="integer in [0, 2**31 - 1]: gRandomSeed")
    p.add_argument("--out", required=True, type=OUT_DIR, help="output directory (the authors' logs go to logs/)")
    p.add_argument("--max-it", type=int, help="a shortened trial: gMaxIt (default: the authors' 804000)")
    p = add("authors-convert", help="an authors' run's logs -> authors.npz, authors_history.csv")
    p.add_argument("--run-dir", required=True, type=Path, help="the run's log directory (eog_*, bestmap_*, "
                   "properties_*)")
    p.add_argument("--treatment", required=True, help=TREATMENT)
    p.add_argument("--seed", type=SEED, help="the seed the run must have (its properties file's gRandomSeed)")
    p.add_argument("--generations", type=int, help="generations to read (default: all the log holds)")
    p.add_argument("--out", required=True, type=OUT_DIR, help="output directory")
    p = add("authors-code-metrics", help="every converted authors' run -> one table of the authors' measurements")
    p.add_argument("--runs", required=True, nargs="+", type=Path, help="directories of `edqd authors-convert`")
    p.add_argument("--out", required=True, type=OUT_FILE, help="the CSV to write")
    p = add("authors-compare", help="the authors' code's runs beside ours at the same N (authors' definition)")
    p.add_argument("--arm", required=True, type=Path, help="authors_code_runs.csv of `edqd authors-code-metrics`")
    p.add_argument("--runs", required=True, nargs="+", type=Path, help="our run directories, seeds 0..N-1")
    p.add_argument("--out", required=True, nargs="+", type=OUT_FILE, help="arm_runs.csv, arm_pairs.csv, "
                   "comparison.html")


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


def main(argv: list[str] | None = None) -> int:
    """The ``edqd`` command. Every error is one line on stderr (the traceback too with ``-v``).

    Status 2: a bad input (a config value, a flag, an input or output file; the message names it), also when a
    system error (OSError) names the file. Status 1: an error the checks did not foresee (a bug; see ``-v``).
    """
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # a bad flag (one line on stderr, status 2) or --help (status 0)
        return e.code if isinstance(e.code, int) else 2
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        status = step(args.command).main(args)
        if args.command not in ("progress", "check-config"):  # a job's CPU time and peak memory, its log's last line
            logging.getLogger(f"edqd.{args.command}").info(usage_line())
        return status
    except KeyboardInterrupt:
        print(f"edqd {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, RunFileError) as e:  # config, treatment, seed, file errors name it
        if args.verbose:
            traceback.print_exc()
        print(f"edqd {args.command}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:  # unforeseen: still one line; -v shows where
        if args.verbose:
            traceback.print_exc()
        print(f"edqd {args.command}: error: unexpected {type(e).__name__}: {_one_line(e)} (edqd -v {args.command} "
              "... shows the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
