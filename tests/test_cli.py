"""Bad input is refused before any work, naming the field and the value; the `edqd` command (edqd.cli).
RunConfig.from_dict and load_config themselves: test_config.py."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from edqd import cli
from edqd import run as run_module
from edqd.run import HISTORY_FILE, RUN_FILE, read_run

from ._configs import CONFIG_YAML, TINY, with_value


def write_yaml(tmp_path: Path, cfg: dict, name: str = "config.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(cfg))
    return p


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail loudly if a simulator is built: bad input must be refused before that."""

    def no_swarm(*a, **k):
        raise AssertionError("the simulator was built before the input was checked")

    monkeypatch.setattr(run_module, "Swarm", no_swarm)


# --------------------------------------------------------------------------------------------------
# the `edqd run` command
# --------------------------------------------------------------------------------------------------


def run_cli(capsys, *args) -> tuple[int, str]:
    rc = cli.main(["run", *map(str, args)])
    return rc, capsys.readouterr().err


@pytest.mark.parametrize(("cfg", "args", "match"), [
    (TINY, ("--treatment", "EDQD-X", "--seed", 0), r"treatment: got 'EDQD-X'"),
    (TINY, ("--treatment", "EDQD-R", "--seed", -1), r"argument --seed: got -1, allowed: an integer >= 0"),
    (with_value("sim", "n_robots", 0), ("--treatment", "EDQD-R", "--seed", 0), r"sim\.n_robots: got 0"),
    (with_value("evo", "bin_scale", 13), ("--treatment", "EDQD-R", "--seed", 0), r"evo\.bin_scale: got 13"),
    (with_value("run", "lifetime", 1), ("--treatment", "EDQD-R", "--seed", 0), r"run\.lifetime: got 1"),
    (with_value("run", "colour", 1), ("--treatment", "EDQD-R", "--seed", 0), r"run: unknown key\(s\) \['colour'\]"),
    ({"sim": {}, "evo": {}}, ("--treatment", "EDQD-R", "--seed", 0), r"missing section 'run'"),
    (TINY, ("--treatment", "EDQD-R", "--seed", 0, "--generations", 0),
     r"argument --generations: got 0, allowed: an integer >= 1"),
    (TINY, ("--treatment", "EDQD-R", "--seed", 0, "--preset", "fast"), r"preset: got 'fast'"),
])
def test_cli_refuses_bad_input_with_status_2(tmp_path, capsys, no_simulation, cfg, args, match):
    out = tmp_path / "out"
    rc, err = run_cli(capsys, "--config", write_yaml(tmp_path, cfg), "--out", out, *args)
    assert rc == 2
    assert err.startswith("edqd run: error: ")
    assert err.count("\n") == 1  # one line, no traceback
    assert re.search(match, err), err
    assert not out.exists()


def test_cli_names_a_missing_config_file(tmp_path, capsys, no_simulation):
    rc, err = run_cli(capsys, "--config", tmp_path / "absent.yaml", "--treatment", "EDQD-R", "--seed", 0,
                      "--out", tmp_path / "out")
    assert rc == 2
    assert "absent.yaml not found" in err


def test_cli_names_bad_config_json(tmp_path, capsys, no_simulation):
    rc, err = run_cli(capsys, "--config-json", "{not json", "--treatment", "EDQD-R", "--seed", 0,
                      "--out", tmp_path / "out")
    assert rc == 2
    assert "--config-json: not valid JSON" in err


def test_cli_smoke_preset_writes_a_run(tmp_path, capsys):
    out = tmp_path / "runs" / "EDQD-M2" / "0"
    rc, err = run_cli(capsys, "--config", CONFIG_YAML, "--preset", "smoke", "--treatment", "EDQD-M2", "--seed", 0,
                      "--out", out)
    assert rc == 0, err
    z = read_run(out / RUN_FILE).arrays()
    assert str(z["treatment"]) == "EDQD-M2"
    assert int(z["generations"]) == 8
    assert z["localmap_fitness"].shape == (20, 15, 15)
    assert len(pd.read_csv(out / HISTORY_FILE)) == 8
    assert not (out / "checkpoint.npz").exists()


def test_cli_generations_override_and_config_json_give_the_same_run(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    rc, err = run_cli(capsys, "--config", write_yaml(tmp_path, with_value("run", "generations", 7)),
                      "--treatment", "mEDEA-fps", "--seed", 3, "--out", a, "--generations", 3)
    assert rc == 0, err
    rc, err = run_cli(capsys, "--config-json", json.dumps(with_value("run", "generations", 3)),
                      "--treatment", "mEDEA-fps", "--seed", 3, "--out", b)
    assert rc == 0, err
    settings = tmp_path / "run-settings.json"  # the workflow's form: the same JSON in a file
    settings.write_text(json.dumps(with_value("run", "generations", 3)))
    rc, err = run_cli(capsys, "--config-json", f"@{settings}", "--treatment", "mEDEA-fps", "--seed", 3,
                      "--out", tmp_path / "c")
    assert rc == 0, err
    za, zb = read_run(a / RUN_FILE).arrays(), read_run(b / RUN_FILE).arrays()
    assert int(za["generations"]) == 3
    for k in za:
        np.testing.assert_array_equal(za[k], zb[k], err_msg=k)
    for name in (RUN_FILE, HISTORY_FILE):
        assert (b / name).read_bytes() == (tmp_path / "c" / name).read_bytes(), name


def test_cli_names_a_missing_config_json_file(tmp_path, capsys, no_simulation):
    rc, err = run_cli(capsys, "--config-json", f"@{tmp_path / 'absent.json'}", "--treatment", "EDQD-R", "--seed", 0,
                      "--out", tmp_path / "out")
    assert rc == 2
    assert "--config-json: cannot read" in err
    assert "absent.json" in err


# --------------------------------------------------------------------------------------------------
# wrongly typed values are refused with a message naming the field (once bugs, fixed; RunConfig's side:
# test_config.py)
# --------------------------------------------------------------------------------------------------


def test_cli_string_for_a_number_returns_2(tmp_path, capsys, no_simulation):
    rc, err = run_cli(capsys, "--config", write_yaml(tmp_path, with_value("sim", "arena_radius", "big")),
                      "--treatment", "EDQD-R", "--seed", 0, "--out", tmp_path / "out")
    assert rc == 2
    assert "sim.arena_radius" in err


# --------------------------------------------------------------------------------------------------
# help a person can use (issue 35 item 7)
# --------------------------------------------------------------------------------------------------


def _help(capsys, monkeypatch, *args: str) -> str:
    monkeypatch.setenv("COLUMNS", "80")  # a plain terminal
    assert cli.main([*args, "--help"]) == 0
    return capsys.readouterr().out


def test_edqd_help_lists_every_subcommand_on_one_line(capsys, monkeypatch):
    out = _help(capsys, monkeypatch)
    commands = out[out.index("\ncommands:"):]
    for name in cli.STEPS:
        line = re.search(rf"^    {re.escape(name)}(.*)$", commands, re.M)
        assert line is not None, f"{name} is not listed in:\n{commands}"
        assert line.group(1).strip(), f"{name}'s help is not on its line in:\n{commands}"
    assert "{run,snapshot" not in out  # not the list of every name in braces


@pytest.mark.parametrize("name", list(cli.STEPS))
def test_every_subcommand_has_a_description_above_its_flags(capsys, monkeypatch, name):
    from edqd._help import description

    out = _help(capsys, monkeypatch, name)
    head = out[:out.index("\noptions:")]
    first = " ".join(description(name).split())[:60]
    assert first in " ".join(head.split()), head  # the description, before the flags


def test_the_picture_commands_write_into_a_named_folder_by_default(tmp_path, capsys, monkeypatch):
    for name, default in (("snapshot", "figures/arena.png"), ("animate", "figures/anim.gif")):
        assert f"(default: {default})" in " ".join(_help(capsys, monkeypatch, name).split())
    monkeypatch.chdir(tmp_path)
    cfg = write_yaml(tmp_path, TINY)
    assert cli.main(["snapshot", "--config", str(cfg), "--iterations", "2"]) == 0
    assert capsys.readouterr().out.strip() == "figures/arena.png"
    assert (tmp_path / "figures" / "arena.png").stat().st_size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.yaml", "figures"]  # nothing else in the cwd


def test_the_help_texts_say_what_the_flags_do(capsys, monkeypatch):
    animate = " ".join(_help(capsys, monkeypatch, "animate").split())
    assert "880 x 704" in animate
    assert "final_state.npz" in animate
    assert "0 to run.generations - 1" in animate  # the numbering of history.csv (docs/metrics.md)
    snapshot = " ".join(_help(capsys, monkeypatch, "snapshot").split())
    assert "(default: 300)" in snapshot
    assert "half-width" in snapshot


def test_every_example_in_the_descriptions_parses(tmp_path):
    """An example a person copies from --help must at least be a valid command line."""
    from edqd._help import DESCRIPTIONS

    examples = [line.removeprefix("example: ") for text in DESCRIPTIONS.values() for line in text.splitlines()
                if line.startswith("example: ")]
    assert len(examples) >= 5
    for example in examples:
        words = example.split()
        assert words[0] == "edqd", example
        args = cli.build_parser().parse_args(words[1:])
        assert args.command in cli.STEPS, example
