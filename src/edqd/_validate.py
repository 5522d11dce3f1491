"""Type checks for the config dataclasses: a wrong type names the field, the value and what is allowed.

Each dataclass field's annotation (a string under ``from __future__ import annotations``) says what
is allowed: ``int``, ``float`` (an int is accepted and stored as float), ``bool``, ``str``,
``X | None`` and tuples such as ``tuple[float, float]`` or ``tuple[float, ...]`` (a YAML list is
accepted and stored as a tuple).

Every ``float`` must be finite: YAML's ``.inf`` and ``.nan`` (JSON's ``Infinity``, ``NaN``) pass range
checks such as ``> 0`` and fail only deep in a run, so they are refused here, for every field at once.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import fields
from typing import Any

_NUMBER = (int, float)
MAX_LIFETIME = 1_000_000
"""Iterations per generation (the paper: 800); also the most iterations a picture's run may take."""
MAX_GENERATIONS = 1_000_000
"""Generations of one run or of evolution after a change (the paper: 1000; a million full-size generations take
years on one core). Here, not in edqd.config, so that the command's parser reads it without the simulator."""
SHORT = 60
"""The most characters of a value an error message quotes (a value may be a list of a million numbers)."""


def short(v: Any, limit: int = SHORT) -> str:
    """``repr(v)``, cut to ``limit`` characters with a note of the full length, for error messages."""
    if isinstance(v, list | tuple | dict | set) and len(v) > limit:  # no repr of a huge container at all
        return f"<{type(v).__name__} of {len(v)} items>"
    r = repr(v)
    return r if len(r) <= limit else f"{r[:limit]}... ({len(r)} characters)"


class ConfigError(ValueError):
    """A config value (or the config file) is missing, of the wrong type or out of range.

    The message names the field, the value and what is allowed. The one error class of every config check (sim,
    evo, run, the workflow's, the steps'), so that a caller catches one class; defined here, with the type checks,
    so that the analysis steps raise it without importing the simulator and evolution. Re-exported under the names
    callers knew: edqd.sim.ConfigError, edqd.evo.EvoConfigError, edqd.config.ConfigFileError,
    edqd.workflow.WorkflowConfigError.
    """


ConfigFileError = ConfigError
"""The same class, under the name of the config file's checks (edqd.config, edqd._yaml, the steps)."""


def field_check(obj: Any, section: str) -> Callable[[bool, str, str], None]:
    """``need(ok, name, allowed)``: raise ConfigError ``SECTION.NAME: got VALUE, allowed: ALLOWED`` unless ``ok``.

    The range checks of every config dataclass word their errors alike, with the field's value as stored.
    """

    def need(ok: bool, name: str, allowed: str) -> None:
        if not ok:
            raise ConfigError(f"{section}.{name}: got {short(getattr(obj, name))}, allowed: {allowed}")

    return need


def _is(kind: str, v: Any) -> bool:
    if kind == "int":
        return isinstance(v, int) and not isinstance(v, bool)
    if kind == "float":
        return isinstance(v, _NUMBER) and not isinstance(v, bool) and _finite(v)
    if kind == "bool":
        return isinstance(v, bool)
    if kind == "str":
        return isinstance(v, str)
    raise AssertionError(kind)


def _finite(v: int | float) -> bool:
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an int beyond the float range
        return False


def _convert(ann: str, v: Any) -> tuple[bool, Any]:
    """(ok, value converted to the field's type)."""
    ann = ann.strip()
    if ann.endswith("| None"):
        if v is None:
            return True, None
        return _convert(ann[: -len("| None")], v)
    m = re.fullmatch(r"tuple\[(.*)\]", ann)
    if m:
        if not isinstance(v, list | tuple):
            return False, v
        inner = [p.strip() for p in _split(m.group(1))]
        if len(inner) == 2 and inner[1] == "...":
            inner = [inner[0]] * len(v)
        if len(inner) != len(v):
            return False, v
        out = []
        for a, x in zip(inner, v, strict=True):
            ok, x = _convert(a, x)
            if not ok:
                return False, v
            out.append(x)
        return True, tuple(out)
    if not _is(ann, v):
        return False, v
    return True, float(v) if ann == "float" else v


def _split(s: str) -> list[str]:
    """Split a type list at top-level commas."""
    parts, depth, cur = [], 0, ""
    for ch in s:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    return parts


_PLURAL = {"int": "integers", "float": "finite numbers", "bool": "true/false values", "str": "strings"}
_WORDS = {"int": "an integer", "float": "a finite number", "bool": "true or false", "str": "a string"}


def describe(ann: str) -> str:
    """The annotation in words, for error messages."""
    ann = ann.strip()
    if ann.endswith("| None"):
        return f"{describe(ann[: -len('| None')])} or null"
    m = re.fullmatch(r"tuple\[(.*)\]", ann)
    if m:
        inner = [p.strip() for p in _split(m.group(1))]
        if len(inner) == 2 and inner[1] == "...":
            return f"a list of {_PLURAL.get(inner[0], inner[0])}"
        return f"a list of {len(inner)}: [{', '.join(describe(p) for p in inner)}]"
    return _WORDS.get(ann, ann)


def check_types(obj: Any, section: str, error: type[Exception] = ConfigError, skip: tuple[str, ...] = ()) -> None:
    """Check every field of a frozen dataclass against its annotation; store converted values."""
    for f in fields(obj):
        if f.name in skip:
            continue
        v = getattr(obj, f.name)
        ok, conv = _convert(str(f.type), v)
        if not ok:
            raise error(f"{section}.{f.name}: got {short(v)}, allowed: {describe(str(f.type))}")
        object.__setattr__(obj, f.name, conv)
