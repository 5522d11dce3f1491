"""`edqd check-config` and scripts/reproduce.sh's pre-check of every --configfile (issue 37): the three files
Snakemake parses before the workflow can word the error (a YAML syntax error, bytes that are not UTF-8, a missing
file) are refused naming the file, and the line where there is one; a good file passes silently."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from edqd import cli

ROOT = Path(__file__).resolve().parents[1]

BAD = {
    "syntax": (b"run:\n  generations: 8\n lifetime: [1, 2\n",
               r"config: {f} line 3, column 2: not valid YAML: "),
    "not-utf8": ("sim: {group_names: [gr\xfcn, rot]}\n".encode("latin-1"),
                 r"config: {f} is not UTF-8 text (byte 22: b'\xfc')"),
    "missing": (None, "config: file {f} not found"),
    "not-a-mapping": (b"- 1\n- 2\n", "config: {f} must hold a mapping, got list"),
    "a-key-twice": (b"seeds: 2\nseeds: 3\n", "config: {f} line 2, column 1: key 'seeds' given twice in one mapping "
                                             "(first on line 1)"),
}


def _write(tmp_path: Path, case: str) -> Path:
    data = BAD[case][0]
    f = tmp_path / f"{case}.yaml"
    if data is not None:
        f.write_bytes(data)
    return f


@pytest.mark.parametrize("case", list(BAD))
def test_a_bad_config_file_is_refused_in_one_line_naming_the_file(tmp_path, capsys, case):
    f = _write(tmp_path, case)
    good = tmp_path / "good.yaml"
    good.write_text("seeds: 2\n")
    assert cli.main(["check-config", str(good), str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith("edqd check-config: error: " + BAD[case][1].format(f=f)), err


def test_good_config_files_pass_silently(tmp_path, capsys):
    (tmp_path / "mine.yaml").write_text("seeds: 3\nrun:\n  generations: 8\n")
    assert cli.main(["check-config", str(ROOT / "config.yaml"), str(tmp_path / "mine.yaml")]) == 0
    assert capsys.readouterr() == ("", "")


def _stub_checkout(tmp_path: Path) -> tuple[Path, Path]:
    """A copy of scripts/reproduce.sh beside a setup.sh that does nothing, a real `edqd` (this interpreter's) and
    a `snakemake` that only writes its arguments to a log: what reproduce.sh runs, in order, without running it."""
    (tmp_path / "scripts").mkdir(parents=True)
    shutil.copy2(ROOT / "scripts/reproduce.sh", tmp_path / "scripts/reproduce.sh")
    (tmp_path / "scripts/setup.sh").write_text("#!/usr/bin/env bash\n")
    (tmp_path / "Snakefile").write_text("")
    bin_ = tmp_path / ".venv/bin"
    bin_.mkdir(parents=True)
    log = tmp_path / "calls.log"
    for name, body in (("edqd", f'echo "edqd $*" >> {log}\nexec {sys.executable} -m edqd.cli "$@"\n'),
                       ("snakemake", f'echo "snakemake $*" >> {log}\n')):
        (bin_ / name).write_text(f"#!/usr/bin/env bash\n{body}")
        (bin_ / name).chmod(stat.S_IRWXU)
    return tmp_path, log


@pytest.mark.parametrize("form", ["--configfile", "--configfiles", "--configfile="])
def test_reproduce_sh_checks_every_configfile_before_snakemake(tmp_path, form):
    wd, log = _stub_checkout(tmp_path / "wd")
    good = tmp_path / "good.yaml"
    good.write_text("seeds: 2\n")
    bad = _write(tmp_path, "syntax")
    files = [form + str(good), form + str(bad)] if form.endswith("=") else [form, str(good), str(bad)]
    env = {**os.environ, "PATH": os.environ["PATH"]}
    r = subprocess.run(["bash", str(wd / "scripts/reproduce.sh"), "-n", *files, "--config", "preset=smoke"],
                       capture_output=True, text=True, env=env, check=False)
    assert r.returncode == 2, r.stderr
    assert f"edqd check-config: error: config: {bad} line 3, column 2: not valid YAML" in r.stderr, r.stderr
    assert log.read_text().splitlines() == [f"edqd check-config {good} {bad}"]  # no snakemake at all
    log.unlink()
    good_only = [f for f in files if str(bad) not in f]
    r = subprocess.run(["bash", str(wd / "scripts/reproduce.sh"), "-n", *good_only, "--config", "preset=smoke"],
                       capture_output=True, text=True, env=env, check=False)
    assert r.returncode == 0, r.stderr
    calls = log.read_text().splitlines()
    assert calls[0] == f"edqd check-config {good}"  # `--config preset=smoke` is not a config file
    assert [c.split()[0] for c in calls[1:]] == ["snakemake", "snakemake"]  # a dry run: paper, then the rest


def test_reproduce_sh_without_a_configfile_checks_nothing(tmp_path):
    wd, log = _stub_checkout(tmp_path)
    r = subprocess.run(["bash", str(wd / "scripts/reproduce.sh"), "-n", "--config", "preset=smoke"],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert [c.split()[0] for c in log.read_text().splitlines()] == ["snakemake", "snakemake"]
