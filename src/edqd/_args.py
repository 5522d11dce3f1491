"""The ``edqd`` parser's argument types and the flags read from a step's ``Settings`` (edqd.steps).

Each flag's value is checked as it is parsed; an error is one line naming the flag. Apart from cli.py so that the
command's file is its subcommands and their help; neither file is in a workflow step (edqd.stages).
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import MISSING, fields
from pathlib import Path

from edqd._io import check_out_dir, check_out_file
from edqd._rng import check_seed


class Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (``edqd run: error: argument --seed: ...``), status 2, no usage."""

    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class Help(argparse.RawDescriptionHelpFormatter):
    """The description as written; each subcommand's help beside its name, one line each in 80 columns.

    argparse measures the subcommands' names without their extra indent, so the longest ones (ablation-compare)
    would have their help start on the next line: counted here with it.
    """

    def __init__(self, prog: str) -> None:
        super().__init__(prog, max_help_position=26)

    def add_argument(self, action: argparse.Action) -> None:
        super().add_argument(action)
        if action.help is not argparse.SUPPRESS and hasattr(action, "_get_subactions"):
            self._action_max_length = max(self._action_max_length,
                                          max((len(a.metavar or a.dest) for a in action._get_subactions()), default=0)
                                          + self._current_indent + 2 * self._indent_increment)


def _arg(check, allowed: str):
    """An argparse type: ``check(text)`` gives the value or raises ValueError; the message says what is allowed."""

    def parse(text: str):
        try:
            return check(text)
        except (ValueError, OverflowError):
            shown = text if _is_number(text) else repr(text)  # -1 as in the config's messages, 'x' quoted
            raise argparse.ArgumentTypeError(f"got {shown}, allowed: {allowed}") from None

    parse.__name__ = allowed  # argparse names the type in some messages
    return parse


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return text.strip() == text


def _integer(text: str) -> int:
    """An integer in ASCII digits only.

    Python's ``int`` also takes ``1_000``, spaces and other scripts' digits (``\u0661``), which a command line
    should not pass as a seed or a count.
    """
    body = text[1:] if text[:1] in "+-" else text
    if not (body.isascii() and body.isdigit()):
        raise ValueError(text)
    return int(text)


def int_at_least(lo: int, hi: int | None = None):
    """An integer >= ``lo`` (and <= ``hi``: a count of 10**30 would run forever rather than fail)."""
    def check(text: str) -> int:
        if (v := _integer(text)) < lo or (hi is not None and v > hi):
            raise ValueError(text)
        return v

    return _arg(check, f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]")


def finite(lo_exclusive: float | None = None, hi: float | None = None):
    def check(text: str) -> float:
        v = float(text)
        if (not math.isfinite(v) or (lo_exclusive is not None and not v > lo_exclusive)
                or (hi is not None and v > hi)):
            raise ValueError(text)
        return v

    return _arg(check, "a finite number" + ("" if lo_exclusive is None else f" > {lo_exclusive:g}")
                + ("" if hi is None else f" and <= {hi:g}"))


def _out(check, allowed: str):
    """An argparse type for an output path: ``check`` (edqd._io) refuses a path that cannot be written."""

    def parse(text: str) -> Path:
        try:
            return check(text, "")
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e).removeprefix(": ")) from None

    parse.__name__ = allowed
    return parse


SEED = _arg(lambda text: check_seed(_integer(text)), "an integer >= 0 and < 2**63")
OUT_DIR = _out(check_out_dir, "a writable directory")
OUT_FILE = _out(check_out_file, "a writable file")


def flag(p: argparse.ArgumentParser, settings: type, name: str, help: str | None = None, **kw) -> None:
    """Flag ``name`` with its default (said in ``help``) and its range from the step's ``settings`` (a dataclass)."""
    f = {f.name: f for f in fields(settings)}[name.removeprefix("--").replace("-", "_")]
    kw.setdefault("default", f.default)
    if f.default is not None and f.default is not MISSING and help is not None:
        help += f" (default: {f.default:g})" if isinstance(f.default, float) else f" (default: {f.default})"
    kind, lo, hi = f.metadata.get("kind"), f.metadata.get("lo"), f.metadata.get("hi")
    if kind is not None:
        kw.setdefault("type", int_at_least(lo, hi) if kind is int else finite(lo, hi))
    p.add_argument(name, help=help, **kw)


def settings_help(settings: type, then: str = "") -> str:
    """``--config-json``'s help: the keys of a step's ``settings`` (a dataclass) with their defaults."""
    keys = [f'"{f.name}": ' + ("[...]" if f.default is MISSING else json.dumps(f.default))
            for f in fields(settings) if f.metadata.get("ok") is not None]
    return "{" + ", ".join(keys) + then + "}"
