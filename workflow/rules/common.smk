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

from edqd import workflow as wf
from edqd._validate import ConfigError
from edqd._yaml import read_config_file
from edqd._snakemake import one_reevaluation_timer
from edqd.stages import stage_hash
from edqd.viz import report as report_of_results
from edqd.workflow import (
    BATTERY_TABLES,
    COMPARISON_TABLES,
    FIGURES,
    PAIRWISE_STATS,
    READINGS,
    ROBUSTNESS_FIGURES,
    ROBUSTNESS_METRICS,
    STATS,
    TABLES,
)

# Snakemake's scheduler otherwise wakes once a second per finished job, and soon takes most of a core
# (edqd._snakemake says why; benchmarks/scheduler.py measures it).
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
except (ConfigError, report_of_results.ReportConfigError) as e:
    raise WorkflowError(str(e)) from None
for note in RESOLVED.notes:
    logger.warning(f"edqd: {note}")
config.clear()
config.update(RESOLVED.config)
ARMS = RESOLVED.arms
TREATMENTS = RESOLVED.treatments
BATTERY = RESOLVED.battery
BATTERY_CHANGES = wf.battery_changes(BATTERY)


wildcard_constraints:
    treatment="|".join(
        re.escape(t)
        for t in dict.fromkeys(t for c in ARMS.values() for t in c["treatments"])
    ),
    seed=r"\d+",
    change="green|red",
    arm="(ablation/(" + "|".join(READINGS) + ")/)?",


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
    return ARMS[wildcards.arm]


def run_settings(wildcards):
    """The config one run of the job's arm reads (sim, evo, run)."""
    return wf.settings_file("run", wf.run_settings(arm_config(wildcards)))


def main_run_settings(wildcards=None):
    """The run config of the main workflow (the robustness experiment and animations continue its runs)."""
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


def robustness_analysis_settings(wildcards=None):
    return wf.settings_file(
        "robustness_analysis", wf.robustness_analysis_settings(config)
    )


def robustness_figures_settings(wildcards=None):
    return wf.settings_file(
        "robustness_figures", wf.robustness_figures_settings(config)
    )


def battery_job_settings(wildcards=None):
    return wf.settings_file("battery", wf.battery_job_settings(BATTERY))


def battery_analysis_settings(wildcards=None):
    return wf.settings_file(
        "battery_analysis", wf.battery_analysis_settings(config, BATTERY)
    )


def battery_figures_settings(wildcards=None):
    return wf.settings_file("battery_figures", wf.battery_figures_settings(config))


def ablation_settings(wildcards=None):
    return wf.settings_file("ablation", wf.ablation_settings(RESOLVED))


# ---------------------------------------------------------------------------------------------------
# inputs and targets
# ---------------------------------------------------------------------------------------------------
def all_runs(name):
    """Input function: the file `name` of every run of the job's arm, in config order."""

    def runs(wildcards):
        cfg = arm_config(wildcards)
        return expand(
            f"results/{wildcards.arm}runs/{{treatment}}/{{seed}}/{name}",
            treatment=cfg["treatments"],
            seed=range(cfg["seeds"]),
        )

    return runs


def robustness_files(name):
    """The file `name` of every robustness job: per change, treatment and seed, in config order."""
    return expand(
        f"results/robustness/{{change}}/{{treatment}}/{{seed}}/{name}",
        change=config["robustness"]["vanish"],
        treatment=TREATMENTS,
        seed=range(config["seeds"]),
    )


def get_robustness_output():
    if not config["robustness"]["enabled"]:
        return []
    return [
        "results/robustness/summary.html",
        *expand("results/robustness/{m}.html", m=ROBUSTNESS_METRICS),
        *expand(
            "results/robustness/{f}.{ext}", f=ROBUSTNESS_FIGURES, ext=["png", "pdf"]
        ),
    ]


def get_animation_output():
    return expand(
        "results/animations/{treatment}.{ext}",
        ext=["gif", "svg"],
        treatment=[t for t in config["animation"]["treatments"] if t in TREATMENTS],
    )


# The order of work (`priority:` of each rule): the simulations before the robustness jobs they make ready, and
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
        "results/provenance.json",  # the report's home page: the preset and commit of the comparison
        "results/config.yaml",
        "results/config.html",
    ]


def get_final_output():
    return [*get_paper_output(), *get_robustness_output(), *get_animation_output()]


def ablation_inputs(reading):
    """What the comparison reads of one reading: its per-run metrics and its pairwise statistics."""
    return [
        f"results/ablation/{reading}/metrics/runs.csv",
        *expand(f"results/ablation/{reading}/stats/{{name}}.csv", name=PAIRWISE_STATS),
    ]


def battery_files(name):
    """The file `name` of every change of every run (the battery's jobs), in config order."""
    return expand(
        f"results/battery/{{change}}/{{treatment}}/{{seed}}/{name}",
        change=BATTERY_CHANGES,
        treatment=TREATMENTS,
        seed=range(config["seeds"]),
    )


def battery_outputs(name):
    """The file `name` of each change of one run: the outputs of its battery job."""
    return expand(
        f"results/battery/{{change}}/{{{{treatment}}}}/{{{{seed}}}}/{name}",
        change=BATTERY_CHANGES,
    )


def battery_out_dirs(wildcards):
    return [
        f"results/battery/{c}/{wildcards.treatment}/{wildcards.seed}"
        for c in BATTERY_CHANGES
    ]


def get_battery_output():
    """The target `battery` (not part of the default target): summary, tests, tables, a figure per change."""
    return [
        "results/battery/summary.html",
        "results/battery/tests.html",
        *expand("results/battery/{t}.csv", t=BATTERY_TABLES),
        *expand(
            "results/battery/figures/{c}.{ext}", c=BATTERY_CHANGES, ext=["png", "pdf"]
        ),
    ]


def get_ablation_output():
    return expand("results/ablation/comparison.{ext}", ext=["csv", "tex", "html"])
