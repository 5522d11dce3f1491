"""What every step shares: its settings fields (checked, with their defaults), ``--config-json`` and ``--out``."""

from __future__ import annotations

import json
from dataclasses import MISSING, field, fields
from pathlib import Path
from typing import Any

from edqd._validate import ConfigFileError


def setting(default: Any = None, allowed: str = "", ok: Any = None, factory: Any = None, convert: Any = None,
            lo: float | None = None, kind: type | None = None, hi: float | None = None) -> Any:
    """A field of a settings dataclass: its default, what is allowed (said in an error) and the check of it.

    ``ok(value) -> bool`` checks a value read from a settings file; ``convert`` turns a checked value into the
    field's (e.g. an int into a float). For a flag, ``kind`` (int or float), ``lo`` and ``hi`` say what the
    parser takes (edqd.cli): an int >= ``lo``, or a finite float > ``lo``, either at most ``hi``. ``factory``
    gives a default that is computed (and may import) only when it is needed.
    """
    meta = {"allowed": allowed, "ok": ok, "convert": convert, "lo": lo, "kind": kind, "hi": hi}
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


def default_of(cls: type, name: str) -> Any:
    """The default of field ``name`` of the settings dataclass ``cls`` (its factory's value, if it has one)."""
    f = next(f for f in fields(cls) if f.name == name)
    return f.default_factory() if f.default_factory is not MISSING else f.default


def checked_fields(cls: type, s: dict[str, Any]) -> dict[str, Any]:
    """The value of every checked field of ``cls`` in ``s`` (its default where absent); errors name the key.

    The fields are checked in their order, so that the first bad one is the one named.
    """
    out: dict[str, Any] = {}
    for f in fields(cls):
        if f.metadata.get("ok") is None:
            continue
        v = s[f.name] if f.name in s else default_of(cls, f.name)
        if not f.metadata["ok"](v):
            raise ConfigFileError(f"{f.name}: got {v!r}, allowed: {f.metadata['allowed']}")
        out[f.name] = f.metadata["convert"](v) if f.metadata["convert"] else v
    return out


def is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def config_json(text: str) -> object:
    """``--config-json``, parsed: inline JSON, or ``@FILE`` for JSON in a file (the workflow writes one per step)."""
    if text.startswith("@"):
        try:
            text = Path(text[1:]).read_text()
        except OSError as e:
            raise ConfigFileError(f"--config-json: cannot read {text[1:]} ({e.strerror or e})") from e
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigFileError(f"--config-json: not valid JSON ({e})") from e


def out_names(paths: list[Path], allowed: dict[str, tuple[str, ...]]) -> dict[str, Path]:
    """``--out`` files by stem; each stem must be one of ``allowed`` with one of its suffixes."""
    out: dict[str, Path] = {}
    for p in paths:
        if p.stem not in allowed or p.suffix not in allowed[p.stem]:
            names = sorted(f"{k}{x}" for k, v in allowed.items() for x in v)
            raise ValueError(f"--out: {p.name}: not a file this step writes; allowed names: {names}")
        out[p.stem] = p
    return out
