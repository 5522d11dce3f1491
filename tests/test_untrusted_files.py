"""Files a run reads back are not trusted (issue 37): hostile pickles, concurrent runs, damaged checkpoints,
truncated histories and a full disk, each through the real `edqd` command.

1. No code from data: a pickle that would run a command is planted at every place the project reads a run
   state from (``--out``'s checkpoint and final state under the old and the new names, ``animate --state``,
   ``battery``'s ``--run-dir``; the workflow's simulate job runs `edqd run --out`); the
   command never unpickles it, and says what to do in one line.
2. One writer per directory: a second `edqd run` into a directory another one holds fails at once naming the
   holder; two started together leave one run's files, whole.
5. A damaged checkpoint (a wrong shape, a missing key, a generation out of range, NaN genomes, indices out of
   range, truncated) is warned about and the run starts from generation 0, to the same bytes; a finished run is
   never touched. A truncated or garbage history.csv is found by its record (run.json) by every reader.
6. A full disk (a small tmpfs, as root) fails in one line naming the file and leaves no temporary file.
"""

from __future__ import annotations

import hashlib
import logging
import os
import pickle
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from edqd import cli
from edqd import run as run_module
from edqd._state import save_state
from edqd.config import RunConfig
from edqd.run import CHECKPOINT_FILE, FINAL_STATE_FILE, HISTORY_FILE, LOCK_FILE, RUN_FILE, Run

CFG = {"sim": {"n_robots": 6, "token_counts": [4, 4], "arena_radius": 60.0, "robot_init_area": [460, 460, 80, 80],
               "token_init_size": [120, 120]},
       "evo": {"dist_norm_radius": 60.0},
       "run": {"lifetime": 20, "generations": 5, "checkpoint_every": 2, "log_every": 1}}
# a run of --generations 100000 under this config checkpoints every second generation
RUN = ["--treatment", "EDQD-M2", "--seed", "0"]
OUTPUTS = (FINAL_STATE_FILE, HISTORY_FILE, "run.json", RUN_FILE, "authors.npz", "authors_history.csv")


class _Payload:
    """Unpickled, it would run a shell command that leaves a file: the proof that something ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def hostile_pickle(marker: Path) -> bytes:
    return pickle.dumps({"treatment": "EDQD-M2", "seed": 0, "payload": _Payload(marker)})


def md5s(d: Path) -> dict[str, str]:
    return {name: hashlib.md5((d / name).read_bytes()).hexdigest() for name in OUTPUTS}


@pytest.fixture(scope="module")
def setup(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """(the config file, a finished run's directory, its md5s)."""
    d = tmp_path_factory.mktemp("finished")
    cfg = d / "config.yaml"
    cfg.write_text(yaml.safe_dump(CFG))
    assert cli.main(["run", "--config", str(cfg), *RUN, "--out", str(d / "run")]) == 0
    return cfg, d / "run", md5s(d / "run")


def edqd(capsys, *args) -> tuple[int, str]:
    rc = cli.main([str(a) for a in args])
    return rc, capsys.readouterr().err


def copy_run(finished: Path, to: Path, names=OUTPUTS) -> Path:
    to.mkdir(parents=True)
    for name in names:
        shutil.copy2(finished / name, to / name)
    return to


# --------------------------------------------------------------------------------------------------
# 1. hostile pickles, wherever a run state is read
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["checkpoint.pkl", "final_state.pkl", FINAL_STATE_FILE])
def test_a_hostile_pickle_in_out_is_refused_unread(tmp_path, capsys, setup, name):
    """An old name or the new one: `edqd run` (and so the workflow's simulate job) refuses before any work."""
    cfg, _, _ = setup
    marker = tmp_path / "pwned"
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_bytes(hostile_pickle(marker))
    rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 2, err
    assert err.count("\n") == 1, err
    assert f"{name}" in err
    assert "no longer read (unpickling a file can run any code)" in err
    assert "remove" in err
    assert not marker.exists()
    assert sorted(p.name for p in out.iterdir()) == [name]  # left alone, no lock file left


def test_a_hostile_pickle_as_the_checkpoint_is_ignored_unread_and_replaced(tmp_path, capsys, caplog, setup):
    """At the new checkpoint's name it is lost time, as any unreadable checkpoint: warned about, replaced."""
    cfg, _, reference = setup
    marker = tmp_path / "pwned"
    out = tmp_path / "out"
    out.mkdir()
    (out / CHECKPOINT_FILE).write_bytes(hostile_pickle(marker))
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert not marker.exists()
    assert "no longer read" in caplog.text
    assert "starts from generation 0" in caplog.text
    assert md5s(out) == reference


def test_an_npz_state_with_a_pickled_member_is_refused_unread(tmp_path, capsys, setup):
    """An .npz can hold a pickle (an object array): never loaded, as final state or --state."""
    import io
    import zipfile

    cfg, finished, _ = setup
    marker = tmp_path / "pwned"
    body = io.BytesIO()
    np.lib.format.write_array(body, np.array([_Payload(marker)], dtype=object), allow_pickle=True)
    bad = io.BytesIO()
    with zipfile.ZipFile(bad, "w") as zf, zipfile.ZipFile(finished / FINAL_STATE_FILE) as good:
        for info in good.infolist():
            if info.filename != "sim/genome.npy":
                zf.writestr(info, good.read(info))
        zf.writestr("sim/genome.npy", body.getvalue())  # the genomes as a pickled object array
    out = copy_run(finished, tmp_path / "run")
    (out / FINAL_STATE_FILE).write_bytes(bad.getvalue())
    rc, err = edqd(capsys, "animate", "--config", cfg, *RUN, "--state", out / FINAL_STATE_FILE,
                   "--out", tmp_path / "a.gif")
    assert rc == 2, err
    assert "final_state.npz" in err
    assert not marker.exists()


@pytest.mark.parametrize("command", ["animate", "battery"])
def test_a_hostile_pickle_as_a_final_state_is_refused_unread(tmp_path, capsys, setup, command):
    cfg, finished, _ = setup
    marker = tmp_path / "pwned"
    run_dir = copy_run(finished, tmp_path / "run")
    (run_dir / FINAL_STATE_FILE).write_bytes(hostile_pickle(marker))
    args = {"animate": ["--state", run_dir / FINAL_STATE_FILE, "--out", tmp_path / "a.gif"],
            "battery": ["--run-dir", run_dir, "--generations", "2", "--change", "vanish-green",
                        "--out", tmp_path / "x"]}
    t0 = time.perf_counter()
    rc, err = edqd(capsys, command, "--config", cfg, *RUN, *args[command])
    assert rc == 2, err
    assert err.count("\n") == 1, err
    assert f"{run_dir / FINAL_STATE_FILE}: a pickled run state" in err
    assert not marker.exists()
    assert not (tmp_path / "x").exists()
    assert time.perf_counter() - t0 < 5  # before the library's evaluation


# --------------------------------------------------------------------------------------------------
# 2. one writer per run directory
# --------------------------------------------------------------------------------------------------


def test_a_run_into_a_directory_another_holds_fails_at_once_naming_the_holder(tmp_path, capsys, setup):
    cfg, _, _ = setup
    out = tmp_path / "out"
    out.mkdir()
    this = ("EDQD-R", 0, RunConfig.from_dict(CFG).digest())
    with run_module.locked(out, this):
        t0 = time.perf_counter()
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
        assert time.perf_counter() - t0 < 2
        assert (out / LOCK_FILE).exists()
    assert rc == 2, err
    assert err.count("\n") == 1, err
    assert f"another `edqd run` is writing it (pid {os.getpid()} on host " in err
    assert "EDQD-R seed 0" in err
    assert "wait for it to end, or choose another --out" in err
    assert sorted(p.name for p in out.iterdir()) == []  # the holder's lock went with it


def test_two_runs_started_together_leave_one_whole_run(tmp_path, setup):
    """The issue's case: EDQD-M2 and EDQD-R into one --out, 0 to 0.3 s apart. One finishes; the other fails."""
    cfg, _, _ = setup
    out = tmp_path / "out"
    procs = []
    for treatment in ("EDQD-M2", "EDQD-R"):
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "edqd.cli", "run", "--config", str(cfg), "--treatment", treatment, "--seed", "0",
             "--generations", "40", "--out", str(out)], stderr=subprocess.PIPE, text=True))
        time.sleep(0.15)
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]
    codes = sorted(rc for rc, _ in results)
    assert codes == [0, 2], results
    loser = next(err for rc, err in results if rc == 2)
    assert "another `edqd run` is writing it (pid " in loser or "not of EDQD-" in loser, loser
    winner = next(i for i, (rc, _) in enumerate(results) if rc == 0)
    rec = run_module.read_run(out / RUN_FILE)
    assert rec.treatment == ("EDQD-M2", "EDQD-R")[winner]
    assert rec.generations == 40
    run_module.check_history(out / HISTORY_FILE)
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUTS)


# --------------------------------------------------------------------------------------------------
# 5. damaged checkpoints and histories
# --------------------------------------------------------------------------------------------------


def _state_after(generations: int) -> dict:
    r = Run(RunConfig.from_dict(CFG), "EDQD-M2", 0)
    for _ in range(generations):
        r.step_generation()
    return r.state_dict()


def _damage(d: dict, how: str) -> None:
    if how == "shape":
        d["sim"]["genome"] = d["sim"]["genome"][:, :10]
    elif how == "missing key":
        del d["rng"]
    elif how == "generation":
        d["generation"] = 1_000_000
    elif how == "NaN genomes":
        d["sim"]["genome"][2, 5] = np.nan
    elif how == "contact index":
        d["contacts"]["receiver"] = d["contacts"]["receiver"] + 100
    elif how == "map index":
        d["maps"]["index"] = d["maps"]["index"] + 1000
    elif how == "dtype":
        d["sigma"] = d["sigma"].astype(np.float32)
    elif how == "history":
        d["history"] = d["history"][:-1]
    elif how == "rng":
        d["rng"]["order"]["bit_generator"] = "MT19937"


DAMAGE = {"shape": r"sim/genome: has shape \(6, 10\), allowed: \(6, 126\)",
          "missing key": r"/: lacks \['rng'\]",
          "generation": r"generation: got 1000000, allowed: 0 to 4",
          "NaN genomes": r"sim/genome: 1 values NaN or infinite, allowed: finite numbers",
          "contact index": r"contacts/receiver: values \d+ to \d+, allowed: 0 to 5",
          "map index": r"maps/index: values \d+ to \d+, allowed: 0 to \d+",
          "dtype": r"sigma: got float32 \(6,\), allowed: float64 with 1 axes",
          "history": r"history: 2 rows at generation 4, allowed: 3",
          "rng": r"rng/order: not a state of PCG64"}


@pytest.mark.parametrize("how", list(DAMAGE))
def test_a_damaged_checkpoint_is_warned_about_and_the_run_starts_again(tmp_path, capsys, caplog, setup, how):
    cfg, _, reference = setup
    out = tmp_path / "out"
    d = _state_after(4)
    _damage(d, how)
    save_state(out / CHECKPOINT_FILE, d)
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1, warnings
    assert f"{out / CHECKPOINT_FILE}: " in warnings[0]
    assert "damaged run state" in warnings[0]
    assert __import__("re").search(DAMAGE[how], warnings[0]), warnings[0]
    assert "starts from generation 0" in warnings[0]
    assert "resumed" not in caplog.text
    assert md5s(out) == reference
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUTS)


@pytest.mark.parametrize("how", ["truncated", "garbage"])
def test_an_unreadable_checkpoint_is_warned_about_and_the_run_starts_again(tmp_path, capsys, caplog, setup, how):
    cfg, _, reference = setup
    out = tmp_path / "out"
    save_state(out / CHECKPOINT_FILE, _state_after(2))
    data = (out / CHECKPOINT_FILE).read_bytes()
    (out / CHECKPOINT_FILE).write_bytes(data[: len(data) // 2] if how == "truncated" else os.urandom(len(data)))
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert "checkpoint.npz: unreadable or truncated" in caplog.text
    assert md5s(out) == reference


def test_a_damaged_checkpoint_beside_a_finished_run_changes_nothing(tmp_path, capsys, caplog, setup):
    cfg, finished, reference = setup
    out = copy_run(finished, tmp_path / "out")
    d = _state_after(4)
    _damage(d, "NaN genomes")
    save_state(out / CHECKPOINT_FILE, d)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.name != CHECKPOINT_FILE}
    with caplog.at_level(logging.INFO, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert "nothing to do" in caplog.text
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before  # finished outputs untouched
    assert md5s(out) == reference


def test_a_damaged_final_state_is_refused_naming_file_and_field(tmp_path, capsys, setup):
    cfg, finished, _ = setup
    run_dir = copy_run(finished, tmp_path / "run")
    d = _state_after(4)
    _damage(d, "NaN genomes")
    save_state(run_dir / FINAL_STATE_FILE, d)
    for command, args in (("animate", ["--state", run_dir / FINAL_STATE_FILE, "--out", tmp_path / "a.gif"]),
                          ("battery", ["--run-dir", run_dir, "--generations", "2", "--change", "vanish-red",
                                       "--out", tmp_path / "x"])):
        rc, err = edqd(capsys, command, "--config", cfg, *RUN, *args)
        assert rc == 2, err
        assert err.count("\n") == 1, err
        assert f"{run_dir / FINAL_STATE_FILE}: sim/genome: 1 values NaN or infinite" in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("how", ["truncated", "garbage", "a row less"])
def test_a_damaged_history_is_found_by_every_reader(tmp_path, capsys, caplog, setup, how):
    """`edqd run` makes the run again (the same bytes); battery and metrics refuse it in one line."""
    cfg, finished, reference = setup
    out = copy_run(finished, tmp_path / "out")
    data = (out / HISTORY_FILE).read_bytes()
    damaged = {"truncated": data[: len(data) // 2], "garbage": b"generation,active\n\x00\x01garbage\n",
               "a row less": data[: data.rstrip(b"\n").rindex(b"\n") + 1]}[how]
    (out / HISTORY_FILE).write_bytes(damaged)
    rc, err = edqd(capsys, "battery", "--config", cfg, *RUN, "--run-dir", out, "--generations", "2",
                   "--change", "vanish-red", "--out", tmp_path / "x")
    assert rc == 2, err
    assert f"{out / HISTORY_FILE}: damaged: " in err
    assert "but run.json records 5 rows" in err
    opt = tmp_path / "optimum.npz"
    assert edqd(capsys, "optimum", "--runs", out / RUN_FILE, "--out", opt)[0] == 0
    rc, err = edqd(capsys, "metrics", "--runs", out / RUN_FILE, "--histories", out / HISTORY_FILE, "--optimum", opt,
                   "--out", *[tmp_path / n for n in ("runs.csv", "n_occ_history.csv", "maps.npz", "localmaps.csv")])
    assert rc == 2, err
    assert f"{out / HISTORY_FILE}: damaged: " in err
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert "the run is made again" in caplog.text
    assert md5s(out) == reference


# --------------------------------------------------------------------------------------------------
# 6. a full disk
# --------------------------------------------------------------------------------------------------


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs at tmp_path/disk (needs root: `sudo python -m pytest tests/test_untrusted_files.py -k disk`)."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a small tmpfs needs root: run `sudo python -m pytest tests/test_untrusted_files.py "
                    "-k full_disk` to include it")
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)], capture_output=True, text=True,
                       check=False)
    if r.returncode != 0:
        pytest.skip(f"mount -t tmpfs failed here ({r.stderr.strip()}): run the test where root may mount, e.g. "
                    "a container started with --privileged or CAP_SYS_ADMIN")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


@pytest.mark.parametrize(("left", "fails"), [(8192, CHECKPOINT_FILE), (0, LOCK_FILE)],
                         ids=["the-checkpoint-does-not-fit", "nothing-fits"])
def test_a_full_disk_fails_in_one_line_naming_the_file_and_leaves_no_temporary_file(tmp_path, capsys, setup,
                                                                                    small_disk, left, fails):
    """8 kB left: the lock file fits, a checkpoint (about 20 kB) does not; nothing left: not even the lock's pid."""
    cfg, _, reference = setup
    filler = small_disk / "filler"
    out = small_disk / "out"
    out.mkdir()
    st = os.statvfs(small_disk)
    with open(filler, "wb") as fh:
        fh.write(bytes(st.f_bavail * st.f_frsize - left))
    rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 2, err
    assert err.count("\n") == 1, err
    assert f"[Errno 28] {out / fails}: " in err
    assert "(No space left on device)" in err
    assert sorted(p.name for p in out.iterdir()) == []  # no temporary file holds the space, no lock file
    filler.unlink()
    rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert md5s(out) == reference


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("after", [3, 4, 5])
def test_sigterm_or_sigint_leaves_no_temporary_or_lock_file(tmp_path, setup, sig, after):
    """A run stopped by the signal mid-run keeps only its checkpoint: no temporary file, no lock file; SIGTERM
    still ends it by the signal, SIGINT with status 130. Before the signals were deferred to the next generation
    (edqd._io.deferred_signals), about one SIGINT in six crashed the process (SIGSEGV) inside a kernel."""
    import signal

    cfg, _, _ = setup
    out = tmp_path / "out"
    # A shell's background job (`cmd &`, nohup) starts with SIGINT ignored, and a child keeps that: the run
    # would rightly not hear it. What is tested is edqd's handling, so the child starts with the default.
    p = subprocess.Popen([sys.executable, "-m", "edqd.cli", "run", "--config", str(cfg), *RUN, "--generations",
                          "100000", "--out", str(out)], stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        for line in p.stderr:
            if f"{after}/100000 generations run" in line:
                break
        p.send_signal(getattr(signal, sig))
        rc = p.wait(timeout=60)
    finally:  # a run that did not stop must not go on for 100000 generations after the test
        if p.poll() is None:
            p.kill()
            p.wait()
    assert rc == (-signal.SIGTERM if sig == "SIGTERM" else 130)
    assert not [q.name for q in out.iterdir() if q.name.startswith(".")]  # no .*.tmp<pid>, no .edqd-run.lock
    assert {q.name for q in out.iterdir()} <= {CHECKPOINT_FILE}


def test_a_record_of_another_run_is_refused_and_an_unreadable_one_remade(tmp_path, capsys, caplog, setup):
    cfg, finished, reference = setup
    out = copy_run(finished, tmp_path / "out", ("run.json",))
    rc, err = edqd(capsys, "run", "--config", cfg, "--treatment", "EDQD-R", "--seed", "0", "--out", out)
    assert rc == 2, err
    assert "holds run.json of EDQD-M2 seed 0" in err
    (out / "run.json").write_text("{garbage")
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        rc, err = edqd(capsys, "run", "--config", cfg, *RUN, "--out", out)
    assert rc == 0, err
    assert "run.json: unreadable" in caplog.text
    assert md5s(out) == reference
