"""Files that are the same bytes for the same content, written so that a killed job leaves no half file."""

from __future__ import annotations

import io
import os
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

_EPOCH = (1980, 1, 1, 0, 0, 0)  # fixed zip timestamps: identical runs give identical bytes


class RunFileError(RuntimeError):
    """A run file is missing, truncated or corrupt; the message names it."""


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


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


def save_pickle(path: Path | str, obj: Any) -> None:
    atomic_write_bytes(path, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def load_pickle(path: Path | str) -> Any:
    with open(path, "rb") as fh:
        return pickle.load(fh)
