"""edqd._io, the writers under every output: atomic writes beside the target, the temporary files of killed
writers removed (never a live one's), .npz and pickle bytes that follow from the content alone, and the files
named when unreadable. Kills at every write, end to end: test_kill_resume.py."""

from __future__ import annotations

import os

import numpy as np
import pytest

from edqd._io import (
    RunFileError,
    atomic_write_bytes,
    check_out_dir,
    check_out_file,
    load_npz,
    load_pickle,
    npz_bytes,
    pickle_bytes,
    save_npz,
    save_pickle,
    tmp_name,
)


def test_an_atomic_write_makes_the_folders_and_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "a" / "b" / "out.bin"
    atomic_write_bytes(target, b"one")
    atomic_write_bytes(target, b"two")
    assert target.read_bytes() == b"two"
    assert sorted(p.name for p in target.parent.iterdir()) == ["out.bin"]
    assert tmp_name(target).parent == target.parent
    assert tmp_name(target).name == f".out.bin.tmp{os.getpid()}"


def test_a_temporary_file_of_a_live_writer_is_left_alone(tmp_path):
    """Only writers that are gone leave stale files: one whose process runs (here: pytest's) is kept."""
    from edqd._io import remove_stale_tmp, tmp_name

    target = tmp_path / "run.npz"
    live = tmp_name(target, os.getppid())
    dead = tmp_name(target, 2**22 + 12345)  # above Linux's pid_max default of 2**22
    for p in (live, dead):
        p.write_bytes(b"x")
    assert remove_stale_tmp(target) == [dead]
    assert live.exists()


def test_npz_bytes_follow_from_the_arrays_alone_and_read_back(tmp_path):
    arrays = {"b": np.arange(5, dtype=np.int64), "a": np.eye(2, dtype=np.float32)}
    assert npz_bytes(arrays) == npz_bytes(dict(reversed(arrays.items())))  # key order and time do not matter
    save_npz(tmp_path / "x.npz", arrays)
    got = load_npz(tmp_path / "x.npz", required=("a", "b"))
    assert sorted(got) == ["a", "b"]
    np.testing.assert_array_equal(got["a"], arrays["a"])
    assert got["b"].dtype == np.int64


def test_an_npz_file_missing_truncated_or_lacking_a_key_is_named(tmp_path):
    with pytest.raises(RunFileError, match=r"nowhere\.npz: missing"):
        load_npz(tmp_path / "nowhere.npz")
    save_npz(tmp_path / "x.npz", {"a": np.zeros(3)})
    (tmp_path / "cut.npz").write_bytes((tmp_path / "x.npz").read_bytes()[:20])
    with pytest.raises(RunFileError, match=r"cut\.npz: unreadable or truncated"):
        load_npz(tmp_path / "cut.npz")
    with pytest.raises(RunFileError, match=r"x\.npz: lacks \['b'\]; rerun the job that writes it"):
        load_npz(tmp_path / "x.npz", required=("a", "b"))


def test_pickle_bytes_do_not_depend_on_what_the_object_shares(tmp_path):
    key = "".join(["fit", "ness"])  # equal to the literal, another object
    shared = [{"fitness": 1}, {"fitness": 2}]
    separate = [{"fitness": 1}, {key: 2}]
    assert pickle_bytes(shared) == pickle_bytes(separate)
    save_pickle(tmp_path / "s.pkl", shared)
    assert load_pickle(tmp_path / "s.pkl") == shared


def test_save_pickle_writes_the_bytes_of_pickle_bytes(tmp_path):
    """Pickled straight into the file (no copy in memory), a checkpoint is the same bytes as pickled in memory:
    large arrays (several pickle frames), strings shared or not, nested dicts."""
    rng = np.random.default_rng(0)
    key = "".join(["gen", "ome"])
    state = {"maps": {"entries": rng.integers(0, 2**32, (3000, 130), dtype=np.uint32), "index": np.arange(40_000)},
             "history": [{"genome": 1.5}, {key: 2.5}], "sim": {"opos": rng.random((500, 2))}, "seed": 3}
    save_pickle(tmp_path / "c.pkl", state)
    assert (tmp_path / "c.pkl").read_bytes() == pickle_bytes(state)
    back = load_pickle(tmp_path / "c.pkl")
    np.testing.assert_array_equal(back["maps"]["entries"], state["maps"]["entries"])
    assert back["history"] == state["history"]


def test_an_output_that_cannot_be_written_is_refused_naming_the_flag(tmp_path):
    (tmp_path / "file").write_text("mine")
    assert check_out_dir(tmp_path / "new" / "run") == tmp_path / "new" / "run"
    assert check_out_file(tmp_path / "a.png") == tmp_path / "a.png"
    with pytest.raises(ValueError, match=r"--run-dir: got .*, allowed: a directory \(that is a file\)"):
        check_out_dir(tmp_path / "file", "--run-dir")
    with pytest.raises(ValueError, match=r"--out: got .*, allowed: a directory in a directory \(.*file is a file\)"):
        check_out_dir(tmp_path / "file" / "run")
    with pytest.raises(ValueError, match=r"--out: got .*, allowed: a file name \(that is a directory\)"):
        check_out_file(tmp_path)
