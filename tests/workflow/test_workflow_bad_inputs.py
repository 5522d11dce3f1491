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

from .test_workflow import copy_workflow, job_counts, snakemake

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


def test_a_copy_of_config_yaml_cannot_swap_the_preset_named_on_the_command_line(workflow_copy):
    """`--configfile config.yaml --config preset=smoke` planned the full paper: the file's keys undid the preset."""
    before = tree(workflow_copy)
    r = snakemake(workflow_copy, "-n", "--configfile", str(workflow_copy / "config.yaml"), "--config", "preset=smoke")
    assert r.returncode != 0
    assert "sets every value that preset 'smoke' changes back to config.yaml's" in r.stdout, r.stdout[-2000:]
    assert job_counts(r.stdout) == {}
    assert tree(workflow_copy) == before


@pytest.mark.parametrize("case", list(CASES))
def test_a_bad_config_file_stops_the_workflow_at_parse(workflow_copy, tmp_path, case):
    text, message = CASES[case]
    (tmp_path / "bad.yaml").write_text(text)
    before = tree(workflow_copy)
    r = snakemake(workflow_copy, "-n", "--configfile", str(tmp_path / "bad.yaml"), "--config", "preset=smoke")
    assert r.returncode != 0
    assert message in r.stdout, r.stdout[-2000:]
    assert "Traceback" not in r.stdout
    assert job_counts(r.stdout) == {}
    assert tree(workflow_copy) == before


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
