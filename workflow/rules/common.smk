# The workflow's config, validated and resolved once by the package (edqd.workflow: preset, --config, every
# check, the ablation's readings, each step's settings), then what only a Snakefile can hold: the schema's
# validation, wildcard constraints, params and input functions, and the targets. Rule files hold only rules.
import os
import re
import shlex
import shutil
import sys
from pathlib import Path

import jsonschema
from snakemake.exceptions import WorkflowError
from snakemake.logging import logger
from snakemake.utils import validate

from edqd import authors_code
from edqd import workflow as wf
from edqd._validate import ConfigError
from edqd._yaml import read_config_file
from edqd._snakemake import one_reevaluation_timer
from edqd.stages import stage_hash
from edqd.analysis._definitions import DEFINITIONS_PAGE, VIEW_PATTERN, parse_view, views
from edqd.viz import report as report_of_results
from edqd.workflow import (
    BATTERY_FILES,
    BATTERY_TABLES,
    COMPARISON_TABLES,
    FIGURES,
    PAIRWISE_STATS,
    READINGS,
    STATS,
    TABLES,
)

# Snakemake's scheduler otherwise wakes once a second per finished job, and soon takes most of a core
# (edqd._snakemake says why; benchmarks/scheduler.py measured it, removed; in git at 18e6e9d).
one_reevaluation_timer()

SCHEMA = "../schemas/config.schema.yaml"
ENV = "../envs/edqd.yaml"
SRC = Path(workflow.basedir) / "src" / "edqd"


def schema_validated(cfg, what):
    """Snakemake's validate (it fills the schema's defaults), with an error of one line naming the field."""
    try:
        validate(cfg, SCHEMA)
    except WorkflowError as e:
        err = e.__context__
        if not isinstance(err, jsonschema.ValidationError):
            raise
        field = ".".join(str(k) for k in err.absolute_path) or "(top level)"
        raise WorkflowError(
            f"invalid config ({what}): {field}: {err.message}"
        ) from None
    return cfg


# config.yaml, then the preset, then --configfile and --config (they win; a file that overrides every value of the
# preset is refused, one that overrides some is announced), every check; ARMS: the config of each
# arm, the wildcard `arm` of every results path of simulate -> optimum -> metrics -> stats: "" for the main
# workflow (results/runs/...), ablation/{reading}/ for a reading of the fidelity ablation (docs/fidelity.md §3).
# Snakemake has read the config files with a plain YAML loader; read them again strictly (edqd._yaml: bounded
# size, no aliases, no key given twice) before anything walks their values.
# `snakemake --report` shows the results under results/, so it takes their config (results/config.yaml), not the
# command line's alone; a --config that disagrees with them stops it, naming both (edqd.viz.report).
OVERRIDES = workflow.config_settings.overwrite_config or {}
# The authors' arm's keys (authors_*; target `authors`, docs/authors-arm.md) are not the main workflow's: taken
# out of the config here, so that nothing else sees them and results/config.yaml is as before.
OVERRIDES = dict(OVERRIDES)
try:
    AUTHORS = authors_code.arm_settings(config, OVERRIDES)
except authors_code.AuthorsCodeError as e:
    raise WorkflowError(f"invalid config: {e}") from None
try:
    CLI_FILES = {str(f) for f in workflow.config_settings.configfiles}
    FILES = {str(f): read_config_file(f) for f in workflow.configfiles}
    CLI_CONFIGS = {
        f: c for f, c in FILES.items() if f in CLI_FILES and isinstance(c, dict)
    }
    BASE = next((c for f, c in FILES.items() if f not in CLI_FILES), None)
    if report_of_results.reporting():
        OVERRIDES = report_of_results.follow_results(
            config,
            OVERRIDES,
            given=bool(OVERRIDES),
            resolve=lambda c, o: wf.resolve(
                c, o, schema_validated, CLI_CONFIGS, BASE
            ).config,
        )
    RESOLVED = wf.resolve(config, OVERRIDES, schema_validated, CLI_CONFIGS, BASE)
except ConfigError as e:  # the config checks' and the report's (ReportConfigError)
    raise WorkflowError(str(e)) from None
for note in RESOLVED.notes:
    logger.warning(f"edqd: {note}")
config.clear()
config.update(RESOLVED.config)
ARMS = RESOLVED.arms
TREATMENTS = RESOLVED.treatments
BATTERY = RESOLVED.battery
BATTERY_CHANGES = wf.battery_changes(BATTERY)
# each analysis of the battery: its directory -> its changes (the target `battery`'s, the default target's)
BATTERY_SCOPES = wf.battery_scopes(BATTERY)
BATTERY_JOB_CHANGES = list(
    dict.fromkeys(c for cs in BATTERY_SCOPES.values() for c in cs)
)


wildcard_constraints:
    treatment="|".join(
        re.escape(t)
        for t in dict.fromkeys(t for c in ARMS.values() for t in c["treatments"])
    ),
    seed=r"\d+",
    change="|".join(re.escape(c) for c in BATTERY_JOB_CHANGES) or "(?!)",
    arm="(ablation/(" + "|".join(READINGS) + ")/)?",
    view=VIEW_PATTERN,


# `edqd` is the package's command; find it beside this interpreter when its bin/ is not on PATH
# (e.g. `.venv/bin/snakemake` without an activated environment).
if shutil.which("edqd") is None:
    shell.prefix(
        f"set -euo pipefail; PATH={shlex.quote(os.path.dirname(sys.executable))}:$PATH; "
    )

# `snakemake --report reports/report.html` needs reports/ to exist.
Path("reports").mkdir(exist_ok=True)


# ---------------------------------------------------------------------------------------------------
# params: the settings file each step reads, and a hash of the sources it can import (an edit reruns it)
# ---------------------------------------------------------------------------------------------------
def source_hash(subcommand):
    """A hash of the source files that `edqd SUBCOMMAND` can import (edqd.stages): an edit of one reruns the step.

    Snakemake does not rerun a job when a package its command imports changes; this param does. A touch or a
    checkout changes nothing.
    """
    return stage_hash(subcommand, SRC)


def run_dir(wildcards, output):
    """The directory of one run: `edqd run --out DIR` writes DIR/run.npz and DIR/history.csv."""
    return str(Path(output.run).parent)


def arm_config(wildcards):
    """The config of the job's arm: the main workflow's, or one reading's of the ablation."""
    return ARMS[wildcards.get("arm", "")]


def run_settings(wildcards):
    """The config one run of the job's arm reads (sim, evo, run)."""
    return wf.settings_file("run", wf.run_settings(arm_config(wildcards)))


def main_run_settings(wildcards=None):
    """The run config of the main workflow (the battery and the animations continue its runs)."""
    return wf.settings_file("run", wf.run_settings(config))


def stats_settings(wildcards):
    return wf.settings_file("stats", wf.stats_settings(arm_config(wildcards)))


def tables_settings(wildcards=None):
    return wf.settings_file("tables", wf.tables_settings(config))


def figures_settings(wildcards=None):
    return wf.settings_file("figures", wf.figures_settings(config))


def full_config_settings(wildcards=None):
    """The whole resolved config, in config.yaml's order (for the report)."""
    return wf.settings_file("config", config, sort_keys=False)


def battery_job_settings(wildcards=None):
    return wf.settings_file("battery", wf.battery_job_settings(BATTERY))


def battery_analysis_settings(changes):
    """The settings of one analysis of the battery (``BATTERY_SCOPES``): its changes, in order."""
    return lambda wildcards=None: wf.settings_file(
        "battery_analysis", wf.battery_analysis_settings(config, BATTERY, changes)
    )


def battery_figures_settings(wildcards=None):
    return wf.settings_file("battery_figures", wf.battery_figures_settings(config))


def ablation_settings(wildcards=None):
    return wf.settings_file("ablation", wf.ablation_settings(RESOLVED))


# ---------------------------------------------------------------------------------------------------
# inputs and targets
# ---------------------------------------------------------------------------------------------------
def view_runs(wildcards):
    """The runs per treatment of the job's view (edqd.analysis._definitions): seeds 0..N-1.

    A view (wildcard `view`: "", "authors/", "n31/", "n31/authors/") is one measurement definition at one run
    count; the ablation's arms have only the view "", all their seeds.
    """
    if wildcards.get("arm", ""):
        return arm_config(wildcards)["seeds"]
    return parse_view(wildcards.get("view", ""), config["seeds"]).n


def all_runs(name):
    """Input function: the file `name` of every run of the job's arm and view, in config order."""

    def runs(wildcards):
        cfg = arm_config(wildcards)
        return expand(
            f"results/{wildcards.get('arm', '')}runs/{{treatment}}/{{seed}}/{name}",
            treatment=cfg["treatments"],
            seed=range(view_runs(wildcards)),
        )

    return runs


# Every view but today's ("": ours at min(seeds, 30) runs) and its directory prefix under results/.
VIEWS = views(config["seeds"])
OTHER_VIEWS = [v.prefix for v in VIEWS if v.prefix]
BASE_SEEDS = VIEWS[0].n


def get_animation_output():
    return expand(
        "results/animations/{treatment}.{ext}",
        ext=["gif", "svg"],
        treatment=[t for t in config["animation"]["treatments"] if t in TREATMENTS],
    )


# The order of work (`priority:` of each rule): the simulations before the battery jobs they make ready, and
# the paper's analysis as soon as the last simulation ends, so that the paper's figures and tables come first.
PRIORITY = {"paper": 100, "simulate": 50}


def get_paper_output():
    """The paper's part of the default target, the target `paper`: figures, tables, comparison, config."""
    return [
        *expand("results/figures/{figure}.{ext}", figure=FIGURES, ext=["png", "pdf"]),
        *expand(
            "results/tables/{table}.{ext}",
            table=[*TABLES, *COMPARISON_TABLES],
            ext=["csv", "tex", "html"],
        ),
        "results/tables/pairwise_tests.html",
        *expand(
            "results/{view}tables/{table}.{ext}",
            view=OTHER_VIEWS,
            table=[*TABLES, *COMPARISON_TABLES],
            ext=["csv", "tex", "html"],
        ),
        *expand("results/{view}tables/pairwise_tests.html", view=OTHER_VIEWS),
        f"results/tables/{DEFINITIONS_PAGE}",
        "results/provenance.json",  # the report's home page: the preset and commit of the comparison
        "results/config.yaml",
        "results/config.html",
    ]


def get_final_output():
    return [*get_paper_output(), *get_default_battery_output(), *get_animation_output()]


def ablation_inputs(reading):
    """What the comparison reads of one reading: its per-run metrics and its pairwise statistics."""
    return [
        f"results/ablation/{reading}/metrics/runs.csv",
        *expand(f"results/ablation/{reading}/stats/{{name}}.csv", name=PAIRWISE_STATS),
    ]


def battery_files(name, changes=None):
    """The file `name` of each of `changes` (the battery's all by default) of every run, in config order."""
    return expand(
        f"{wf.BATTERY_DIR}/{{change}}/{{treatment}}/{{seed}}/{name}",
        change=BATTERY_CHANGES if changes is None else changes,
        treatment=TREATMENTS,
        seed=range(config["seeds"]),
    )


def battery_job_outputs():
    """What one battery job writes, by name (edqd.workflow.BATTERY_FILES; deployed.csv only with battery.deploy)."""
    return {
        Path(name).stem: f"{wf.BATTERY_DIR}/{{change}}/{{treatment}}/{{seed}}/{name}"
        for name in BATTERY_FILES
        if BATTERY["deploy"] or name != "deployed.csv"
    }


def battery_outputs(wildcards):
    """The directory of one battery job: one (change, run)."""
    return f"{wf.BATTERY_DIR}/{wildcards.change}/{wildcards.treatment}/{wildcards.seed}"


def battery_analysis_output(scope):
    """What one analysis of the battery writes under `scope`: summary, tests, tables, a figure per change."""
    return [
        f"{scope}/summary.html",
        f"{scope}/tests.html",
        *expand(f"{scope}/{{t}}.csv", t=BATTERY_TABLES),
        *expand(
            f"{scope}/figures/{{c}}.{{ext}}",
            c=BATTERY_SCOPES[scope],
            ext=["png", "pdf"],
        ),
    ]


def get_battery_output():
    """The target `battery`: the analysis of every change."""
    return battery_analysis_output(wf.BATTERY_DIR)


def get_default_battery_output():
    """The default target's changed world (battery.default_target_changes): its analysis, or none."""
    scope = (
        wf.DEFAULT_TARGET_DIR
        if wf.DEFAULT_TARGET_DIR in BATTERY_SCOPES
        else wf.BATTERY_DIR
    )
    return (
        battery_analysis_output(scope)
        if wf.battery_changes(BATTERY, default_target=True)
        else []
    )


def get_ablation_output():
    return expand("results/ablation/comparison.{ext}", ext=["csv", "tex", "html"])


# ---------------------------------------------------------------------------------------------------------------
# the authors' arm (target `authors`, not part of `all`; docs/authors-arm.md): its settings (AUTHORS, above), the
# user's checkout checked only when a job of the target is planned
# ---------------------------------------------------------------------------------------------------------------
AUTHORS_TREATMENTS = "|".join(re.escape(t) for t in AUTHORS["authors_treatments"])


def authors_checkout(wildcards=None):
    """The user's checkout of the authors' code (authors_code), or a one-line error before any job runs."""
    try:
        return str(authors_code.check_checkout(AUTHORS["authors_code"]))
    except authors_code.AuthorsCodeError as e:
        raise WorkflowError(str(e)) from None


def authors_makefile(wildcards=None):
    return str(Path(authors_checkout()) / "Makefile")


def authors_files(name):
    """The file `name` of every converted authors' run, in config order."""
    return expand(
        f"results/authors_code/{{treatment}}/{{seed}}/{name}",
        treatment=AUTHORS["authors_treatments"],
        seed=range(AUTHORS["authors_seeds"]),
    )


def authors_our_runs(name):
    """Input function: the file `name` of our runs the arm is compared with, at the same N and length.

    The arm's treatments, seeds 0..authors_seeds-1; a one-line error when this workflow has fewer runs, not
    those treatments, or another run length than the arm's authors_generations.
    """

    def runs(wildcards):
        ours = config["run"]["generations"]
        missing = [
            t for t in AUTHORS["authors_treatments"] if t not in config["treatments"]
        ]
        if (
            missing
            or AUTHORS["authors_seeds"] > config["seeds"]
            or ours != AUTHORS["authors_generations"]
        ):
            raise WorkflowError(
                f"authors_compare: the arm ({AUTHORS['authors_seeds']} runs of {AUTHORS['authors_treatments']}, "
                f"{AUTHORS['authors_generations']} generations) needs as many of our runs of the same length; this "
                f"workflow has seeds = {config['seeds']}, treatments = {config['treatments']}, run.generations = "
                f"{ours}; for the arm alone, ask for results/metrics/authors_code_runs.csv"
            )
        return expand(
            f"results/runs/{{treatment}}/{{seed}}/{name}",
            treatment=AUTHORS["authors_treatments"],
            seed=range(AUTHORS["authors_seeds"]),
        )

    return runs


AUTHORS_COMPARISON = [
    f"results/authors_code/tables/{n}"
    for n in ("arm_runs.csv", "arm_pairs.csv", "comparison.html")
]


def get_authors_output():
    return ["results/metrics/authors_code_runs.csv", *AUTHORS_COMPARISON]
