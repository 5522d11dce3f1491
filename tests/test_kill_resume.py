"""A killed `edqd run` resumes to the same bytes as an uninterrupted run, final_state.pkl included.

Each case kills `edqd run` at chosen points as kill -9 would: ``EDQD_TEST_EXIT=NAME:N:WHEN`` (edqd._io)
ends the process at once at its N-th write of NAME, either during the write (temporary file written, not
yet renamed) or just after it. Then one more run into the same directory must end with every output
identical (md5) to the uninterrupted run's, and with no temporary file or checkpoint left behind.

The smoke preset runs as real `python -m edqd.cli` processes (its bytes are pinned, and one case kills it
three times); the matrix of kill points runs a tiny config in forked children of this process, which skip
the interpreter's start (seconds each) but run the same ``edqd.cli.main`` and die the same way.
"""

from __future__ import annotations

import hashlib
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from edqd import cli
from edqd._io import TEST_EXIT_STATUS

CONFIG_YAML = Path(__file__).resolve().parents[1] / "config.yaml"
SMOKE = ["run", "--config", str(CONFIG_YAML), "--preset", "smoke", "--treatment", "EDQD-M3", "--seed", "1"]
# 7 generations, checkpoints after 2, 4 and 6, final_state.pkl before the 7th
TINY = {"sim": {"n_robots": 6, "token_counts": [4, 4], "arena_radius": 60.0, "robot_init_area": [460, 460, 80, 80],
                "token_init_size": [120, 120]},
        "evo": {"dist_norm_radius": 60.0},
        "run": {"lifetime": 30, "generations": 7, "checkpoint_every": 2, "log_every": 1}}
OUTPUTS = ("final_state.pkl", "history.csv", "run.npz", "authors.npz", "authors_history.csv")

# md5 of the smoke run above, pinned: history.csv is that of commit d7f2ec1 (before issue 15); run.npz and
# final_state.pkl (its memo-free pickle, issue 15) are those of the map positions in double (issue 15, item 5:
# the same decisions, so the same history.csv; the positions take 8 bytes), final_state.pkl also with the radio
# contacts as sorted lists instead of n x n matrices (issue 10; the same contacts), and with the neighbour grid as
# slots sorted by cell instead of linked lists (issue 10; the same cells in the same order). Only a deliberate
# change of the results may change them; then update them here, and say so. final_state.pkl changed once more,
# and authors.npz and authors_history.csv are new, with the authors' measurements (issue 33 item 1): the state
# holds the run-global elite map and the eog record; run.npz and history.csv are unchanged.
PINNED = {"run.npz": "82ad20257833ea795fc03790e5a15c7a", "history.csv": "68a54f1c922eb774d9b49459fd4e37c3",
          "final_state.pkl": "ad7bc7b000cc6c72d10feca932df2d7c", "authors.npz": "a53ac803d559136ed551cbfb931b92d4",
          "authors_history.csv": "a45cec8f3f01399c4e4b86367b3d4afb"}


def edqd(out: Path, exit_at: str | None = None) -> tuple[int, str]:
    """The smoke run as a real process: (exit status, stderr)."""
    env = {k: v for k, v in os.environ.items() if k != "EDQD_TEST_EXIT"}
    if exit_at:
        env["EDQD_TEST_EXIT"] = exit_at
    r = subprocess.run([sys.executable, "-m", "edqd.cli", *SMOKE, "--out", str(out)], env=env,
                       capture_output=True, text=True, timeout=300, check=False)
    return r.returncode, r.stderr


def forked(args: list[str], log: Path, exit_at: str | None = None) -> tuple[int, str]:
    """``edqd ARGS`` in a forked child: (exit status, stderr)."""
    pid = os.fork()
    if pid == 0:  # the child: its own stderr and logging, then edqd; never returns into pytest
        code = 99
        try:
            if exit_at:
                os.environ["EDQD_TEST_EXIT"] = exit_at
            else:
                os.environ.pop("EDQD_TEST_EXIT", None)
            sys.stderr = open(log, "w", buffering=1)
            logging.root.handlers.clear()
            code = cli.main(args)
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), log.read_text()


def md5s(d: Path) -> dict[str, str]:
    return {name: hashlib.md5((d / name).read_bytes()).hexdigest() for name in OUTPUTS}


@pytest.fixture(scope="module")
def smoke_reference(tmp_path_factory) -> dict[str, str]:
    out = tmp_path_factory.mktemp("uninterrupted")
    rc, err = edqd(out)
    assert rc == 0, err
    return md5s(out)


def test_the_smoke_run_has_its_pinned_bytes(smoke_reference):
    assert smoke_reference == PINNED


def test_a_smoke_run_killed_three_times_resumes_to_identical_bytes(tmp_path, smoke_reference):
    for spec in ("checkpoint.pkl:2:done", "checkpoint.pkl:1:tmp", "final_state.pkl:1:tmp"):
        rc, err = edqd(tmp_path, spec)
        assert rc == TEST_EXIT_STATUS, err
    assert list(tmp_path.glob(".final_state.pkl.tmp*"))
    rc, err = edqd(tmp_path)
    assert rc == 0, err
    assert "resumed EDQD-M3 seed 1" in err
    assert md5s(tmp_path) == smoke_reference
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(OUTPUTS)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> tuple[list[str], dict[str, str]]:
    """The arguments of a tiny run and the md5s of its uninterrupted outputs."""
    d = tmp_path_factory.mktemp("tiny")
    (d / "config.yaml").write_text(yaml.safe_dump(TINY))
    args = ["run", "--config", str(d / "config.yaml"), "--treatment", "EDQD-M2", "--seed", "3"]
    assert cli.main([*args, "--out", str(d / "out")]) == 0  # here, so that the children inherit the kernels
    return args, md5s(d / "out")


@pytest.mark.parametrize("kills", [
    ["checkpoint.pkl:1:tmp"],  # during the first checkpoint: nothing to resume from
    ["checkpoint.pkl:1:done"],  # just after a checkpoint
    ["checkpoint.pkl:2:done"],
    ["checkpoint.pkl:3:tmp"],  # during a checkpoint, an older one on disk
    ["checkpoint.pkl:3:done"],
    ["final_state.pkl:1:tmp"],
    ["final_state.pkl:1:done"],
    ["history.csv:1:tmp"],
    ["history.csv:1:done"],  # history.csv written, run.npz not
    ["run.npz:1:tmp"],
    ["run.npz:1:done"],  # finished but for removing the checkpoint
    ["checkpoint.pkl:1:done", "checkpoint.pkl:2:tmp", "history.csv:1:done"],  # killed three times
], ids=lambda kills: "+".join(kills))
def test_a_killed_run_resumes_to_identical_bytes(tmp_path, tiny, kills):
    args, reference = tiny
    out = tmp_path / "out"
    for spec in kills:
        rc, err = forked([*args, "--out", str(out)], tmp_path / "log", spec)
        assert rc == TEST_EXIT_STATUS, err  # it died where it was meant to
        name, _, when = spec.split(":")
        if when == "tmp":
            assert list(out.glob(f".{name}.tmp*")), "the killed write should leave its temporary file"
    rc, err = forked([*args, "--out", str(out)], tmp_path / "log")
    assert rc == 0, err
    if kills[-1] == "run.npz:1:done":
        assert "nothing to do" in err
    elif kills[-1] != "checkpoint.pkl:1:tmp":
        assert "resumed EDQD-M2 seed 3" in err
    assert md5s(out) == reference
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUTS)  # no temporary file, no checkpoint


