# Helpers of the workflow: the preset merge, validation, wildcard constraints, the
# per-step config and source hashes (params), and the target list. Rule files hold only rules.
import copy
import hashlib
import json
import math
import os
import re
import shlex
import shutil
import sys
from pathlib import Path

import jsonschema
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from edqd.config import ConfigFileError, RunConfig, apply_preset, deep_merge

SCHEMA = "../schemas/config.schema.yaml"
ENV = "../envs/edqd.yaml"
SRC = Path(workflow.basedir) / "src" / "edqd"


# ---------------------------------------------------------------------------------------------------
# configuration: config.yaml + --config, then the preset, then --config again (it wins), validated
# ---------------------------------------------------------------------------------------------------
def validated(cfg, what, run_config=True):
    """Snakemake's validate (fills the schema's defaults), with an error of one line naming the field.

    Then what the schema cannot say: every number finite (YAML's .inf passes `minimum`), and, for a
    resolved config (`run_config`), every check of `edqd run` (edqd.config.RunConfig: ranges that
    involve two fields, robots that fit the arena), so a bad value stops the workflow before any job.
    """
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
    for field, value in _numbers(cfg):
        if not math.isfinite(value):
            raise WorkflowError(
                f"invalid config ({what}): {field}: got {value}, allowed: a finite number"
            )
    if run_config:
        try:
            RunConfig.from_dict(cfg)
        except ValueError as e:
            raise WorkflowError(f"invalid config ({what}): {e}") from None
    return cfg


def _numbers(value, field=""):
    """(dotted field, value) of every float in a config, nested in mappings and lists."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _numbers(v, f"{field}.{k}" if field else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _numbers(v, f"{field}.{i}")
    elif isinstance(value, float):
        yield field, value


validated(config, "config.yaml and --config", run_config=False)
# config.yaml with --config and --configfile, before any preset (the ablation's readings start here)
_given = copy.deepcopy(config)
_overrides = workflow.config_settings.overwrite_config or {}
_resolved = deep_merge(apply_preset(config, config["preset"]), _overrides)
validated(_resolved, f"with preset {config['preset']!r}")
_resolved.pop("presets", None)
# the main workflow does not read the ablation's section (so results/config.yaml is as before)
_resolved.pop("ablation", None)
if _resolved["analysis"]["drawn_seed"] >= _resolved["seeds"]:
    raise WorkflowError(
        f"invalid config: analysis.drawn_seed: got {_resolved['analysis']['drawn_seed']}, "
        f"allowed: an integer below seeds ({_resolved['seeds']})"
    )
config.clear()
config.update(_resolved)

TREATMENTS = list(config["treatments"])


# ---------------------------------------------------------------------------------------------------
# the fidelity ablation (docs/fidelity.md §3): the preset `ablation.preset` under two readings of the
# quirks, "authors" (the configured sim and evo) and "paper" (`ablation.paper_reading` in their place)
# ---------------------------------------------------------------------------------------------------
ABLATION = _given["ablation"]
READINGS = ["authors", "paper"]


def ablation_reading_config(reading):
    """The resolved config of one reading, resolved as the main workflow's with the ablation's preset.

    The paper's reading is config.yaml with the switches of `ablation.paper_reading` in place of the
    authors' values; the preset and --config then apply to both readings alike (so the smoke preset's
    dist_norm_radius for its small arena wins over the paper's 478 px).
    """
    preset = ABLATION["preset"]
    cfg = (
        _given
        if reading == "authors"
        else deep_merge(_given, ABLATION["paper_reading"])
    )
    try:
        cfg = apply_preset(cfg, preset)
    except ConfigFileError as e:
        raise WorkflowError(f"invalid config: ablation.{e}") from None
    cfg = deep_merge(
        cfg, {k: v for k, v in _overrides.items() if k not in ("preset", "ablation")}
    )
    cfg["preset"] = preset
    validated(cfg, f"ablation, the {reading} reading with preset {preset!r}")
    cfg.pop("presets", None)
    cfg.pop("ablation", None)
    return cfg


# Every results path of the chain simulate -> optimum -> metrics -> stats reads results/{arm}...: the
# wildcard `arm` is empty for the main workflow (results/runs/..., logs/simulate/..., as always) and
# ablation/{reading}/ for a reading of the ablation; ARMS holds the config each arm runs.
ARMS = {
    "": config,
    **{f"ablation/{r}/": ablation_reading_config(r) for r in READINGS},
}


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
# params: the config each step reads, and a hash of the sources it runs (an edit reruns it)
# ---------------------------------------------------------------------------------------------------
ANALYSIS_COMMON = ["analysis/__init__.py", "analysis/_names.py", "cli.py", "_io.py"]
# What each step runs, under src/edqd (a folder: every .py file in it).
STAGE_SOURCES = {
    "simulate": ["sim", "evo", "run.py", "record.py", "_rng.py", "config.py", "_io.py"],
    "optimum": [
        "analysis/_metrics.py",
        "analysis/_aggregate.py",
        "record.py",
        *ANALYSIS_COMMON,
    ],
    "metrics": [
        "analysis/_metrics.py",
        "analysis/_aggregate.py",
        "record.py",
        *ANALYSIS_COMMON,
    ],
    "stats": ["analysis/_stats.py", "analysis/_aggregate.py", *ANALYSIS_COMMON],
    "tables": [
        "analysis/_tables.py",
        "analysis/_paper.py",
        "viz/__init__.py",
        "viz/pages.py",
        *ANALYSIS_COMMON,
    ],
    "figures": [
        "analysis/_figures.py",
        "record.py",
        "viz/__init__.py",
        "viz/figure.py",
        *ANALYSIS_COMMON,
    ],
    "report": ["cli.py", "_io.py", "viz/__init__.py", "viz/pages.py"],
    "robustness": [
        "robustness.py",
        "sim",
        "evo",
        "run.py",
        "record.py",
        "_rng.py",
        "config.py",
        "_io.py",
    ],
    "robustness_analysis": [
        "analysis/_robustness_results.py",
        "analysis/_stats.py",
        "analysis/_aggregate.py",
        "analysis/_tables.py",
        "record.py",
        "viz/__init__.py",
        "viz/pages.py",
        *ANALYSIS_COMMON,
    ],
    "robustness_figures": [
        "analysis/_robustness_results.py",
        "analysis/_figures.py",
        "viz/__init__.py",
        "viz/figure.py",
        *ANALYSIS_COMMON,
    ],
    "animate": [
        "viz",
        "sim",
        "evo",
        "run.py",
        "record.py",
        "_rng.py",
        "config.py",
        "_io.py",
    ],
    "ablation": [
        "analysis/_ablation.py",
        "analysis/_tables.py",
        "analysis/_paper.py",
        "viz/__init__.py",
        "viz/pages.py",
        *ANALYSIS_COMMON,
    ],
}


def source_hash(stage):
    """SHA-256 (16 hex digits) of the .py files that `stage` runs, by path and content.

    Snakemake does not rerun a job when a package its command imports changes; this param does. A touch
    or a checkout changes nothing; an edit of one of these files reruns the stage (and what follows).
    """
    h = hashlib.sha256()
    for part in STAGE_SOURCES[stage]:
        root = SRC / part
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for f in files:
            if "__pycache__" in f.parts:
                continue
            h.update(f.relative_to(SRC).as_posix().encode() + b"\0")
            h.update(f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


SETTINGS = Path("results/settings")


def _settings(name, d, sort_keys=True):
    """Write the settings `d` of one step to results/settings/NAME-HASH.json and return that path.

    A job reads its settings from this small file (`--config-json @FILE`) instead of a command line of a kilobyte
    of JSON. The name carries a hash of the content, so the path changes exactly when the settings do: it is the
    job's `params` entry, and Snakemake's params trigger reruns the job then, and only then.
    """
    text = json.dumps(d, sort_keys=sort_keys, separators=(",", ":"))
    path = SETTINGS / f"{name}-{hashlib.sha256(text.encode()).hexdigest()[:16]}.json"
    if not path.is_file() or path.read_text() != text:
        SETTINGS.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return str(path)


def run_dir(wildcards, output):
    """The directory of one run: `edqd run --out DIR` writes DIR/run.npz and DIR/history.csv."""
    return str(Path(output.run).parent)


def arm_config(wildcards):
    """The config of the job's arm: the main workflow's, or one reading's of the ablation."""
    return ARMS[wildcards.arm]


def run_settings(wildcards):
    """The config one run reads: sim, evo and run (edqd.config.RunConfig) of its arm."""
    return _run_config(arm_config(wildcards))


def main_run_settings(wildcards=None):
    """The run config of the main workflow (the robustness experiment and animations continue its runs)."""
    return _run_config(config)


def _run_config(cfg):
    return _settings("run", {k: cfg[k] for k in ("sim", "evo", "run")})


def robustness_analysis_settings(wildcards=None):
    """What the robustness analysis reads: the analysis settings, its own, and for the summary the design."""
    r = config["robustness"]
    return _settings(
        "robustness_analysis",
        {
            "treatments": TREATMENTS,
            "alpha": lookup(dpath="analysis/alpha", within=config),
            "recovery_fraction": r["recovery_fraction"],
            "baseline_window": r["baseline_window"],
            "plot_before": r["plot_before"],
            "move_to_other": r["move_to_other"],
            "generations": config["run"]["generations"],
            "seeds": config["seeds"],
        },
    )


def stats_settings(wildcards):
    """What `edqd stats` reads: the treatments (table order) and the significance level."""
    cfg = arm_config(wildcards)
    return _settings(
        "stats",
        {
            "treatments": list(cfg["treatments"]),
            "alpha": lookup(dpath="analysis/alpha", within=cfg),
        },
    )


def tables_settings(wildcards=None):
    """What `edqd tables` reads: also the seed of the run drawn in Table 3's "Count"."""
    return _settings(
        "tables",
        {
            "treatments": TREATMENTS,
            "alpha": lookup(dpath="analysis/alpha", within=config),
            "drawn_seed": lookup(dpath="analysis/drawn_seed", within=config),
        },
    )


def figures_settings(wildcards=None):
    """What `edqd figures` reads: the drawn run, the smoothing and the resolution (the bins are the runs')."""
    return _settings(
        "figures",
        {
            "treatments": TREATMENTS,
            "drawn_seed": lookup(dpath="analysis/drawn_seed", within=config),
            "smoothing_span": lookup(dpath="analysis/smoothing_span", within=config),
            "dpi": lookup(dpath="analysis/dpi", within=config),
        },
    )


def full_config_settings(wildcards=None):
    """The whole resolved config, in config.yaml's order (for the report)."""
    return _settings("config", config, sort_keys=False)


def ablation_settings(wildcards=None):
    """What `edqd ablation-compare` reads: the analysis settings and, for the captions, what the readings ran."""
    cfg = ARMS["ablation/paper/"]
    return _settings(
        "ablation",
        {
            "treatments": list(cfg["treatments"]),
            "alpha": lookup(dpath="analysis/alpha", within=cfg),
            "preset": ABLATION["preset"],
            "seeds": cfg["seeds"],
            "generations": cfg["run"]["generations"],
            "paper_reading": _switch_values(ARMS["ablation/paper/"]),
            "authors_reading": _switch_values(ARMS["ablation/authors/"]),
        },
    )


def _switch_values(cfg):
    """The values that `cfg` runs (defaults included) of the switches the paper's reading sets."""
    resolved = RunConfig.from_dict(cfg).to_dict()
    return {
        section: {k: resolved[section][k] for k in switches}
        for section, switches in ABLATION["paper_reading"].items()
    }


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


FIGURES = [
    "n_occ_violin",
    "expressed_map_occupancy",
    "n_occ_generations",
    "expressed_map_fitness",
    "precision_localmap_violin",
    "swarm_map_fitness",
    "precision_swarm_map_violin",
]
TABLES = ["uniqB", "numBehaviours", "precisionLM", "swarmP"]
PAIRWISE_STATS = ["n_occ", "localmap_precision", "swarm_map_precision"]
STATS = [*PAIRWISE_STATS, "omnibus"]


ROBUSTNESS_METRICS = [
    "fitness_after_change",
    "recovery_generations",
    "fitness_auc",
    "library_best_fitness",
]
ROBUSTNESS_FIGURES = [
    "fitness_around_change",
    "recovery_survival",
    "library_best_violin",
]


def robustness_files(name):
    """The file `name` of every robustness job: per change, treatment and seed, in config order."""
    return expand(
        f"results/robustness/{{change}}/{{treatment}}/{{seed}}/{name}",
        change=config["robustness"]["vanish"],
        treatment=TREATMENTS,
        seed=range(config["seeds"]),
    )


def robustness_figures_settings(wildcards=None):
    """What the robustness figures read: the treatments (order, colours) and the resolution."""
    return _settings(
        "robustness_figures",
        {
            "treatments": TREATMENTS,
            "dpi": lookup(dpath="analysis/dpi", within=config),
        },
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
            table=[*TABLES, "paper_comparison"],
            ext=["csv", "tex", "html"],
        ),
        "results/tables/pairwise_tests.html",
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


def get_ablation_output():
    return expand("results/ablation/comparison.{ext}", ext=["csv", "tex", "html"])
