"""Bad inputs through the workflow, a config file per case: each stops `snakemake` at parse with one message
naming the field, before any job, and changes no file (the `edqd` side: tests/test_bad_inputs.py).

The classes: a non-finite number anywhere (the schema's ``minimum`` lets YAML's .inf through), a value that
`edqd run` refuses although the schema allows it (ranges across fields, a swarm that does not fit), unknown
keys, counts out of range. A missing ``--configfile``, one that is not YAML or not UTF-8, is Snakemake's own: it
reads the file before the workflow, so the workflow cannot word the error; the tests pin what it prints
(scripts/reproduce.sh checks the files first with `edqd check-config`, tests/test_check_config.py).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from .test_workflow import copy_workflow, job_counts, snakemake, snakemake_runs

pytestmark = pytest.mark.workflow


def tree(root: Path) -> dict[str, str]:
    """md5 of every file under ``root`` but Snakemake's own bookkeeping (.snakemake/, its log of each call)."""
    return {str(p.relative_to(root)): hashlib.md5(p.read_bytes()).hexdigest() for p in sorted(root.rglob("*"))
            if p.is_file() and ".snakemake" not in p.relative_to(root).parts}


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory) -> Path:
    return copy_workflow(tmp_path_factory.mktemp("bad-inputs"))


CASES = {
    "inf-in-sim": ("sim:\n  sensor_range: .inf\n", "sim.sensor_range: got inf, allowed: a finite number"),
    "nan-in-animation": ("animation:\n  fps: .nan\n", "animation.fps: got nan, allowed: a finite number"),
    "inf-in-a-list": ("sim:\n  arena_centre: [500, .inf]\n", "sim.arena_centre.1: got inf, allowed: a finite number"),
    "inf-in-the-ablation": ("ablation:\n  paper_reading:\n    evo:\n      dist_norm_radius: .inf\n",
                            "ablation.paper_reading.evo.dist_norm_radius: got inf"),
    "robots-do-not-fit": ("sim:\n  n_robots: 100000\n", "sim.n_robots: got 100000, allowed: at most"),
    "range-across-fields": ("evo:\n  sigma_ref: 0.9\n", "evo.sigma_ref: got 0.9, allowed: sigma_min"),
    "unknown-top-level-key": ("sims:\n  n_robots: 5\n", "'sims' was unexpected"),
    "too-many-seeds": ("seeds: 100000\n", "seeds: 100000 is greater than the maximum of 10000"),
    "a-key-twice": ("run:\n  generations: 8\n  generations: 3\n",
                    "line 3, column 3: key 'generations' given twice in one mapping (first on line 2)"),
    "an-alias-bomb": ("a: &a [1, 1, 1, 1, 1, 1, 1, 1]\nb: [*a, *a, *a, *a, *a, *a, *a, *a]\n",
                      "line 1, column 4: a YAML anchor (&a) is not allowed in a config"),
    "a-huge-world": ("sim:\n  world_size: 1.0e+9\n", "sim.world_size: got 1000000000.0, allowed: in (0, 100000] px"),
}


@pytest.fixture(scope="module")
def refused(workflow_copy, tmp_path_factory) -> tuple[dict[str, tuple[bool, str]], dict[str, str], dict[str, str]]:
    """The dry runs of the two tests below in one process (snakemake_runs): ({label: (ok, terminal output)}, the
    copy's tree before them, after them)."""
    files = tmp_path_factory.mktemp("bad-configs")
    runs = {"copy-of-config.yaml": ["-n", "--configfile", str(workflow_copy / "config.yaml"), "--config",
                                    "preset=smoke"]}
    for case, (text, _) in CASES.items():
        (files / f"{case}.yaml").write_text(text)
        runs[case] = ["-n", "--configfile", str(files / f"{case}.yaml"), "--config", "preset=smoke"]
    before = tree(workflow_copy)
    out = snakemake_runs(workflow_copy, {label: (None, args) for label, args in runs.items()})
    return out, before, tree(workflow_copy)


def test_a_copy_of_config_yaml_cannot_swap_the_preset_named_on_the_command_line(refused):
    """`--configfile config.yaml --config preset=smoke` planned the full paper: the file's keys undid the preset."""
    out, before, after = refused
    ok, text = out["copy-of-config.yaml"]
    assert not ok
    assert "sets every value that preset 'smoke' changes back to config.yaml's" in text, text[-2000:]
    assert job_counts(text) == {}
    assert after == before


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_config_file_stops_the_workflow_at_parse(refused, case):
    out, before, after = refused
    ok, text = out[case]
    assert not ok
    assert CASES[case][1] in text, text[-2000:]
    assert "Traceback" not in text
    assert job_counts(text) == {}
    assert after == before  # no file of the copy changed by any of them


# What plain `snakemake` prints for the files it parses before the workflow runs (Snakemake 9.27.1; docs/run-files.md):
# the workflow cannot word these; scripts/reproduce.sh runs `edqd check-config` on them first (tests/test_check_config).
SNAKEMAKE_OWN = {
    "missing": (None, "No such file"),
    "syntax": (b"run:\n  generations: 8\n lifetime: [1, 2\n", "WorkflowError:\nConfig file is not valid JSON or YAML."),
    "not-utf8": ("sim: {group_names: [gr\xfcn, rot]}\n".encode("latin-1"),
                 "UnicodeDecodeError: 'utf-8' codec can't decode byte 0xfc in position 22"),
}


@pytest.mark.parametrize("case", list(SNAKEMAKE_OWN))
def test_a_config_file_snakemake_cannot_read_stops_it_before_the_workflow(workflow_copy, tmp_path, case):
    """Missing, not YAML, not UTF-8: Snakemake's own message, before any job and any file; only a missing file's
    is named on the last line; `edqd check-config` names each file."""
    from edqd import cli

    data, message = SNAKEMAKE_OWN[case]
    f = tmp_path / f"{case}.yaml"
    if data is not None:
        f.write_bytes(data)
    before = tree(workflow_copy)
    r = snakemake(workflow_copy, "-n", "--configfile", str(f))
    assert r.returncode != 0
    assert message in r.stdout, r.stdout[-2000:]
    assert job_counts(r.stdout) == {}
    if case == "missing":
        last = [line for line in r.stdout.splitlines() if line.strip()][-1]
        assert "missing.yaml" in last, r.stdout[-2000:]
        assert "No such file" in last
    assert tree(workflow_copy) == before
    assert cli.main(["check-config", str(f)]) == 2
