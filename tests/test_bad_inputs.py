"""Bad inputs through the real `edqd` command, by class: each is refused in one line (status 2) naming the
flag or field, the value and what is allowed, before any simulation, and no existing file changes.

The classes (issue 15): non-finite numbers and wrong types in any config field (every field of SimConfig,
EvoConfig and the run section, generated from the dataclasses); seeds and numeric flags out of range;
an ``--out`` that cannot be written; unknown keys anywhere the workflow's schema would refuse them; a
swarm that does not fit its arena; a directory holding another run's outputs; histories that are not
their runs'; an empty metrics table. The workflow's side: tests/workflow/test_workflow_bad_inputs.py.

The suite's user-facing, cross-module file: each case goes through the command as a user runs it; the checks of
one module on its own are in its mirrored file (test_config.py, sim/test_config.py, test_validate.py, ...).
"""

from __future__ import annotations

import copy
import hashlib
import logging
import math
import os
import re
import shutil
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pandas as pd
import pytest
import yaml

from edqd import cli
from edqd import run as run_module
from edqd.config import CONFIG_KEYS, RunConfig
from edqd.evo import EvoConfig
from edqd.sim import SimConfig

from ._configs import CONFIG_YAML, TINY, with_value

RUN = ("--treatment", "EDQD-R", "--seed", "0")


def tree(root: Path) -> dict[str, str]:
    """md5 of every file under ``root``, by relative path (directories included, as "dir")."""
    return {str(p.relative_to(root)): "dir" if p.is_dir() else hashlib.md5(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*"))}


@pytest.fixture
def refuses(tmp_path, capsys, monkeypatch):
    """``refuses(args, pattern)``: `edqd ARGS` exits 2 with one line matching ``pattern``, builds no simulator
    (for the commands that build one before their work) and changes nothing under tmp_path."""

    def no_swarm(*a, **k):
        raise AssertionError("the simulator was built before the input was checked")

    def check(args, pattern: str, simulates: bool = True) -> str:
        before = tree(tmp_path)
        with monkeypatch.context() as m:
            if simulates:
                m.setattr(run_module, "Swarm", no_swarm)
            rc = cli.main([str(a) for a in args])
        err = capsys.readouterr().err
        assert rc == 2, err
        assert err.startswith(f"edqd {args[0]}: error: "), err
        assert err.count("\n") == 1, err  # one line: no traceback, no log
        assert re.search(pattern, err), err
        assert tree(tmp_path) == before, "a refused command changed a file"
        return err

    return check


def write_config(tmp_path: Path, cfg: dict, name: str = "bad.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(cfg))
    return p


# --------------------------------------------------------------------------------------------------
# every config field: non-finite numbers and wrong types (the fields are read from the dataclasses)
# --------------------------------------------------------------------------------------------------


def _fields(kind: str) -> list[tuple[str, str, object]]:
    """(section, field, default) of every field whose annotation holds ``kind``."""
    out = []
    for section, cls in (("sim", SimConfig), ("evo", EvoConfig)):
        for f in fields(cls):
            if re.search(rf"\b{kind}\b", str(f.type)):
                default = getattr(cls(), f.name)
                out.append((section, f.name, default))
    return out


def _poison(value, bad):
    """``value`` with its first number replaced by ``bad`` (a tuple keeps its shape)."""
    if isinstance(value, tuple | list):
        return [_poison(value[0], bad), *list(value[1:])]
    return bad


FLOAT_FIELDS = _fields("float")
INT_FIELDS = _fields("int") + [("run", f.name, None) for f in fields(RunConfig) if f.name not in ("sim", "evo")]


def test_the_field_lists_are_complete():
    assert len(FLOAT_FIELDS) >= 25
    assert {"sensor_range", "sigma_ref", "arena_centre", "sensor_origins"} <= {f for _, f, _ in FLOAT_FIELDS}
    assert {"n_robots", "n_bins", "token_counts", "lifetime"} <= {f for _, f, _ in INT_FIELDS}


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan], ids=["inf", "-inf", "nan"])
@pytest.mark.parametrize(("section", "key", "default"), FLOAT_FIELDS, ids=[f"{s}.{k}" for s, k, _ in FLOAT_FIELDS])
def test_a_non_finite_number_in_any_float_field_is_refused(tmp_path, refuses, section, key, default, bad):
    value = _poison(default if default is not None else 1.0, bad)
    cfg = write_config(tmp_path, with_value(section, key, value))
    refuses(["run", "--config", cfg, *RUN, "--out", tmp_path / "out"], rf"{section}\.{key}: got .*(inf|nan)")


@pytest.mark.parametrize(("section", "key", "default"), INT_FIELDS, ids=[f"{s}.{k}" for s, k, _ in INT_FIELDS])
@pytest.mark.parametrize("bad", [2.5, True, "7"], ids=["fraction", "bool", "string"])
def test_a_wrong_type_in_any_integer_field_is_refused(tmp_path, refuses, section, key, default, bad):
    value = _poison(default, bad) if isinstance(default, tuple) else bad
    cfg = write_config(tmp_path, with_value(section, key, value))
    refuses(["run", "--config", cfg, *RUN, "--out", tmp_path / "out"], rf"{section}\.{key}: got ")


@pytest.mark.parametrize("text", ['{"sim": {"sensor_range": Infinity}, "evo": {}, "run": {"lifetime": 20, '
                                  '"generations": 2}}',
                                  '{"sim": {}, "evo": {"sigma_ref": NaN}, "run": {"lifetime": 20, "generations": 2}}'])
def test_non_finite_numbers_in_config_json_are_refused(tmp_path, refuses, text):
    refuses(["run", "--config-json", text, *RUN, "--out", tmp_path / "out"], r"(sim\.sensor_range|evo\.sigma_ref): got")


# --------------------------------------------------------------------------------------------------
# seeds and numeric flags
# --------------------------------------------------------------------------------------------------

BAD_SEEDS = ["-1", str(2**63), str(2**64), str(10**30), "x", "1.5", ""]


def _seed_commands(tmp_path: Path) -> dict[str, list]:
    cfg = write_config(tmp_path, TINY, "config.yaml")
    return {
        "run": ["run", "--config", cfg, "--treatment", "EDQD-R", "--out", tmp_path / "out"],
        "snapshot": ["snapshot", "--config", cfg, "--out", tmp_path / "a.png"],
        "animate": ["animate", "--config", cfg, "--treatment", "EDQD-R", "--out", tmp_path / "a.gif"],
        "battery": ["battery", "--config", cfg, "--treatment", "EDQD-R", "--run-dir", tmp_path,
                    "--change", "vanish-red", "--generations", "2", "--out", tmp_path / "rob"],
    }


@pytest.mark.parametrize("seed", BAD_SEEDS)
@pytest.mark.parametrize("command", ["run", "snapshot", "animate", "battery"])
def test_a_seed_out_of_range_is_refused_by_every_command(tmp_path, refuses, command, seed):
    args = _seed_commands(tmp_path)[command]
    refuses([*args, f"--seed={seed}"], r"argument --seed: got .*, allowed: an integer >= 0 and < 2\*\*63")


def test_the_largest_seed_is_accepted(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["run", "--config", str(write_config(tmp_path, TINY)), "--treatment", "mEDEA-fps",
                     "--seed", str(2**63 - 1), "--out", str(out)]) == 0, capsys.readouterr().err
    assert int(run_module.read_run(out / "run.npz").seed) == 2**63 - 1


@pytest.mark.parametrize(("command", "flag", "value", "allowed"), [
    ("run", "--generations", "0", "an integer >= 1"),
    ("run", "--generations", "1e3", "an integer >= 1"),
    ("snapshot", "--iterations", "-1", "an integer in [0, 1000000]"),
    ("animate", "--every", "0", "an integer in [1, 1000000]"),
    ("animate", "--fps", "inf", "a finite number > 0"),
    ("animate", "--fps", "nan", "a finite number > 0"),
    ("animate", "--fps", "0", "a finite number > 0"),
    ("animate", "--dpi", "5", "an integer in [10, 1200]"),
    ("animate", "--generations", "-2", "an integer in [0, 1000000]"),
    ("battery", "--generations", "0", "an integer in [1, 1000000]"),
])
def test_a_numeric_flag_out_of_range_is_refused(tmp_path, refuses, command, flag, value, allowed):
    args = [a for a in _seed_commands(tmp_path)[command]]
    refuses([*args, "--seed", "0", f"{flag}={value}"], rf"argument {flag}: got .*, allowed: {re.escape(allowed)}")


def test_a_non_finite_zoom_is_refused(tmp_path, refuses):
    refuses([*_seed_commands(tmp_path)["snapshot"], "--zoom", "500", "inf", "10"],
            r"argument --zoom: got inf, allowed: a finite number")


def test_drawn_seed_out_of_range_is_refused_by_the_analysis_steps(tmp_path, refuses):
    refuses(["tables", "--metrics", tmp_path / "runs.csv", "--stats", tmp_path / "n_occ.csv", "--config-json",
             f'{{"drawn_seed": {2**63}}}', "--out", tmp_path / "uniqB.csv"],
            r"drawn_seed: got 9223372036854775808, allowed: an integer >= 0 and < 2\*\*63", simulates=False)


# --------------------------------------------------------------------------------------------------
# --out that cannot be written
# --------------------------------------------------------------------------------------------------


def _read_only(tmp_path: Path, monkeypatch) -> Path:
    """A directory this user cannot write to (root may write anywhere: then os.access says so for it)."""
    d = tmp_path / "read-only"
    d.mkdir()
    (d / "keep.txt").write_text("mine")
    d.chmod(0o555)
    if os.geteuid() == 0:
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, mode, **k: False if Path(p) == d else real(p, mode, **k))
    return d


@pytest.mark.parametrize("command", ["run", "battery"])
@pytest.mark.parametrize("case", ["a file", "below a file", "read-only", "below read-only"])
def test_an_output_directory_that_cannot_be_written_is_refused(tmp_path, refuses, monkeypatch, command, case):
    (tmp_path / "file").write_text("mine")
    ro = _read_only(tmp_path, monkeypatch)
    out = {"a file": tmp_path / "file", "below a file": tmp_path / "file" / "run",
           "read-only": ro, "below read-only": ro / "new" / "run"}[case]
    args = [a for a in _seed_commands(tmp_path)[command] if a != tmp_path / "out" and a != tmp_path / "rob"]
    args = args[:-1] if args[-1] == "--out" else args
    refuses([*args, "--seed", "0", "--out", out],
            r"argument --out: got .*, allowed: a directory .*(is a file|not writable)")
    ro.chmod(0o755)


@pytest.mark.parametrize("case", ["a directory", "below a file", "read-only"])
def test_an_output_file_that_cannot_be_written_is_refused(tmp_path, refuses, monkeypatch, case):
    (tmp_path / "file").write_text("mine")
    ro = _read_only(tmp_path, monkeypatch)
    out = {"a directory": tmp_path, "below a file": tmp_path / "file" / "a.png", "read-only": ro / "a.png"}[case]
    cfg = write_config(tmp_path, TINY, "config.yaml")
    refuses(["snapshot", "--config", cfg, "--out", out], r"argument --out: got .*, allowed: a file",
            simulates=False)
    refuses(["optimum", "--runs", tmp_path / "run.npz", "--out", out], r"argument --out: got .*, allowed: a file",
            simulates=False)
    ro.chmod(0o755)


# --------------------------------------------------------------------------------------------------
# unknown keys, as strict as the workflow's schema
# --------------------------------------------------------------------------------------------------


def _unknown_key_cases() -> list[tuple[str, dict]]:
    cases = [("config", {**TINY, "sims": {}}), ("config", {**TINY, "Seeds": 3})]
    for section in ("sim", "evo", "run"):
        cases.append((section, with_value(section, "colour", 1)))
    for section, keys in CONFIG_KEYS.items():
        if keys is not None:
            cases.append((section, {**TINY, section: {keys[0] + "_typo": 1}}))
    cases.append(("presets.smoke", {**TINY, "presets": {"smoke": {"sims": {}}}}))
    return cases


@pytest.mark.parametrize(("where", "cfg"), _unknown_key_cases(), ids=lambda x: x if isinstance(x, str) else "")
def test_an_unknown_key_is_refused_wherever_it_is(tmp_path, refuses, where, cfg):
    refuses(["run", "--config", write_config(tmp_path, cfg), *RUN, "--out", tmp_path / "out"],
            rf"{re.escape(where)}: unknown key\(s\) \[")


@pytest.mark.parametrize(("cfg", "pattern"), [
    ({**TINY, "presets": [1, 2]}, r"presets: must be a mapping"),
    ({**TINY, "presets": {"smoke": [1]}}, r"presets\.smoke: must be a mapping"),
])
def test_a_malformed_preset_is_refused(tmp_path, refuses, cfg, pattern):
    refuses(["run", "--config", write_config(tmp_path, cfg), "--preset", "smoke", *RUN, "--out", tmp_path / "out"],
            pattern)


@pytest.mark.parametrize(("text", "pattern"), [("sim: [unclosed\n", "not valid YAML"), ("- 1\n", "must hold a mapping"),
                                               ("", "must hold a mapping")])
def test_a_config_file_that_is_not_a_config_is_refused(tmp_path, refuses, text, pattern):
    (tmp_path / "bad.yaml").write_text(text)
    refuses(["run", "--config", tmp_path / "bad.yaml", *RUN, "--out", tmp_path / "out"], pattern)


@pytest.mark.parametrize(("text", "pattern"), [("{not json", "not valid JSON"), ("[1, 2]", "must be a mapping")])
def test_config_json_that_is_not_a_config_is_refused(tmp_path, refuses, text, pattern):
    refuses(["run", "--config-json", text, *RUN, "--out", tmp_path / "out"], pattern)


# --------------------------------------------------------------------------------------------------
# a swarm that does not fit its arena
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("sim", "pattern"), [
    ({"n_robots": 100_000}, r"sim\.n_robots: got 100000, allowed: at most 100 robots"),
    ({"robot_init_area": [0, 0, 100, 100]}, r"sim\.robot_init_area: got .*, allowed: a box that overlaps the arena"),
    ({"robot_init_area": [460, 460, 8, 80]}, r"sim\.robot_init_area: got .*, allowed: .*width and height > 10"),
    ({"robot_init_min_gap": -1}, r"sim\.robot_init_min_gap: got -1"),
])
def test_a_swarm_that_cannot_fit_is_refused_before_any_work(tmp_path, refuses, sim, pattern):
    cfg = copy.deepcopy(TINY)
    cfg["sim"].update(sim)
    refuses(["run", "--config", write_config(tmp_path, cfg), *RUN, "--out", tmp_path / "out"], pattern)


@pytest.mark.parametrize(("sim", "pattern"), [
    ({"n_robots": 400}, r"sim\.n_robots: got 400, allowed: as many robots as find a start"),
    ({"token_counts": [3000, 0]}, r"sim\.token_counts: got \(3000, 0\), allowed: as many tokens as fit"),
])
def test_a_swarm_that_placement_cannot_fit_is_one_line(tmp_path, refuses, sim, pattern):
    """Below the bound that the config can check, random placement may still fail: one line, no run."""
    cfg = yaml.safe_load(CONFIG_YAML.read_text())
    cfg["presets"]["smoke"]["sim"].update(sim)
    refuses(["run", "--config", write_config(tmp_path, cfg), "--preset", "smoke", *RUN, "--out", tmp_path / "out"],
            pattern, simulates=False)
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------------------------------
# a directory holding another run's outputs
# --------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished tiny run of EDQD-R seed 0 (the config of ``TINY``), and a half-done one (killed)."""
    d = tmp_path_factory.mktemp("finished")
    run_module.run(RunConfig.from_dict(TINY), "EDQD-R", 0, d / "run")
    return d / "run"


def _other(tmp_path: Path, finished: Path, files: tuple[str, ...]) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    for name in files:
        shutil.copy2(finished / name, out / name)
    return out


def _checkpoint_of(finished: Path, out: Path) -> None:
    """A checkpoint of the finished run's run (its final state serves: same treatment, seed and config)."""
    shutil.copy2(finished / "final_state.npz", out / "checkpoint.npz")


WHO = {  # another run than the finished one: (the arguments, what the message says differs)
    "treatment": (["--treatment", "mEDEA-fps", "--seed", "0"], "not of mEDEA-fps seed 0"),
    "seed": (["--treatment", "EDQD-R", "--seed", "1"], "not of EDQD-R seed 1"),
    "config": (["--treatment", "EDQD-R", "--seed", "0", "--generations", "3"], "rerun with that config"),
}


@pytest.mark.parametrize("files", [("run.npz", "history.csv", "final_state.npz"), ("run.npz",), ("final_state.npz",),
                                   ("history.csv", "final_state.npz"), ("checkpoint.npz",)],
                         ids=lambda f: "+".join(f))
@pytest.mark.parametrize("who", list(WHO))
def test_a_directory_of_another_run_is_refused_and_left_alone(tmp_path, refuses, finished, files, who):
    out = _other(tmp_path, finished, tuple(f for f in files if f != "checkpoint.npz"))
    if "checkpoint.npz" in files:
        _checkpoint_of(finished, out)
    args, says = WHO[who]
    err = refuses(["run", "--config", write_config(tmp_path, TINY), *args, "--out", out],
                  r"--out .*: holds .* of EDQD-R seed 0 \(config [0-9a-f]{16}\)")
    assert says in err
    assert all(name in err for name in files if name != "history.csv")


@pytest.mark.parametrize(("name", "pattern"), [
    ("run.npz", r"run\.npz: unreadable or truncated .*; it may be another run's, so it is left alone"),
    ("final_state.npz", r"final_state\.npz: unreadable .*; it may be another run's"),
    ("history.csv", r"holds a history\.csv that no run\.npz, final_state\.npz or checkpoint\.npz says is of"),
    ("authors.npz", r"holds a authors\.npz that no run\.npz, final_state\.npz or checkpoint\.npz says is of"),
    ("authors_history.csv", r"holds a authors_history\.csv that no run\.npz"),
])
def test_a_file_that_does_not_say_whose_it_is_is_refused(tmp_path, refuses, name, pattern):
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_bytes(b"not what it seems")
    refuses(["run", "--config", write_config(tmp_path, TINY), *RUN, "--out", out], pattern)


def test_the_same_run_again_has_nothing_to_do_and_changes_nothing(tmp_path, caplog, finished):
    out = _other(tmp_path, finished, ("run.npz", "run.json", "history.csv", "authors.npz", "authors_history.csv",
                                      "final_state.npz"))
    before = tree(out)
    with caplog.at_level(logging.INFO, logger="edqd.run"):
        assert cli.main(["run", "--config", str(write_config(tmp_path, TINY)), *RUN, "--out", str(out)]) == 0
    assert "nothing to do" in caplog.text
    assert tree(out) == before


# --------------------------------------------------------------------------------------------------
# the analysis steps: inputs that do not belong together
# --------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory) -> list[Path]:
    d = tmp_path_factory.mktemp("two")
    cfg = RunConfig.from_dict(TINY)
    return [run_module.run(cfg, "EDQD-M2", s, d / str(s)).parent for s in (0, 1)]


def test_histories_in_another_order_than_the_runs_are_refused(tmp_path, refuses, two_runs):
    opt = tmp_path / "optimum.npz"
    assert cli.main(["optimum", "--runs", *[str(d / "run.npz") for d in two_runs], "--out", str(opt)]) == 0
    refuses(["metrics", "--runs", *[d / "run.npz" for d in two_runs],
             "--histories", *[d / "history.csv" for d in reversed(two_runs)], "--optimum", opt,
             "--out", tmp_path / "runs.csv"], r"history\.csv: not the history of .*run\.npz: its last", simulates=False)
    assert not (tmp_path / "runs.csv").exists()


def test_an_empty_metrics_table_is_refused(tmp_path, refuses):
    pd.DataFrame(columns=["treatment", "seed", "n_occ", "localmap_precision", "swarm_map_precision"]).to_csv(
        tmp_path / "runs.csv", index=False)
    refuses(["stats", "--metrics", tmp_path / "runs.csv", "--out", tmp_path / "n_occ.csv"],
            r"runs\.csv: no runs in the metrics table", simulates=False)


# --------------------------------------------------------------------------------------------------
# as a user sees it: a real process, one line, no traceback unless -v; an unforeseen error is one line too
# --------------------------------------------------------------------------------------------------


def _edqd(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "edqd.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=120, check=False)


def test_a_real_process_prints_one_line_and_with_v_the_traceback(tmp_path):
    cfg = write_config(tmp_path, with_value("sim", "sensor_range", math.inf))
    r = _edqd("run", "--config", cfg, *RUN, "--out", tmp_path / "out")
    assert (r.returncode, r.stderr.count("\n")) == (2, 1), r.stderr
    assert "sim.sensor_range: got inf, allowed: a finite number" in r.stderr
    r = _edqd("-v", "run", "--config", cfg, *RUN, "--out", tmp_path / "out")
    assert r.returncode == 2
    assert "Traceback" in r.stderr
    r = _edqd("run", "--config", cfg, "--treatment", "EDQD-R", "--seed", str(2**64), "--out", tmp_path / "out")
    assert (r.returncode, r.stderr.count("\n")) == (2, 1), r.stderr
    assert "argument --seed" in r.stderr
    assert not (tmp_path / "out").exists()


def test_an_unforeseen_error_is_one_line_with_status_1(tmp_path, capsys, monkeypatch):
    def broken(*a, **k):
        raise KeyError("something the checks did not foresee")

    monkeypatch.setattr(run_module, "run", broken)
    rc = cli.main(["run", "--config", str(write_config(tmp_path, TINY)), *RUN, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 1
    assert err.count("\n") == 1
    assert "unexpected KeyError" in err
    assert "-v" in err


@pytest.mark.parametrize("seed", ["1_000", " 12", "\u0661\u0662", "12.0", "0x10"])
def test_a_seed_is_ascii_digits_only(tmp_path, refuses, seed):
    refuses(["run", *RUN, "--seed", seed, "--out", tmp_path / "out"], r"argument --seed: got .*, allowed: an integer")


@pytest.mark.parametrize(("command", "out", "pattern"), [
    ("run", "", r"--out: got '', allowed: a path \(an empty one would write into the current directory"),
    ("run", "a" * 300, r"--out: a path component of 300 bytes .*allowed: at most 255"),
    ("snapshot", "b" * 300 + ".png", r"--out: a path component of 304 bytes"),
])
def test_an_empty_or_overlong_output_path_is_refused_in_one_line(tmp_path, refuses, monkeypatch, command, out, pattern):
    monkeypatch.chdir(tmp_path)  # an empty --out must not write here
    args = ["run", *RUN] if command == "run" else ["snapshot"]
    refuses([*args, "--out", out], pattern, simulates=command == "run")


# --------------------------------------------------------------------------------------------------
# a run state of another preset (issue 35 item 7): said in the config's fields, with the preset to pass
# --------------------------------------------------------------------------------------------------


def _presets_yaml(tmp_path: Path) -> Path:
    return write_config(tmp_path, {**TINY, "presets": {"eight": {"sim": {"n_robots": 8}}}}, "presets.yaml")


@pytest.fixture(scope="module")
def finished_eight(tmp_path_factory) -> Path:
    """A finished tiny run of EDQD-R seed 0 under the preset "eight" (8 robots instead of TINY's 6)."""
    d = tmp_path_factory.mktemp("eight")
    cfg = copy.deepcopy(TINY)
    cfg["sim"]["n_robots"] = 8
    run_module.run(RunConfig.from_dict(cfg), "EDQD-R", 0, d / "run")
    return d / "run"


@pytest.mark.parametrize("case", ["paper state, smoke-like preset", "preset state, no preset"])
def test_a_state_of_another_preset_names_the_preset_and_the_fields(tmp_path, refuses, finished, finished_eight,
                                                                    case):
    cfg = _presets_yaml(tmp_path)
    if case.startswith("paper"):
        state, preset, flags, diff = finished / "final_state.npz", "paper", ["--preset", "eight"], "6 there, 8 here"
    else:
        state, preset, flags, diff = finished_eight / "final_state.npz", "eight", [], "8 there, 6 here"
    err = refuses(["animate", "--config", cfg, *flags, *RUN, "--state", state, "--out", tmp_path / "a.gif"],
                  rf"{re.escape(str(state))}: written under another config \(preset {preset} of "
                  rf"{re.escape(str(cfg))}\) than this one: sim\.n_robots {diff}", simulates=False)
    assert err.rstrip().endswith(f"pass --preset {preset} --config {cfg}"), err
    assert "shape" not in err, err  # the user's words, not the arrays'


def test_a_checkpoint_of_another_config_without_run_npz_names_the_fields_from_its_arrays(tmp_path, refuses,
                                                                                      finished):
    """A checkpoint mid-run has no run.npz beside it: the robot and token counts come from its arrays."""
    (tmp_path / "run").mkdir()
    shutil.copy2(finished / "final_state.npz", tmp_path / "run" / "checkpoint.npz")
    cfg = copy.deepcopy(TINY)
    cfg["sim"].update(n_robots=8, token_counts=[5, 5])
    err = refuses(["animate", "--config", write_config(tmp_path, cfg), *RUN, "--state",
                   tmp_path / "run" / "checkpoint.npz", "--out", tmp_path / "a.gif"],
                  r"checkpoint\.npz: written under another config than this one: sim\.n_robots 6 there, 8 here; "
                  r"8 tokens there \(sim\.token_counts\), 10 here", simulates=False)
    assert err.rstrip().endswith("pass the --config and --preset it was run with"), err


@pytest.mark.parametrize(("args", "flag", "allowed"), [
    (["battery", *RUN, "--run-dir", "x", "--change", "vanish-red", "--out", "y", "--generations", str(10**30)],
     "--generations", r"an integer in \[1, 1000000\]"),
    (["battery", *RUN, "--run-dir", "x", "--change", "relocate", "--out", "y", "--generations", "1000001"],
     "--generations", r"an integer in \[1, 1000000\]"),
    (["snapshot", "--iterations", str(10**12)], "--iterations", r"an integer in \[0, 1000000\]"),
    (["animate", *RUN, "--generations", str(10**9)], "--generations", r"an integer in \[0, 1000000\]"),
    (["animate", *RUN, "--fps", "1e300"], "--fps", r"a finite number > 0 and <= 1000"),
])
def test_a_count_too_large_to_finish_is_refused_at_the_flag(tmp_path, refuses, monkeypatch, args, flag, allowed):
    monkeypatch.chdir(tmp_path)
    refuses(args, rf"argument {flag}: got .*, allowed: {allowed}", simulates=False)
