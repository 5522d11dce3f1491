"""Files that are the same bytes for the same content, written so that a killed job leaves no half file."""

from __future__ import annotations

import io
import math
import os
import signal
import threading
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

import numpy as np

_EPOCH = (1980, 1, 1, 0, 0, 0)  # fixed zip timestamps: identical runs give identical bytes


class RunFileError(RuntimeError):
    """A run file is missing, truncated or corrupt; the message names it."""


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


NAME_MAX = 255
"""The longest file name (one path component) Linux file systems take, in bytes."""


def _check_path_text(path: Path | str, name: str) -> Path:
    """Refuse an empty path (``Path("")`` is the current directory) and a component the system cannot hold."""
    if str(path).strip() == "":
        raise ValueError(f"{name}: got {str(path)!r}, allowed: a path (an empty one would write into the current "
                         "directory; write . for that)")
    for part in Path(path).parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise ValueError(f"{name}: a path component of {len(os.fsencode(part))} bytes ({part[:40]!r}...), "
                             f"allowed: at most {NAME_MAX}")
    return Path(path)


def check_out_dir(path: Path | str, name: str = "--out") -> Path:
    """``path`` as a directory that can be created or written to, else a ValueError naming ``name``.

    Checked before any work: a run that fails at its first checkpoint has lost that time.
    """
    path = _check_path_text(path, name)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{name}: got {str(path)!r}, allowed: a directory (that is a file)")
    return _check_writable(path, name, "a directory")


def check_out_file(path: Path | str, name: str = "--out") -> Path:
    """``path`` as a file that can be written (not a directory, in a writable one), else a ValueError."""
    path = _check_path_text(path, name)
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

    A write that fails (a full disk, SIGINT, SIGTERM: see ``terminate_as_exception``) removes its temporary
    file, so that it holds no space, and an OSError names ``path``, the destination.
    """
    path = Path(path)
    tmp = tmp_name(path)
    test_exit = _test_exit_point(path)
    with terminate_as_exception():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(tmp, "wb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
            if test_exit == "tmp":
                os._exit(TEST_EXIT_STATUS)
            os.replace(tmp, path)
        except BaseException as e:
            tmp.unlink(missing_ok=True)
            if isinstance(e, OSError) and str(path) not in str(e):
                raise OSError(e.errno, f"{path}: not written ({e.strerror or e}); nothing of it is left") from e
            raise
    if test_exit == "done":
        os._exit(TEST_EXIT_STATUS)


class Terminated(BaseException):
    """SIGTERM, raised as an exception (``terminate_as_exception``) so that cleanups run; not an error."""


@contextmanager
def terminate_as_exception() -> Iterator[None]:
    """Within it SIGTERM raises ``Terminated``; when that leaves the block the process ends by SIGTERM after all.

    SIGTERM's default action ends the process at once, and a write under way leaves its temporary file (and a
    run its lock file). With this the cleanups (``finally``, ``except BaseException``) run first, then the
    process dies by the signal as it would have (its status says so). Only in the main thread, and only where
    SIGTERM has its default action: a handler that someone else installed is left alone, and nested uses are
    one.
    """
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGTERM) != signal.SIG_DFL:
        yield
        return

    def handler(signum: int, frame: object) -> None:
        raise Terminated(f"signal {signum}")

    signal.signal(signal.SIGTERM, handler)
    try:
        yield
    except Terminated:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        raise  # reached only if the signal is blocked
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


class DeferredSignals:
    """SIGINT and SIGTERM received within ``deferred_signals``, raised by ``check()`` at the caller's safe points."""

    def __init__(self) -> None:
        self.pending: list[int] = []

    def note(self, signum: int, frame: object) -> None:
        self.pending.append(signum)

    def check(self) -> None:
        """Raise KeyboardInterrupt (SIGINT) or Terminated (SIGTERM) if one arrived since the block began."""
        if self.pending:
            signum = self.pending[0]
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            raise Terminated(f"signal {signum}")


@contextmanager
def deferred_signals() -> Iterator[DeferredSignals]:
    """Within it SIGINT and SIGTERM are noted, not raised, until the caller's ``check()`` at a safe point.

    A KeyboardInterrupt raised at an arbitrary point can land inside the call of a Numba kernel that takes a
    NumPy Generator, and there it crashed the process (SIGSEGV, about one SIGINT in six during `edqd run`),
    with a write's temporary file left behind. Raised at a safe point instead (between generations), the
    cleanups run; SIGTERM then still ends the process by the signal (``terminate_as_exception``). Only in the
    main thread, and only for a signal whose handler is Python's default.
    """
    box = DeferredSignals()
    if threading.current_thread() is not threading.main_thread():
        yield box
        return
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    taken = [s for s, h in old.items() if h in (signal.SIG_DFL, signal.default_int_handler)]
    for s in taken:
        signal.signal(s, box.note)
    try:
        yield box
    except Terminated:
        for s in taken:
            signal.signal(s, old[s])
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        raise  # reached only if the signal is blocked
    finally:
        for s in taken:
            signal.signal(s, old[s])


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


MAX_NPZ_MB_DEFAULT = 1024
"""The most an .npz file may unpack to, in MiB, unless ``EDQD_MAX_NPZ_MB`` says otherwise.

A run state of the paper's 200 robots unpacks to about 60 MB at most (every map cell filled), run.npz to about
3 MB; a zip bomb of a few MB would unpack to GiB (issue 37).
"""


def max_npz_bytes() -> int:
    """The limit on what one .npz may unpack to: ``EDQD_MAX_NPZ_MB`` MiB, else ``MAX_NPZ_MB_DEFAULT``."""
    raw = os.environ.get("EDQD_MAX_NPZ_MB", "")
    if not raw:
        return MAX_NPZ_MB_DEFAULT << 20
    try:
        mb = int(raw)
    except ValueError:
        mb = 0
    if mb < 1:
        raise ValueError(f"EDQD_MAX_NPZ_MB: got {raw!r}, allowed: an integer >= 1 (MiB)")
    return mb << 20


def _read_array_member(fh: BinaryIO, size: int) -> np.ndarray:
    """One .npy member, its declared shape checked against the member's declared size before any allocation."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
    elif version == (2, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
    else:
        raise ValueError(f"an .npy of format version {version}, allowed: 1.0, 2.0")
    if dtype.hasobject:
        raise ValueError("an array of Python objects (stored as a pickle)")
    nbytes = math.prod(shape) * dtype.itemsize
    if nbytes > size:
        raise ValueError(f"an array of shape {shape} and dtype {dtype} ({nbytes} bytes) in a member of {size} bytes")
    arr = np.empty(shape, dtype=dtype, order="F" if fortran else "C")
    buf = memoryview(arr.ravel(order="K").view(np.uint8)) if nbytes else memoryview(b"")
    got = 0
    while got < nbytes:
        n = fh.readinto(buf[got:])
        if not n:
            raise EOFError(f"its data ends after {got} of {nbytes} bytes")
        got += n
    if fh.read(1):  # also reaches the member's end, where zipfile checks its CRC
        raise ValueError("data beyond its array")
    return arr


def read_npz_members(path: Path | str, only: tuple[str, ...] | None = None,
                     max_bytes: int | None = None) -> dict[str, np.ndarray]:
    """The arrays of an .npz (all, or those named ``only``), never a pickle, never more than ``max_bytes`` unpacked.

    The zip's declared sizes are summed before anything is inflated, and each array's declared shape must fit in
    its member's declared size (zipfile never inflates a member beyond it), so a zip bomb costs nothing.

    Raises:
        FileNotFoundError: no such file.
        RunFileError: naming the file: not a zip, truncated, a pickled or oversized member, a duplicate key.
    """
    path = Path(path)
    limit = max_npz_bytes() if max_bytes is None else max_bytes
    try:
        zf = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as e:
        raise RunFileError(f"{path}: unreadable or truncated ({e})") from None
    with zf:
        infos = [i for i in zf.infolist() if only is None or i.filename.removesuffix(".npy") in only]
        total = sum(i.file_size for i in infos)
        if total > limit:
            raise RunFileError(f"{path}: its arrays unpack to {total / 2**20:.1f} MiB, more than the limit of "
                               f"{limit / 2**20:.0f} MiB (a damaged file, or a zip bomb?); EDQD_MAX_NPZ_MB=N "
                               "raises the limit for a file you trust")
        out: dict[str, np.ndarray] = {}
        for info in infos:
            key = info.filename.removesuffix(".npy")
            if key == info.filename or key in out:
                raise RunFileError(f"{path}: member {info.filename!r} is not one array of an .npz (a name without "
                                   ".npy, or twice)")
            try:
                with zf.open(info) as fh:
                    out[key] = _read_array_member(fh, info.file_size)
            except (zipfile.BadZipFile, ValueError, OSError, EOFError, zlib.error, NotImplementedError) as e:
                raise RunFileError(f"{path}: unreadable or truncated: member {info.filename!r}: "
                                   f"{type(e).__name__}: {e}") from None
    return out


def load_npz(path: Path | str, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """All arrays of an .npz file; a RunFileError names the file if it is unreadable or lacks a key."""
    path = Path(path)
    try:
        out = read_npz_members(path)
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing") from None
    missing = [k for k in required if k not in out]
    if missing:
        raise RunFileError(f"{path}: lacks {missing}; rerun the job that writes it")
    return out
