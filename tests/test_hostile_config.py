"""Hostile and huge config values (issue 37, items 3 and 4): strict YAML, bounds before work, short messages.

A config file may come from anyone: an alias bomb, a key given twice, a file that never ends, a value of 1e300 or
a list of a million numbers must each be refused at once, naming the file or field, with a message of one
short line; and a ``--configfile`` must not silently undo the preset named on the command line.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from edqd import config as config_module
from edqd import workflow as wf
from edqd._validate import SHORT, ConfigFileError, short
from edqd._yaml import MAX_CONFIG_BYTES, load_yaml, read_config_file
from edqd.config import RunConfig, deep_merge, load_config

from ._configs import CONFIG_YAML, TINY, with_value

BOMB = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\nc: [*b, *b, *b, *b, *b, *b]\n"


# ---------------------------------------------------------------------------------- strict YAML
def test_config_yaml_reads_as_plain_yaml_does():
    assert read_config_file(CONFIG_YAML) == yaml.safe_load(CONFIG_YAML.read_text())


@pytest.mark.parametrize(("text", "message"), [
    (BOMB, r"line 1, column 4: a YAML anchor \(&a\) is not allowed"),
    ("sim: {n_robots: 5}\nevo: *x\n", r"line 2, column 6: a YAML alias \(\*x\) is not allowed"),
    ("run:\n  generations: 8\n  generations: 3\n", r"line 3, column 3: key 'generations' given twice in one mapping "
                                                  r"\(first on line 2\)"),
    ("sim: [unclosed\n", r"line 2, column 1: not valid YAML"),
])
def test_aliases_duplicate_keys_and_bad_syntax_are_refused_naming_the_line(text, message):
    with pytest.raises(ConfigFileError, match=message):
        load_yaml(text, "my.yaml")


def test_the_same_key_in_two_mappings_is_fine():
    assert load_yaml("sim: {n_robots: 5}\nevo: {n_bins: 5}\nrun: {n_robots: 3}\n", "x") == {
        "sim": {"n_robots": 5}, "evo": {"n_bins": 5}, "run": {"n_robots": 3}}


def test_a_file_larger_than_a_config_is_read_no_further_than_the_limit(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * MAX_CONFIG_BYTES + "\n")
    with pytest.raises(ConfigFileError, match=r"big\.yaml is larger than 1024 KiB"):
        read_config_file(big)
    with pytest.raises(ConfigFileError, match=r"/dev/zero is larger than"):
        read_config_file("/dev/zero")  # never ends: only the limit is read


def test_a_config_that_is_not_utf8_or_a_directory_names_the_file(tmp_path):
    bad = tmp_path / "latin.yaml"
    bad.write_bytes("sim: {group_names: [gr\xfcn, rot]}\n".encode("latin-1"))
    with pytest.raises(ConfigFileError, match=r"latin\.yaml is not UTF-8 text \(byte 22"):
        read_config_file(bad)
    with pytest.raises(ConfigFileError, match=r"is a directory"):
        read_config_file(tmp_path)


def test_load_config_refuses_a_bomb_at_once(tmp_path):
    (tmp_path / "bomb.yaml").write_text(BOMB)
    with pytest.raises(ConfigFileError, match=r"bomb\.yaml line 1"):
        load_config(tmp_path / "bomb.yaml")


# ---------------------------------------------------------------------------------- bounds before work
@pytest.mark.parametrize(("section", "key", "value", "message"), [
    ("sim", "world_size", 1e9, r"sim\.world_size: got 1000000000\.0, allowed: in \(0, 100000\] px"),
    ("sim", "max_speed", 1e300, r"sim\.max_speed: got 1e\+300, allowed: in \(0, sensor_range"),
    ("sim", "max_speed_delta", 50.0, r"sim\.max_speed_delta: got 50\.0, allowed: in \(0, 2 x max_speed"),
    ("sim", "token_values", [1e300, 1.0], r"sim\.token_values: got \(1e\+300, 1\.0\), allowed: two numbers in"),
    ("sim", "token_counts", [10**9, 1], r"sim\.token_counts: got \(1000000000, 1\)"),
    ("sim", "sensor_range", 1e7, r"sim\.sensor_range: got 10000000\.0, allowed: in \(0, world_size"),
    ("sim", "placement_max_trials", 10**12, r"sim\.placement_max_trials: got 1000000000000"),
    ("evo", "sigma_max", 1e300, r"evo\.sigma_max: got 1e\+300, allowed: <= 10"),
    ("evo", "n_bins", 5000, r"evo\.n_bins: got 5000, allowed: an integer in \[2, 1000\]"),
    ("run", "generations", 10**30, r"run\.generations: got 10{30}, allowed: an integer in \[1, 1000000\]"),
    ("run", "lifetime", 10**12, r"run\.lifetime: got 10{12}, allowed: an integer in \[2, 1000000\]"),
])
def test_a_huge_value_is_refused_naming_the_field(section, key, value, message):
    with pytest.raises(ValueError, match=message):
        RunConfig.from_dict(with_value(section, key, value))


def test_a_run_larger_than_the_machine_is_refused_before_any_allocation(monkeypatch):
    cfg = deep_merge(TINY, {"evo": {"n_bins": 200, "bin_scale": 199.5}})
    need = RunConfig.from_dict(cfg).memory_estimate()
    assert sum(need.values()) > 2**27  # 40,000 cells x 2 maps of 536-byte cells for each robot
    monkeypatch.setattr(config_module, "physical_memory", lambda: 2**27)
    with pytest.raises(ConfigFileError, match=r"needs at least 0\.\d GiB \(maps \(sim\.n_robots x evo\.n_bins\^2.*"
                                              r"more than this machine's 0\.1 GiB"):
        RunConfig.from_dict(cfg)
    monkeypatch.setattr(config_module, "physical_memory", lambda: 0)  # unknown: not refused
    RunConfig.from_dict(cfg)


def test_the_memory_estimate_grows_with_the_maps_and_the_world():
    base = RunConfig.from_dict(TINY).memory_estimate()
    bins = RunConfig.from_dict(deep_merge(TINY, {"evo": {"n_bins": 30, "bin_scale": 29.5}})).memory_estimate()
    maps = next(k for k in base if k.startswith("maps"))
    assert bins[maps] == 4 * base[maps]
    n = RunConfig.from_dict(TINY).sim.n_robots
    assert base[maps] == (2 * n + 3) * 15 * 15 * (32 + 4 * RunConfig.from_dict(TINY).sim.n_weights)


def test_an_error_quotes_a_short_prefix_of_a_huge_value():
    huge = list(range(10**6))
    with pytest.raises(ValueError, match=r"sim\.arena_centre: got <") as e:
        RunConfig.from_dict(with_value("sim", "arena_centre", huge))
    assert len(str(e.value)) < 200
    assert "list of 1000000 items" in str(e.value) or "tuple of 1000000 items" in str(e.value)
    assert len(short("x" * 10_000)) < SHORT + 30


# ---------------------------------------------------------------------------------- a preset undone by a file
def _config_yaml() -> dict:
    return read_config_file(CONFIG_YAML)


def test_a_copy_of_config_yaml_cannot_undo_the_preset():
    base = _config_yaml()
    with pytest.raises(wf.WorkflowConfigError, match=r"--configfile mine\.yaml sets every value that preset 'smoke' "
                                                     r"changes back to config\.yaml's .*run\.generations 8 -> 1000"):
        wf.preset_overrides({**base, "preset": "smoke"}, {"mine.yaml": base}, base)


def test_a_file_that_overrides_some_of_the_preset_is_announced():
    base = _config_yaml()
    notes = wf.preset_overrides({**base, "preset": "smoke"}, {"mine.yaml": {"run": {"generations": 5}}}, base)
    assert notes == ["--configfile mine.yaml overrides 1 of preset 'smoke''s "
                     f"{len(wf._leaves(base['presets']['smoke']))} values (run.generations 8 -> 5): a config file's "
                     "keys win over the preset"]
    assert wf.preset_overrides({**base, "preset": "smoke"}, {"mine.yaml": {"run": {"generations": 8}}}, base) == []
    assert wf.preset_overrides({**base, "preset": "paper"}, {"mine.yaml": base}, base) == []


def test_config_yaml_defines_no_anchors_the_strict_reader_would_refuse():
    text = Path(CONFIG_YAML).read_text()
    assert load_yaml(text, "config.yaml") is not None
    assert os.path.getsize(CONFIG_YAML) < MAX_CONFIG_BYTES
