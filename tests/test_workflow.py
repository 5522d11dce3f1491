"""edqd.workflow: the workflow's config resolved once (preset, --config, checks, the ablation's readings), each
step's settings, and the output names; with Snakemake's own schema validation, as the Snakefile runs it."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import yaml

from edqd import workflow as wf

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())


def _validate(cfg: dict, what: str) -> dict:
    from snakemake.utils import validate

    validate(cfg, str(ROOT / "workflow/schemas/config.schema.yaml"))
    return cfg


def _config(**top) -> dict:
    return {**yaml.safe_load((ROOT / "config.yaml").read_text()), **top}


def test_the_preset_then_the_command_line_win_and_the_workflow_sections_go():
    r = wf.resolve(_config(preset="smoke", seeds=3), {"preset": "smoke", "seeds": 3}, _validate)
    assert r.config["seeds"] == 3  # --config beats the preset's 2
    assert r.config["sim"]["n_robots"] == 20  # the preset's
    assert "presets" not in r.config
    assert "ablation" not in r.config
    assert r.config["analysis"]["dpi"] == 200  # config.yaml's, and the schema's defaults filled in
    assert r.config["run"]["log_every"] == 2
    assert set(r.arms) == {"", "ablation/authors/", "ablation/paper/"}
    assert r.arms[""] is r.config
    # the readings run the ablation's preset (quick), with --config on top, and the paper's switches in one
    assert r.arms["ablation/authors/"]["run"]["generations"] == 400
    assert r.arms["ablation/authors/"]["seeds"] == 3
    assert r.arms["ablation/paper/"]["evo"]["bin_scale"] == 15.0
    assert r.arms["ablation/authors/"]["evo"]["bin_scale"] == 14.5


def test_the_config_given_is_left_as_snakemake_gave_it_but_completed():
    given = _config(preset="smoke")
    before = copy.deepcopy(given)
    r = wf.resolve(given, {"preset": "smoke"}, _validate)
    assert given["presets"] == before["presets"]
    assert r.given["ablation"]["preset"] == "quick"


@pytest.mark.parametrize(("change", "message"), [
    ({"seeds": 2, "analysis": {"drawn_seed": 2}}, "analysis.drawn_seed: got 2, allowed: an integer below seeds (2)"),
    ({"analysis": {"smoothing_span": float("nan")}}, "analysis.smoothing_span: got nan, allowed: a finite number"),
    ({"sim": {"n_robots": 5000}}, "invalid config (with preset 'smoke'): "),
])
def test_bad_values_are_refused_in_one_line_naming_the_field(change, message):
    from edqd.config import deep_merge

    cfg = deep_merge(_config(preset="smoke"), change)
    with pytest.raises(wf.WorkflowConfigError, match=r"^invalid config") as e:
        wf.resolve(cfg, {"preset": "smoke", **change}, _validate)
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_an_unknown_ablation_preset_names_the_section():
    cfg = _config()
    cfg["ablation"]["preset"] = "fast"
    with pytest.raises(wf.WorkflowConfigError, match=r"^invalid config: ablation\.preset: got 'fast'"):
        wf.resolve(cfg, {}, _validate)


def test_each_step_reads_only_its_settings():
    r = wf.resolve(_config(preset="smoke"), {"preset": "smoke"}, _validate)
    c = r.config
    assert set(wf.run_settings(c)) == {"sim", "evo", "run"}
    assert wf.stats_settings(c) == {"treatments": c["treatments"], "alpha": 0.05}
    assert wf.tables_settings(c) == {"treatments": c["treatments"], "alpha": 0.05, "drawn_seed": 0}
    assert wf.figures_settings(c) == {"treatments": c["treatments"], "drawn_seed": 0, "smoothing_span": 0.05,
                                      "dpi": 200}  # the map geometry: the runs'

    b = r.battery
    assert wf.battery_figures_settings(c) == {"treatments": c["treatments"], "dpi": 200}
    assert wf.battery_analysis_settings(c, b)["generations"] == 8
    assert wf.battery_analysis_settings(c, b)["changes"] == wf.battery_changes(b)
    assert wf.battery_analysis_settings(c, b, ["vanish-red"])["changes"] == ["vanish-red"]
    a = wf.ablation_settings(r)
    assert a["paper_reading"]["evo"]["bin_scale"] == 15.0
    assert a["authors_reading"]["evo"]["bin_scale"] == 14.5
    assert set(a["paper_reading"]) == {"sim", "evo"}


def test_a_settings_file_is_named_by_its_content(tmp_path):
    p1 = wf.settings_file("stats", {"b": 1, "a": [1, 2]}, root=tmp_path)
    p2 = wf.settings_file("stats", {"a": [1, 2], "b": 1}, root=tmp_path)
    p3 = wf.settings_file("stats", {"a": [1, 2], "b": 2}, root=tmp_path)
    assert p1 == p2 != p3
    assert json.loads(Path(p1).read_text()) == {"a": [1, 2], "b": 1}
    assert Path(p1).read_text() == '{"a":[1,2],"b":1}'
    assert Path(wf.settings_file("config", {"b": 1, "a": 2}, sort_keys=False, root=tmp_path)).read_text() \
        == '{"b":1,"a":2}'
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary file left


def test_the_output_names_are_those_of_the_modules_that_write_them():
    assert wf.FIGURES == ["n_occ_violin", "expressed_map_occupancy", "n_occ_generations", "expressed_map_fitness",
                          "precision_localmap_violin", "swarm_map_fitness", "precision_swarm_map_violin"]
    assert wf.TABLES == ["uniqB", "numBehaviours", "precisionLM", "swarmP"]
    assert wf.COMPARISON_TABLES == ["paper_comparison", "paper_z"]
    assert wf.STATS == ["n_occ", "localmap_precision", "swarm_map_precision", "omnibus"]
    from edqd import battery

    assert wf.BATTERY_FILES == (battery.ADAPTATION_FILE, battery.LIBRARY_FILE, battery.DEPLOYED_FILE,
                                battery.EXPERIMENT_FILE)


def test_the_command_and_the_schema_agree_on_the_figures_resolution_and_the_bins_scale():
    from edqd.evo import EvoConfig
    from edqd.steps._analysis import DPI

    dpi = SCHEMA["properties"]["analysis"]["properties"]["dpi"]
    assert (dpi["minimum"], dpi["maximum"]) == DPI
    assert EvoConfig().bin_scale in SCHEMA["properties"]["evo"]["properties"]["bin_scale"]["enum"]


# --------------------------------------------------------------------------------------------- the battery
def test_the_battery_is_resolved_apart_with_its_preset_and_its_changes():
    r = wf.resolve(_config(preset="smoke"), {"preset": "smoke"}, _validate)
    assert "battery" not in r.config  # the default target's config record stays as it was
    assert r.battery["generations"] == 3  # the smoke preset's
    assert r.battery["scarcity_counts"] == [5, 5]
    assert wf.battery_changes(r.battery) == ["vanish-green", "vanish-red", "vanish_replace-green",
                                             "vanish_replace-red", "poison-green", "poison-red", "relocate",
                                             "scarcity", "neutral-green", "neutral-red", "relocate_distance"]
    assert wf.battery_job_settings(r.battery) == {"poison_value": -1.0, "relocate_min_radius": 0.7,
                                                  "scarcity_counts": [5, 5], "relocate_distance_value": 10.0,
                                                  "deploy_maps": "library"}
    a = wf.battery_analysis_settings(r.config, r.battery)
    assert a["changes"][-1] == "relocate_distance"
    assert (a["reference_window"], a["generations"], a["seeds"]) == (2, 8, 2)
    assert wf.resolve(_config(preset="quick"), {"preset": "quick"}, _validate).battery["generations"] == 20
    assert wf.BATTERY_TABLES == ["metrics", "curves", "references", "stats", "deploy", "cells"]


def test_the_default_target_has_the_battery_restricted_to_its_changes():
    """battery.default_target_changes: the default target's analysis from the same per-(run, change) files."""
    r = wf.resolve(_config(preset="smoke"), {"preset": "smoke"}, _validate)
    b = r.battery
    assert b["default_target_changes"] == ["vanish"]  # the schema's default
    assert wf.battery_changes(b, default_target=True) == ["vanish-green", "vanish-red"]
    assert wf.battery_scopes(b) == {wf.BATTERY_DIR: wf.battery_changes(b),
                                    wf.DEFAULT_TARGET_DIR: ["vanish-green", "vanish-red"]}
    assert wf.battery_scopes({**b, "default_target_changes": []}) == {wf.BATTERY_DIR: wf.battery_changes(b)}
    every = {**b, "default_target_changes": b["changes"]}  # the battery's all: one analysis for both targets
    assert wf.battery_scopes(every) == {wf.BATTERY_DIR: wf.battery_changes(b)}
    one = {**b, "colours": ["red"], "default_target_changes": ["vanish", "poison"]}
    assert wf.battery_changes(one, default_target=True) == ["vanish-red", "poison-red"]
    assert wf.BATTERY_FILES == ("adaptation.csv", "library.csv", "deployed.csv", "experiment.json")
    assert wf.battery_scope_names(wf.BATTERY_DIR) == ("", "Battery", "battery")
    assert wf.battery_scope_names(wf.DEFAULT_TARGET_DIR) == ("_default_target", "Battery (default target)",
                                                             "battery_default_target")


@pytest.mark.parametrize(("where", "field"), [
    ("top", "robustness"), ("preset", "presets.smoke.robustness"), ("override", "robustness")])
def test_a_robustness_section_is_refused_in_one_line_naming_the_batterys_keys(where, field):
    cfg, overrides = _config(preset="smoke"), {"preset": "smoke"}
    section = {"enabled": True, "generations": 200}
    if where == "top":
        cfg["robustness"] = section
    elif where == "preset":
        cfg["presets"]["smoke"]["robustness"] = section
    else:
        overrides["robustness"] = section
    with pytest.raises(wf.WorkflowConfigError) as e:
        wf.resolve(cfg, overrides, _validate)
    msg = str(e.value)
    assert f": {field}: the robustness experiment is now the battery's `vanish` change" in msg
    for key in ("battery.default_target_changes", "battery.generations", "battery.colours"):
        assert key in msg
    assert "\n" not in msg


@pytest.mark.parametrize(("battery", "message"), [
    ({"scarcity_counts": [30, 30]}, "invalid config (with preset 'smoke'): battery.scarcity_counts: got [30, 30], "
                                    "allowed: at most sim.token_counts ([15, 15]) per colour"),
    ({"relocate_min_radius": 0.99}, "invalid config (with preset 'smoke'): battery.relocate_min_radius: got 0.99, "
                                    "allowed: a fraction in [0, 1) whose ring leaves room"),
])
def test_what_the_schema_cannot_say_of_the_battery_is_refused_naming_the_field(battery, message):
    """(The schema's own refusals, one line naming the field: tests/workflow/test_workflow.py.)"""
    from edqd.config import deep_merge

    cfg = deep_merge(_config(preset="smoke"), {"presets": {"smoke": {"battery": battery}}})
    with pytest.raises(wf.WorkflowConfigError) as e:
        wf.resolve(cfg, {"preset": "smoke"}, _validate)
    assert message in str(e.value)
    assert "\n" not in str(e.value)
