"""edqd.config: RunConfig.from_dict names the field and the value of every error, load_config reads a file and its
preset, and the config's keys are the workflow schema's. Through the `edqd` command: test_cli.py, test_bad_inputs.py."""

from __future__ import annotations

import pytest
import yaml

from edqd.config import CONFIG_KEYS, PRESET_KEYS, ConfigFileError, RunConfig, load_config

from ._configs import CONFIG_YAML, ROOT, TINY, with_value

# --------------------------------------------------------------------------------------------------
# RunConfig.from_dict: every error names the field and the value
# --------------------------------------------------------------------------------------------------


BAD_VALUES = [
    (with_value("sim", "n_robots", 0), r"sim\.n_robots: got 0, allowed: an integer in \[1, 100000\]"),
    (with_value("sim", "n_robots", 2.5), r"sim\.n_robots: got 2\.5"),
    (with_value("sim", "token_counts", [1, 2, 3]), r"sim\.token_counts: got \(1, 2, 3\)"),
    (with_value("sim", "token_counts", [-1, 2]), r"sim\.token_counts: got \(-1, 2\)"),
    (with_value("sim", "radio_mode", "wifi"), r"sim\.radio_mode: got 'wifi'"),
    (with_value("sim", "arena_radius", 600.0), r"sim\.arena_radius: got 600\.0"),
    (with_value("sim", "max_rotation", 0), r"sim\.max_rotation: got 0"),
    (with_value("evo", "bin_scale", 13),
     r"evo\.bin_scale: got 13(\.0)?, allowed: n_bins - 0\.5 = 14\.5 \(authors\) or n_bins = 15"),
    (with_value("evo", "tie_break", "nearest"), r"evo\.tie_break: got 'nearest'"),
    (with_value("evo", "fps_all_zero", "random"), r"evo\.fps_all_zero: got 'random'"),
    (with_value("evo", "m3_mode", "global"), r"evo\.m3_mode: got 'global'"),
    (with_value("evo", "insert_fit_epsilon", -1.0), r"evo\.insert_fit_epsilon: got -1\.0"),
    (with_value("evo", "dist_norm_radius", 0.0), r"evo\.dist_norm_radius: got 0\.0"),
    (with_value("evo", "sigma_ref", 0.9), r"evo\.sigma_ref: got 0\.9"),
    (with_value("evo", "sigma_update_prob", 1.5), r"evo\.sigma_update_prob: got 1\.5"),
    (with_value("evo", "n_bins", 1), r"evo\.n_bins: got 1"),
    (with_value("run", "lifetime", 1), r"run\.lifetime: got 1, allowed: an integer in \[2, 1000000\]"),
    (with_value("run", "lifetime", 800.0), r"run\.lifetime: got 800\.0"),
    (with_value("run", "generations", 0), r"run\.generations: got 0"),
    (with_value("run", "generations", True), r"run\.generations: got True"),
    (with_value("run", "checkpoint_every", 0), r"run\.checkpoint_every: got 0"),
    (with_value("run", "log_every", -3), r"run\.log_every: got -3"),
    (with_value("sim", "wheels", 4), r"sim: unknown key\(s\) \['wheels'\]"),
    (with_value("evo", "mutation_rate", 0.5), r"evo: unknown key\(s\) \['mutation_rate'\]"),
    (with_value("run", "iterations", 10), r"run: unknown key\(s\) \['iterations'\]"),
    ({k: v for k, v in TINY.items() if k != "run"}, r"config: missing section 'run'"),
    ({k: v for k, v in TINY.items() if k != "sim"}, r"config: missing section 'sim'"),
    ({**TINY, "evo": [1, 2]}, r"config\.evo: must be a mapping, got \[1, 2\]"),
    ({**TINY, "run": {"lifetime": 20}}, r"run\.generations: missing"),
    ({**TINY, "run": {"generations": 20}}, r"run\.lifetime: missing"),
]


@pytest.mark.parametrize(("cfg", "match"), BAD_VALUES)
def test_bad_config_is_refused_naming_the_field_and_the_value(cfg, match):
    with pytest.raises(ValueError, match=match):
        RunConfig.from_dict(cfg)


def test_good_config_and_empty_sections_are_accepted():
    cfg = RunConfig.from_dict(TINY)
    assert cfg.sim.n_robots == 6
    assert cfg.sim.token_counts == (4, 4)
    assert cfg.lifetime == 20
    cfg = RunConfig.from_dict({"sim": None, "evo": {}, "run": {"lifetime": 800, "generations": 1000},
                               "treatments": ["EDQD-R"], "seeds": 30})
    assert cfg == RunConfig()


def test_presets_of_the_shipped_config_are_valid():
    assert RunConfig.from_dict(load_config(CONFIG_YAML)) == RunConfig()  # the paper preset = the defaults
    quick = RunConfig.from_dict(load_config(CONFIG_YAML, "quick"))
    assert quick.generations == 400
    assert quick.sim == RunConfig().sim
    smoke = RunConfig.from_dict(load_config(CONFIG_YAML, "smoke"))
    assert (smoke.sim.n_robots, smoke.generations, smoke.lifetime) == (20, 8, 200)
    assert smoke.evo.dist_norm_radius == 110.0
    assert smoke.evo.bin_scale == 14.5


def test_load_config_errors_name_the_file_or_the_preset(tmp_path):
    with pytest.raises(ConfigFileError, match=r"nowhere\.yaml not found"):
        load_config(tmp_path / "nowhere.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("sim: [unclosed\n")
    with pytest.raises(ConfigFileError, match=r"bad\.yaml line 2, column 1: not valid YAML"):
        load_config(bad)
    listy = tmp_path / "list.yaml"
    listy.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigFileError, match=r"list\.yaml must hold a mapping"):
        load_config(listy)
    with pytest.raises(ConfigFileError, match=r"preset: got 'fast', allowed: \['paper', 'quick', 'smoke'\]"):
        load_config(CONFIG_YAML, "fast")


# --------------------------------------------------------------------------------------------------
# wrongly typed values are refused with a message naming the field (once bugs, fixed)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("section", "key"), [("sim", "arena_radius"), ("evo", "dist_norm_radius"),
                                              ("evo", "sigma_ref")])
def test_string_for_a_number_is_refused_naming_the_field(section, key):
    with pytest.raises(ValueError, match=rf"{section}\.{key}: got 'big'"):
        RunConfig.from_dict(with_value(section, key, "big"))


@pytest.mark.parametrize("key", ["received_maps_live", "inactive_insert_into_localmap", "dist_norm_from_end_position"])
def test_string_for_a_boolean_switch_is_refused(key):
    with pytest.raises(ValueError, match=rf"evo\.{key}: got 'false'"):
        RunConfig.from_dict(with_value("evo", key, "false"))


def test_n_bins_inconsistent_with_bin_scale_is_refused_up_front(tmp_path):
    with pytest.raises(ValueError, match=r"evo\.(n_bins|bin_scale)"):
        RunConfig.from_dict(with_value("evo", "n_bins", 5))


def test_robot_init_area_of_wrong_length_is_refused():
    with pytest.raises(ValueError, match=r"sim\.robot_init_area"):
        RunConfig.from_dict(with_value("sim", "robot_init_area", [460, 460]))


# --------------------------------------------------------------------------------------------------
# unknown keys, as strict as the workflow's schema
# --------------------------------------------------------------------------------------------------


def test_config_keys_are_the_schemas():
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())["properties"]
    assert set(CONFIG_KEYS) == set(schema)
    for section, keys in CONFIG_KEYS.items():
        if keys is not None:
            assert set(keys) == set(schema[section]["properties"]), section
    assert set(PRESET_KEYS) == set(schema["presets"]["additionalProperties"]["propertyNames"]["enum"])
