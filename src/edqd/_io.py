"""Files that are the same bytes for the same content, written so that a killed job leaves no half file."""

from __future__ import annotations

import io
import os
import pickle
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

_EPOCH = (1980, 1, 1, 0, 0, 0)  # fixed zip timestamps: identical runs give identical bytes


class RunFileError(RuntimeError):
    """A run file is missing, truncated or corrupt; the message names it."""


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_out_dir(path: Path | str, name: str = "--out") -> Path:
    """``path`` as a directory that can be created or written to, else a ValueError naming ``name``.

    Checked before any work: a run that fails at its first checkpoint has lost that time.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{name}: got {str(path)!r}, allowed: a directory (that is a file)")
    return _check_writable(path, name, "a directory")


def check_out_file(path: Path | str, name: str = "--out") -> Path:
    """``path`` as a file that can be written (not a directory, in a writable one), else a ValueError."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{name}: got {str(path)!r}, allowed: a file name (that is a directory)")
    return _check_writable(path.parent if str(path.parent) else Path("."), name, "a file", shown=path)


def _check_writable(path: Path, name: str, what: str, shown: Path | None = None) -> Path:
    shown = path if shown is None else shown
    base = _nearest_existing(path.absolute())
    if not base.is_dir():
        raise ValueError(f"{name}: got {str(shown)!r}, allowed: {what} in a directory ({base} is a file)")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ValueError(f"{name}: got {str(shown)!r}, allowed: {what} where this user may write ({base} is "
                         "not writable)")
    return shown


def tmp_name(path: Path, pid: int | None = None) -> Path:
    """The temporary file beside ``path`` that ``atomic_write_bytes`` of process ``pid`` writes first."""
    return path.with_name(f".{path.name}.tmp{os.getpid() if pid is None else pid}")


def remove_stale_tmp(path: Path) -> list[Path]:
    """Remove the temporary files of ``path`` left by killed writers (not by a live process); return them."""
    removed = []
    for tmp in path.parent.glob(f".{path.name}.tmp*"):
        pid = tmp.name.removeprefix(f".{path.name}.tmp")
        if pid.isdigit() and int(pid) != os.getpid() and _alive(int(pid)):
            continue  # another process is writing it now
        tmp.unlink(missing_ok=True)
        removed.append(tmp)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, under another user
        return True
    return True


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``."""
    atomic_write_with(path, lambda fh: fh.write(data))


def atomic_write_with(path: Path | str, write: Callable[[BinaryIO], object]) -> None:
    """``write(fh)`` into a temporary file beside ``path``, then rename it over ``path``.

    For large outputs written as they are made (a checkpoint's pickle), so that they need no copy in memory.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = tmp_name(path)
    test_exit = _test_exit_point(path)
    with open(tmp, "wb") as fh:
        write(fh)
        fh.flush()
        os.fsync(fh.fileno())
    if test_exit == "tmp":
        os._exit(TEST_EXIT_STATUS)
    os.replace(tmp, path)
    if test_exit == "done":
        os._exit(TEST_EXIT_STATUS)


# Tests only (tests/test_kill_resume.py): EDQD_TEST_EXIT=NAME:N:WHEN ends the process at once, as kill -9
# would (no cleanup, no exception), at its N-th write of a file called NAME: WHEN "tmp" once the temporary
# file is written and before the rename (a kill during the write), "done" just after the rename.
TEST_EXIT_STATUS = 86
_writes: dict[str, int] = {}


def _test_exit_point(path: Path) -> str | None:
    spec = os.environ.get("EDQD_TEST_EXIT")
    if not spec:
        return None
    name, n, when = spec.split(":")
    if path.name != name:
        return None
    _writes[name] = _writes.get(name, 0) + 1
    return when if _writes[name] == int(n) else None


def npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """A compressed .npz archive (readable by ``np.load``) with fixed timestamps and key order."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            body = io.BytesIO()
            np.lib.format.write_array(body, np.asarray(arrays[name]), allow_pickle=False)
            zf.writestr(info, body.getvalue())
    return buf.getvalue()


def save_npz(path: Path | str, arrays: dict[str, np.ndarray]) -> None:
    atomic_write_bytes(path, npz_bytes(arrays))


def load_npz(path: Path | str, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """All arrays of an .npz file; a RunFileError names the file if it is unreadable or lacks a key."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing") from None
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as e:
        raise RunFileError(f"{path}: unreadable or truncated ({e})") from e
    missing = [k for k in required if k not in out]
    if missing:
        raise RunFileError(f"{path}: lacks {missing}; rerun the job that writes it")
    return out


def pickle_bytes(obj: Any) -> bytes:
    """``obj`` pickled so that the bytes follow from its content alone, not from which objects it shares.

    The pickle memo writes an object met twice (a string, a dtype) once and refers back to it, so equal
    content that shares differently pickles differently: a resumed run's history rows have keys unpickled
    from its checkpoint, an uninterrupted run's share the literals of one function. Fast mode keeps no memo
    (about 2 % larger; the state holds no reference cycles, which fast mode cannot write).
    """
    buf = io.BytesIO()
    _dump_pickle(buf, obj)
    return buf.getvalue()


def _dump_pickle(fh: BinaryIO, obj: Any) -> None:
    p = pickle.Pickler(fh, protocol=pickle.HIGHEST_PROTOCOL)
    p.fast = True
    p.dump(obj)


def save_pickle(path: Path | str, obj: Any) -> None:
    """``obj`` as ``pickle_bytes`` writes it, into ``path`` atomically, pickled straight into the file.

    Not via the bytes in memory: an EDQD-M2 checkpoint is about 18 MB, and its bytes and their copy out of the
    buffer raised a run's peak RSS by about 35 MB.
    """
    atomic_write_with(path, lambda fh: _dump_pickle(fh, obj))


def load_pickle(path: Path | str) -> Any:
    with open(path, "rb") as fh:
        return pickle.load(fh)
