"""The workflow's configuration, resolved once, and what each of its steps reads and writes.

The Snakefile (workflow/rules/common.smk) hands over config.yaml with --config and --configfile applied; this
module merges the preset in (then --config again: it wins), runs every check (the schema through the
``validate`` the Snakefile passes, finite numbers, the checks of ``edqd run``, the fields that depend on each
other), resolves the two readings of the fidelity ablation, and slices the settings of each step, which a job
reads from a small JSON file named by a hash of its content (so Snakemake's params trigger reruns exactly the
jobs whose settings change). The file names of the analysis' outputs come from the modules that write them.
Kept free of Snakemake, so that it is tested as a plain module.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from edqd._validate import short
from edqd.analysis._aggregate import PAIRWISE
from edqd.analysis._figures import FIGURES as _FIGURES
from edqd.analysis._tables import TABLES as _TABLES
from edqd.battery import ADAPTATION_FILE as _ADAPTATION_FILE
from edqd.battery import DEPLOYED_FILE as _DEPLOYED_FILE
from edqd.battery import EXPERIMENT_FILE as _EXPERIMENT_FILE
from edqd.battery import LIBRARY_FILE as _LIBRARY_FILE
from edqd.changes import battery_changes as _battery_changes
from edqd.config import ConfigFileError, RunConfig, apply_preset, deep_merge

# ---------------------------------------------------------------------------------------------------------------
# the file names of the steps' outputs, from the modules that write them
# ---------------------------------------------------------------------------------------------------------------
FIGURES: list[str] = list(_FIGURES)
"""The paper's figures (edqd.analysis._figures), each as .png and .pdf."""
COMPARISON_TABLES: list[str] = [t for t in _TABLES if t.startswith("paper_")]
"""The comparisons with the paper's numbers (edqd.analysis._tables; the rule paper_comparison), .csv, .tex, .html."""
TABLES: list[str] = [t for t in _TABLES if t not in (*COMPARISON_TABLES, "pairwise_tests")]
"""The paper's Tables 2-5 (edqd.analysis._tables), each as .csv, .tex and .html."""
PAIRWISE_STATS: list[str] = list(PAIRWISE)
"""The metrics with a pairwise test chain (edqd.analysis._aggregate), one CSV of `edqd stats` each."""
STATS: list[str] = [*PAIRWISE_STATS, "omnibus"]
BATTERY_TABLES: list[str] = ["metrics", "curves", "references", "stats", "deploy", "cells"]
"""The battery's CSV tables (`edqd battery-analyse`); its pages are summary.html and tests.html, its figures one
per change (``battery_changes``)."""
BATTERY_FILES: tuple[str, ...] = (_ADAPTATION_FILE, _LIBRARY_FILE, _DEPLOYED_FILE, _EXPERIMENT_FILE)
"""What one battery job writes per (run, change) (edqd.battery); deployed.csv only with ``battery.deploy``."""
BATTERY_DIR = "results/battery"
"""The target `battery`'s directory: a directory per (change, treatment, seed), then its analysis and figures."""
DEFAULT_TARGET_DIR = "results/battery/default_target"
"""The analysis of the default target's changes (``battery.default_target_changes``), when they are not the
battery's all: from the same per-(run, change) files, so `snakemake battery` afterwards only adds the others."""

READINGS: tuple[str, ...] = ("authors", "paper")
"""The fidelity ablation's readings of the quirks: the authors' code (sim and evo as configured), the paper's text."""
SETTINGS_DIR = Path("results/settings")


WorkflowConfigError = ConfigFileError
"""A config value the workflow refuses (edqd._validate's ConfigError); the message is one line naming the field."""


Validate = Callable[[dict[str, Any], str], dict[str, Any]]
"""The schema check: ``validate(cfg, what)`` fills the schema's defaults into ``cfg`` (in place) or raises."""


# ---------------------------------------------------------------------------------------------------------------
# resolving: config.yaml, the preset, then --configfile and --config (they win), every check once
# ---------------------------------------------------------------------------------------------------------------
def _numbers(value: Any, field: str = "") -> Iterator[tuple[str, float]]:
    """(dotted field, value) of every float in a config, nested in mappings and lists."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _numbers(v, f"{field}.{k}" if field else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _numbers(v, f"{field}.{i}")
    elif isinstance(value, float):
        yield field, value


def checked(cfg: dict[str, Any], what: str, validate: Validate, run_config: bool = True) -> dict[str, Any]:
    """``cfg`` through the schema (its defaults filled in), then what the schema cannot say.

    Every number finite (YAML's .inf passes `minimum`), and for a resolved config (``run_config``) every check of
    `edqd run` (RunConfig: ranges that involve two fields, robots that fit the arena), so a bad value stops the
    workflow before any job.
    """
    validate(cfg, what)
    for field, value in _numbers(cfg):
        if not math.isfinite(value):
            raise WorkflowConfigError(f"invalid config ({what}): {field}: got {value}, allowed: a finite number")
    if run_config:
        try:
            RunConfig.from_dict(cfg)
        except ValueError as e:
            raise WorkflowConfigError(f"invalid config ({what}): {e}") from None
    return cfg


@dataclass(frozen=True)
class Resolved:
    """The workflow's config, resolved: the main workflow's and each arm's (``results/{arm}...``)."""

    config: dict[str, Any]
    """The main workflow's: config.yaml, --config and the preset, the schema's defaults filled in."""
    given: dict[str, Any]
    """config.yaml with --config and --configfile, before any preset (the ablation's readings start here)."""
    arms: dict[str, dict[str, Any]]
    """The config each arm runs: "" the main workflow, "ablation/{reading}/" a reading of the ablation."""
    battery: dict[str, Any]
    """The battery's section, with the preset (target `battery`; kept out of ``config``, so that the default
    target's config record is as before)."""
    notes: tuple[str, ...] = ()
    """What the workflow announces before it plans: the preset's values that a ``--configfile`` overrides."""

    @property
    def ablation(self) -> dict[str, Any]:
        """The ablation's section as given (its own presets, resolved by analysis._ablation)."""
        return self.given["ablation"]

    @property
    def treatments(self) -> list[str]:
        """The treatments to run, in the config's order."""
        return list(self.config["treatments"])


def _leaves(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """The values of a nested mapping by dotted key (a list is one value)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_leaves(v, key + "."))
        else:
            out[key] = v
    return out


def preset_overrides(config: Mapping[str, Any], configfiles: Mapping[str, Mapping[str, Any]],
                     base: Mapping[str, Any] | None = None) -> list[str]:
    """What the ``--configfile`` files change of the preset's values, one line per file (empty: nothing).

    The order (README, "The workflow"): config.yaml, then the preset, then each ``--configfile``, then
    ``--config``; a config file's key wins over the preset. A key of the preset that a file sets to another value
    is announced. A file that sets every value the preset changes of ``base`` (the workflow's config.yaml) back
    to base's value, undoing the preset (e.g. a copy of config.yaml, which would silently swap the smoke preset
    for the full paper), is refused (WorkflowConfigError).
    """
    preset = config.get("preset")
    presets = config.get("presets") or {}
    if preset in (None, "", "paper") or not isinstance(presets.get(preset), Mapping):
        return []
    ours = _leaves(presets[preset])
    base_leaves = _leaves({k: v for k, v in (base or {}).items() if k not in ("preset", "presets")})
    effect = {k for k, v in ours.items() if k in base_leaves and base_leaves[k] != v}  # what it changes of base
    notes = []
    for path, content in configfiles.items():
        theirs = _leaves({k: v for k, v in content.items() if k not in ("preset", "presets")})
        changed = {k: (ours[k], theirs[k]) for k in ours if k in theirs and theirs[k] != ours[k]}
        if not changed:
            continue
        listed = ", ".join(f"{k} {short(a, 30)} -> {short(b, 30)}" for k, (a, b) in list(changed.items())[:6])
        more = f" and {len(changed) - 6} more" if len(changed) > 6 else ""
        if effect and all(k in theirs and theirs[k] == base_leaves[k] for k in effect):
            raise WorkflowConfigError(
                f"invalid config: --configfile {path} sets every value that preset {preset!r} changes back to "
                f"config.yaml's ({listed}{more}), undoing the preset: drop those keys from the file, or leave "
                f"out preset={preset}")
        notes.append(f"--configfile {path} overrides {len(changed)} of preset {preset!r}'s {len(ours)} values "
                     f"({listed}{more}): a config file's keys win over the preset")
    return notes


def resolve(config: dict[str, Any], overrides: Mapping[str, Any], validate: Validate,
            configfiles: Mapping[str, Mapping[str, Any]] | None = None,
            base: Mapping[str, Any] | None = None) -> Resolved:
    """The workflow's config from Snakemake's (config.yaml with --config) and the --config values alone.

    ``config`` is checked and completed in place (the schema's defaults), as Snakemake's validate does.
    ``configfiles``: the content of each ``--configfile`` by its path, to announce (``Resolved.notes``) or refuse
    what they change of the preset (``preset_overrides``, against ``base``, the workflow's own config.yaml).
    """
    check_removed(config, "config.yaml and --config")
    check_removed(overrides or {}, "--config")
    checked(config, "config.yaml and --config", validate, run_config=False)
    notes = tuple(preset_overrides(config, configfiles or {}, base))
    given = copy.deepcopy(config)
    overrides = dict(overrides or {})
    resolved = deep_merge(apply_preset(config, config["preset"]), overrides)
    checked(resolved, f"with preset {config['preset']!r}", validate)
    resolved.pop("presets", None)
    resolved.pop("ablation", None)  # the main workflow does not read it (so results/config.yaml is as before)
    check_battery(resolved, f"with preset {config['preset']!r}")
    battery = resolved.pop("battery")
    if resolved["analysis"]["drawn_seed"] >= resolved["seeds"]:
        raise WorkflowConfigError(f"invalid config: analysis.drawn_seed: got {resolved['analysis']['drawn_seed']}, "
                                  f"allowed: an integer below seeds ({resolved['seeds']})")
    arms = {"": resolved, **{f"ablation/{r}/": _reading(given, overrides, r, validate) for r in READINGS}}
    return Resolved(config=resolved, given=given, arms=arms, battery=battery, notes=notes)


def _reading(given: dict[str, Any], overrides: Mapping[str, Any], reading: str, validate: Validate) -> dict[str, Any]:
    """The config of one reading of the ablation, resolved as the main workflow's but with the ablation's preset.

    The paper's reading is config.yaml with the switches of `ablation.paper_reading` in place of the authors'
    values; the preset and --config then apply to both readings alike (so the smoke preset's dist_norm_radius for
    its small arena wins over the paper's 478 px).
    """
    ablation = given["ablation"]
    preset = ablation["preset"]
    cfg = given if reading == "authors" else deep_merge(given, ablation["paper_reading"])
    try:
        cfg = apply_preset(cfg, preset)
    except ConfigFileError as e:
        raise WorkflowConfigError(f"invalid config: ablation.{e}") from None
    cfg = deep_merge(cfg, {k: v for k, v in overrides.items() if k not in ("preset", "ablation")})
    cfg["preset"] = preset
    checked(cfg, f"ablation, the {reading} reading with preset {preset!r}", validate)
    cfg.pop("presets", None)
    cfg.pop("ablation", None)
    cfg.pop("battery", None)
    return cfg


# ---------------------------------------------------------------------------------------------------------------
# what each step reads (its --config-json); each is one small JSON file
# ---------------------------------------------------------------------------------------------------------------
def run_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """What one run reads: sim, evo and run (edqd.config.RunConfig)."""
    return {k: cfg[k] for k in ("sim", "evo", "run")}


def stats_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """What `edqd stats` reads: the treatments (table order) and the significance level."""
    return {"treatments": list(cfg["treatments"]), "alpha": cfg["analysis"]["alpha"]}


def tables_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """What `edqd tables` reads: also the seed of the run drawn in Table 3's "Count"."""
    return {"treatments": list(cfg["treatments"]), "alpha": cfg["analysis"]["alpha"],
            "drawn_seed": cfg["analysis"]["drawn_seed"]}


def figures_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """What `edqd figures` reads: the drawn run, the smoothing and the resolution.

    The map geometry (bins and their scale) is not among them: the figures read it from the runs they draw.
    """
    a = cfg["analysis"]
    return {"treatments": list(cfg["treatments"]), "drawn_seed": a["drawn_seed"],
            "smoothing_span": a["smoothing_span"], "dpi": a["dpi"]}


def battery_changes(battery: dict[str, Any], default_target: bool = False) -> list[str]:
    """The names of the battery's changes (edqd.changes), in order: a wildcard value and a figure each.

    ``default_target``: those of ``battery.default_target_changes`` instead (the same colours and parameters),
    the changed-world part of the target `all`.
    """
    if default_target:
        battery = {**battery, "changes": battery["default_target_changes"]}
        if not battery["changes"]:
            return []
    return [c.name for c in _battery_changes(battery)]


def battery_scopes(battery: dict[str, Any]) -> dict[str, list[str]]:
    """Each analysis of the battery: its directory -> its changes (target `battery`, then the default target's).

    The default target's is its own directory (DEFAULT_TARGET_DIR) unless its changes are the battery's all
    (then both targets share one analysis) or none (no changed world in `all`).
    """
    every, default = battery_changes(battery), battery_changes(battery, default_target=True)
    scopes = {BATTERY_DIR: every}
    if default and default != every:
        scopes[DEFAULT_TARGET_DIR] = default
    return scopes


def battery_scope_names(scope: str) -> tuple[str, str, str]:
    """(rule suffix, report category, log and benchmark stem) of one analysis of the battery (``battery_scopes``).

    The target `battery`'s keeps its names (battery_analyse, category Battery, logs/battery_analyse.log); the
    default target's adds ``_default_target``.
    """
    if scope == BATTERY_DIR:
        return "", "Battery", "battery"
    tail = scope.removeprefix(BATTERY_DIR).strip("/").replace("/", "_")
    return f"_{tail}", "Battery (default target)", f"battery_{tail}"


REMOVED_SECTIONS: dict[str, str] = {
    "robustness": "the robustness experiment is now the battery's `vanish` change: remove the section and use "
                  "battery.default_target_changes ([vanish] puts it in the default target, [] for enabled: false), "
                  "battery.colours (for vanish), battery.changes [vanish_replace] (for move_to_other), "
                  "battery.generations, battery.recovery_fraction, battery.baseline_window, battery.plot_before",
}
"""Sections a config may no longer hold, and what to use instead (refused before the schema, in one line)."""


def check_removed(cfg: Mapping[str, Any], what: str = "config") -> None:
    """Refuse a removed section (REMOVED_SECTIONS) at the top level or in a preset, naming what replaces it."""
    presets = cfg.get("presets") if isinstance(cfg.get("presets"), Mapping) else {}
    places = [("", cfg), *((f"presets.{n}.", p) for n, p in presets.items() if isinstance(p, Mapping))]
    for prefix, section in places:
        for name, instead in REMOVED_SECTIONS.items():
            if name in section:
                raise WorkflowConfigError(f"invalid config ({what}): {prefix}{name}: {instead}")


def check_battery(cfg: dict[str, Any], what: str = "config") -> None:
    """What the schema cannot say of the battery, checked so that a bad value stops the workflow before any job.

    Scarcity keeps at most the tokens there are, and the ring of relocate leaves room for a token (the checks
    of sim).
    """
    b = cfg["battery"]
    try:
        changes = _battery_changes(b)
        sim = RunConfig.from_dict(cfg).sim
        for c in changes:
            c.check(sim.token_counts)
            if c.kind == "relocate":
                RunConfig.from_dict({**cfg, "sim": {**cfg["sim"], "token_min_radius": c.min_radius}})
    except ValueError as e:
        msg = str(e).replace("sim.token_min_radius", "battery.relocate_min_radius")
        raise WorkflowConfigError(f"invalid config ({what}): {msg}") from None


def battery_job_settings(b: dict[str, Any]) -> dict[str, Any]:
    """What `edqd battery` reads besides the run config: the changes' parameters and the maps at deployment."""
    return {k: b[k] for k in ("poison_value", "relocate_min_radius", "scarcity_counts", "relocate_distance_value",
                              "deploy_maps")}


def battery_analysis_settings(cfg: dict[str, Any], b: dict[str, Any],
                              changes: list[str] | None = None) -> dict[str, Any]:
    """What the battery's analysis reads: the analysis settings, its own, and for the summary the design.

    ``changes``: the analysis' changes (``battery_scopes``), the battery's all by default.
    """
    return {"treatments": list(cfg["treatments"]), "alpha": cfg["analysis"]["alpha"],
            "recovery_fraction": b["recovery_fraction"], "reference_window": b["reference_window"],
            "baseline_window": b["baseline_window"], "plot_before": b["plot_before"],
            "changes": battery_changes(b) if changes is None else list(changes),
            "generations": cfg["run"]["generations"], "seeds": cfg["seeds"]}


def battery_figures_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """What the battery's figures read: the treatments (order, colours) and the resolution."""
    return {"treatments": list(cfg["treatments"]), "dpi": cfg["analysis"]["dpi"]}


def ablation_settings(resolved: Resolved) -> dict[str, Any]:
    """What `edqd ablation-compare` reads: the analysis settings and, for the captions, what the readings ran."""
    cfg = resolved.arms["ablation/paper/"]
    return {"treatments": list(cfg["treatments"]), "alpha": cfg["analysis"]["alpha"],
            "preset": resolved.ablation["preset"], "seeds": cfg["seeds"], "generations": cfg["run"]["generations"],
            "paper_reading": _switch_values(resolved, "paper"), "authors_reading": _switch_values(resolved, "authors")}


def _switch_values(resolved: Resolved, reading: str) -> dict[str, dict[str, Any]]:
    """The values that a reading runs (defaults included) of the switches the paper's reading sets."""
    values = RunConfig.from_dict(resolved.arms[f"ablation/{reading}/"]).to_dict()
    return {section: {k: values[section][k] for k in switches}
            for section, switches in resolved.ablation["paper_reading"].items()}


def settings_file(name: str, settings: Any, sort_keys: bool = True, root: Path | str = SETTINGS_DIR) -> str:
    """Write the settings of one step to ROOT/NAME-HASH.json (unless it is there) and return that path.

    A job reads its settings from this small file (`--config-json @FILE`) instead of a command line of a
    kilobyte of JSON. The name carries a hash of the content, so the path changes exactly when the settings do:
    as the job's params, it reruns the job then, and only then.
    """
    text = json.dumps(settings, sort_keys=sort_keys, separators=(",", ":"))
    path = Path(root) / f"{name}-{hashlib.sha256(text.encode()).hexdigest()[:16]}.json"
    if not path.is_file() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return str(path)
