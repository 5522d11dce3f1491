"""Run states (checkpoint.npz, final_state.npz) in a file format that cannot run code when it is read.

A run state was a pickle; loading a crafted pickle runs whatever it says (issue 37). Here a state is an .npz
archive written by ``edqd._io.npz_bytes`` (fixed timestamps and member order, so the same state gives the same
bytes) and read with ``allow_pickle=False``:

- every NumPy array of the nested state is one member, named by its path in the state (``sim/opos``,
  ``maps/entries``; list items by their index);
- everything else is one JSON member, ``__header__``: ``{"format": "edqd-run-state", "format_version": 1,
  "state": ...}``, the state with each array replaced by ``{"__edqd__": "array", "member": path}``. JSON holds
  dicts with string keys, lists, str, bool, None, ints of any size (the RNG states' 128-bit ints) and finite
  floats; a NumPy scalar is ``{"__edqd__": "scalar", "dtype": ..., "value": ...}``, a tuple
  ``{"__edqd__": "tuple", "items": [...]}``, a non-finite float ``{"__edqd__": "float", "value": "nan"}``, so
  that a state reads back with the types it was written with, and a resumed run writes the same bytes as an
  uninterrupted one.

Any nested dict of arrays is taken without code changes. Reading checks the archive before it inflates anything:
each member's declared size against ``MAX_STATE_BYTES`` in all and each array's declared shape against its
member's size, so a zip bomb is refused naming the file (``edqd._io.read_npz_members``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from edqd._io import RunFileError, atomic_write_bytes, npz_bytes, read_npz_members

STATE_FORMAT = "edqd-run-state"
STATE_FORMAT_VERSION = 1
HEADER = "__header__"
_TAG = "__edqd__"
MAX_HEADER_BYTES = 64 << 20
"""The JSON header's largest size: a run of 100,000 generations has a header of about 10 MB (its history)."""

PICKLE_ADVICE = ("a pickled run state of an edqd before issue 37, no longer read (unpickling a file can run any "
                 "code)")


class StateFormatError(ValueError):
    """A state that this format cannot hold (a dict with a non-string key, an object array); names the path."""


# ---------------------------------------------------------------------------------------------- writing
def _encode(value: Any, path: str, arrays: dict[str, np.ndarray]) -> Any:
    """``value`` as JSON-able data, its arrays moved into ``arrays`` under their path."""
    if isinstance(value, np.ndarray):
        if value.dtype.hasobject:
            raise StateFormatError(f"run state: {path or '/'} is an array of Python objects, which .npz holds only "
                                   "as a pickle")
        if path in arrays or path == HEADER:
            raise StateFormatError(f"run state: two arrays at the path {path!r} (a key holds '/')")
        arrays[path] = value
        return {_TAG: "array", "member": path}
    if isinstance(value, np.generic):
        if value.dtype.kind not in "biuf":
            return _encode(np.asarray(value), path, arrays)
        return {_TAG: "scalar", "dtype": value.dtype.str, "value": _encode(value.item(), path, arrays)}
    if isinstance(value, bool) or value is None or isinstance(value, str | int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else {_TAG: "float", "value": repr(value)}
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str) or k == _TAG:
                raise StateFormatError(f"run state: {path or '/'} has the key {k!r}, allowed: strings but {_TAG!r}")
            out[k] = _encode(v, f"{path}/{k}" if path else k, arrays)
        return out
    if isinstance(value, list | tuple):
        items = [_encode(v, f"{path}/{i}" if path else str(i), arrays) for i, v in enumerate(value)]
        return items if isinstance(value, list) else {_TAG: "tuple", "items": items}
    raise StateFormatError(f"run state: {path or '/'} is a {type(value).__name__}, allowed: arrays, dicts, lists, "
                           "tuples, str, int, float, bool, None")


def state_bytes(state: dict[str, Any]) -> bytes:
    """``state`` as the bytes of its .npz file: the same state (its values and types), the same bytes."""
    arrays: dict[str, np.ndarray] = {}
    tree = _encode(state, "", arrays)
    header = {"format": STATE_FORMAT, "format_version": STATE_FORMAT_VERSION, "state": tree}
    text = json.dumps(header, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return npz_bytes({**arrays, HEADER: np.frombuffer(text.encode(), np.uint8)})


def save_state(path: Path | str, state: dict[str, Any]) -> None:
    """Write ``state`` to ``path`` atomically (``state_bytes``)."""
    atomic_write_bytes(path, state_bytes(state))


# ---------------------------------------------------------------------------------------------- reading
def is_pickle(path: Path) -> bool:
    """Whether ``path`` starts as a pickle of protocol 2 or later does (read without unpickling it)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(2)
    except OSError:
        return False
    return len(head) == 2 and head[0] == 0x80 and 2 <= head[1] <= 5


def _refuse_pickle(path: Path) -> None:
    if is_pickle(path):
        raise RunFileError(f"{path}: {PICKLE_ADVICE}; make it again with this edqd (`edqd run` writes "
                           f"{path.stem}.npz), or remove it")


def read_header(path: Path | str) -> dict[str, Any]:
    """The state of ``path`` without its arrays (each is ``{"__edqd__": "array", ...}``): whose run it is, cheaply.

    Raises:
        FileNotFoundError: no such file.
        RunFileError: naming the file: a pickle of an older edqd, not a run state, another format version.
    """
    path = Path(path)
    _refuse_pickle(path)
    members = read_npz_members(path, only=(HEADER,), max_bytes=MAX_HEADER_BYTES)
    return _header(path, members)["state"]


def _header(path: Path, members: dict[str, np.ndarray]) -> dict[str, Any]:
    raw = members.get(HEADER)
    if raw is None or raw.dtype != np.uint8 or raw.ndim != 1:
        raise RunFileError(f"{path}: not a run state of `edqd run` (it has no {HEADER} member)")
    try:
        header = json.loads(raw.tobytes().decode())
    except (UnicodeDecodeError, ValueError, RecursionError) as e:
        raise RunFileError(f"{path}: its {HEADER} is not JSON ({type(e).__name__}: {e})") from None
    if not isinstance(header, dict) or header.get("format") != STATE_FORMAT or "state" not in header:
        raise RunFileError(f"{path}: not a run state of `edqd run` (its {HEADER} says format "
                           f"{header.get('format') if isinstance(header, dict) else None!r})")
    if header.get("format_version") != STATE_FORMAT_VERSION:
        raise RunFileError(f"{path}: a run state of format version {header.get('format_version')!r}, this edqd "
                           f"reads version {STATE_FORMAT_VERSION}: remove it, or use the edqd that wrote it")
    return header


def _decode(value: Any, members: dict[str, np.ndarray], path: Path, used: set[str]) -> Any:
    if isinstance(value, list):
        return [_decode(v, members, path, used) for v in value]
    if not isinstance(value, dict):
        return value
    tag = value.get(_TAG)
    if tag is None:
        return {k: _decode(v, members, path, used) for k, v in value.items()}
    try:
        if tag == "array":
            name = value["member"]
            if name == HEADER or name not in members:
                raise RunFileError(f"{path}: its header names the array {name!r}, which it lacks")
            used.add(name)
            return members[name]
        if tag == "scalar":
            dtype = np.dtype(value["dtype"])
            if dtype.kind not in "biuf":
                raise ValueError(f"dtype {dtype}")
            return dtype.type(_decode(value["value"], members, path, used))
        if tag == "tuple":
            return tuple(_decode(v, members, path, used) for v in value["items"])
        if tag == "float" and value["value"] in ("nan", "inf", "-inf"):
            return float(value["value"])
    except (KeyError, TypeError, ValueError, OverflowError) as e:
        raise RunFileError(f"{path}: a damaged {tag!r} entry in its header ({type(e).__name__}: {e})") from None
    raise RunFileError(f"{path}: an unknown entry {tag!r} in its header")


def load_state_file(path: Path | str, max_bytes: int | None = None) -> dict[str, Any]:
    """The state that ``save_state`` wrote to ``path``; nothing in the file is executed.

    Raises:
        FileNotFoundError: no such file.
        RunFileError: naming the file: a pickle, truncated or not an .npz, larger than the limit, a damaged header.
    """
    path = Path(path)
    _refuse_pickle(path)
    members = read_npz_members(path, max_bytes=max_bytes)
    header = _header(path, members)
    used: set[str] = set()
    try:
        state = _decode(header["state"], members, path, used)
    except RecursionError:
        raise RunFileError(f"{path}: its header is nested too deeply for a run state") from None
    extra = sorted(set(members) - used - {HEADER})
    if extra:
        raise RunFileError(f"{path}: holds arrays its header does not name: {extra[:5]}")
    if not isinstance(state, dict):
        raise RunFileError(f"{path}: not a run state of `edqd run` (its state is a {type(state).__name__})")
    return state


__all__ = ["STATE_FORMAT", "STATE_FORMAT_VERSION", "StateFormatError", "is_pickle", "load_state_file",
           "read_header", "save_state", "state_bytes"]
