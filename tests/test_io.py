"""edqd._io, the writers under every output: atomic writes beside the target, the temporary files of killed
writers removed (never a live one's), .npz bytes that follow from the content alone, the files named when
unreadable, a zip bomb refused before it inflates, a failed write that names its file and leaves nothing.
Kills at every write, end to end: test_kill_resume.py."""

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
    npz_bytes,
    save_npz,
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


# --------------------------------------------------------------------------------------------------
# .npz files that would unpack to more than they should (issue 37, item 4)
# --------------------------------------------------------------------------------------------------


def _bomb(path, n_bytes: int, name: str = "a.npy") -> None:
    """An .npz whose one member is an honest uint8 array of ``n_bytes`` zeros: a few kB to MB on disk."""
    import io
    import zipfile

    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "|u1", "fortran_order": False, "shape": (n_bytes,)})
    info = zipfile.ZipInfo(name)
    info.compress_type = zipfile.ZIP_DEFLATED
    with zipfile.ZipFile(path, "w", compresslevel=1) as zf, zf.open(info, "w", force_zip64=True) as fh:
        fh.write(head.getvalue())
        chunk = bytes(1 << 24)
        for lo in range(0, n_bytes, len(chunk)):
            fh.write(chunk[: n_bytes - lo])


def test_a_zip_bomb_is_refused_before_it_inflates(tmp_path, monkeypatch):
    """The declared sizes are summed first: over the limit (1 GiB, or EDQD_MAX_NPZ_MB) nothing is inflated."""
    import resource

    from edqd._io import max_npz_bytes

    monkeypatch.delenv("EDQD_MAX_NPZ_MB", raising=False)
    assert max_npz_bytes() == 1 << 30
    bomb = tmp_path / "run.npz"
    _bomb(bomb, 200 << 20)  # 200 MiB of zeros in about 200 kB
    assert bomb.stat().st_size < 1 << 20
    monkeypatch.setenv("EDQD_MAX_NPZ_MB", "100")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(RunFileError, match=r"run\.npz: its arrays unpack to 200\.0 MiB, more than the limit of 100 "
                                           r"MiB .*EDQD_MAX_NPZ_MB"):
        load_npz(bomb)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss < 50_000  # kB: nothing was inflated
    small = tmp_path / "small.npz"
    _bomb(small, 2 << 20)
    monkeypatch.setenv("EDQD_MAX_NPZ_MB", "1")
    with pytest.raises(RunFileError, match=r"small\.npz: its arrays unpack to 2\.0 MiB, more than the limit of 1 MiB"):
        load_npz(small)
    monkeypatch.setenv("EDQD_MAX_NPZ_MB", "3")
    assert load_npz(small)["a"].shape == (2 << 20,)
    monkeypatch.setenv("EDQD_MAX_NPZ_MB", "lots")
    with pytest.raises(ValueError, match=r"EDQD_MAX_NPZ_MB: got 'lots', allowed: an integer >= 1"):
        load_npz(small)


def test_an_array_that_declares_more_than_its_member_holds_is_refused(tmp_path):
    """The .npy header is read before any allocation: a shape of 10**12 elements in a small member is refused."""
    import io
    import zipfile

    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)})
    with zipfile.ZipFile(tmp_path / "liar.npz", "w") as zf:
        zf.writestr("a.npy", head.getvalue() + bytes(64))
    with pytest.raises(RunFileError, match=r"liar\.npz: unreadable or truncated: member 'a\.npy': ValueError: an "
                                           r"array of shape \(1000000000000,\) .* in a member of \d+ bytes"):
        load_npz(tmp_path / "liar.npz")


def test_an_npz_holding_a_pickle_is_refused_without_unpickling(tmp_path):
    import io
    import zipfile

    body = io.BytesIO()
    np.lib.format.write_array(body, np.array([_Boom()], dtype=object), allow_pickle=True)
    with zipfile.ZipFile(tmp_path / "obj.npz", "w") as zf:
        zf.writestr("a.npy", body.getvalue())
    with pytest.raises(RunFileError, match=r"obj\.npz: .*member 'a\.npy'.*Python objects"):
        load_npz(tmp_path / "obj.npz")
    assert not (tmp_path / "pwned").exists()


class _Boom:
    def __reduce__(self):
        return (os.system, ("touch pwned",))


# --------------------------------------------------------------------------------------------------
# failed writes (issue 37, item 6)
# --------------------------------------------------------------------------------------------------


def test_a_failed_write_removes_its_temporary_file_and_names_the_destination(tmp_path):
    import errno

    from edqd._io import atomic_write_with

    target = tmp_path / "run.npz"
    target.write_bytes(b"before")

    def full(fh):
        fh.write(b"half of it")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError, match=rf"\[Errno 28\] {target}: not written \(No space left on device\)") as e:
        atomic_write_with(target, full)
    assert e.value.errno == errno.ENOSPC
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]  # no temporary file holds the space
    assert target.read_bytes() == b"before"


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_sigterm_or_sigint_during_a_write_leaves_no_temporary_file(tmp_path, sig):
    """In a forked child the signal arrives in the middle of a write: the child ends by it, its file is gone."""
    import signal
    import time

    from edqd._io import atomic_write_with

    signum = getattr(signal, sig)
    pid = os.fork()
    if pid == 0:
        try:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            signal.signal(signal.SIGINT, signal.default_int_handler)

            def slow(fh):
                fh.write(b"x" * 1000)
                fh.flush()
                (tmp_path / "started").touch()
                os.kill(os.getpid(), signum)
                time.sleep(5)

            atomic_write_with(tmp_path / "out.bin", slow)
        except KeyboardInterrupt:
            os._exit(130)
        finally:
            os._exit(99)
    _, status = os.waitpid(pid, 0)
    assert (tmp_path / "started").exists()
    if sig == "SIGTERM":
        assert os.WIFSIGNALED(status)
        assert os.WTERMSIG(status) == signal.SIGTERM  # it still dies by the signal
    else:
        assert os.waitstatus_to_exitcode(status) == 130
    assert sorted(p.name for p in tmp_path.iterdir()) == ["started"]
