"""What the analysis steps share: their settings (``--config-json``, checked once here) and the files they read.

The workflow writes each step's settings (edqd.workflow) after checking the config against its schema; a step
still checks what it reads, as it may be run by hand. Each settings class states its keys' defaults and allowed
ranges once; ``edqd.cli`` shows the defaults in its help.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Self

from edqd._io import RunFileError
from edqd._rng import SEED_MAX
from edqd._validate import ConfigFileError
from edqd.steps._common import checked_fields, config_json, is_int, is_number, setting

DPI = (50, 1200)
"""The resolutions (analysis.dpi) of the figures' PNGs, as the workflow's schema allows them."""


def _treatments() -> tuple[str, ...]:
    from edqd.analysis._names import TREATMENTS  # here: edqd.analysis imports scipy

    return tuple(TREATMENTS)


def _distinct_names(t: Any) -> bool:
    return (isinstance(t, list | tuple) and bool(t) and all(isinstance(x, str) for x in t)
            and len(set(t)) == len(t))


@dataclass(frozen=True)
class AnalysisSettings:
    """The settings of every analysis step: which treatments in which order, the tests' alpha, the drawn run."""

    treatments: tuple[str, ...] = setting(factory=_treatments, allowed="a list of distinct treatment names",
                                          ok=_distinct_names, convert=tuple)
    alpha: float = setting(0.05, "a number in (0, 1)", lambda v: is_number(v) and 0 < v < 1, convert=float)
    drawn_seed: int = setting(0, "an integer >= 0 and < 2**63", lambda v: is_int(v) and 0 <= v <= SEED_MAX,
                              convert=int)
    given: dict[str, Any] = field(default_factory=dict, repr=False)
    """Every key of the settings file as given (the captions' keys too: preset, seeds, ...)."""

    @classmethod
    def from_json(cls, text: str | None) -> Self:
        """The settings of ``--config-json`` (a JSON object, or @FILE), checked; an error names the key."""
        s = config_json(text) if text else {}
        if not isinstance(s, dict):
            raise ConfigFileError(f"--config-json: must be a JSON object, got {type(s).__name__}")
        return cls(**checked_fields(cls, s), given=s)

    def as_dict(self) -> dict[str, Any]:
        """The settings file's keys with the checked values (treatments as a list): what the pages read."""
        checked = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "given"}
        return {**self.given, **checked, "treatments": list(self.treatments)}


def _dpi_ok(v: Any) -> bool:
    return is_int(v) and DPI[0] <= v <= DPI[1]


@dataclass(frozen=True)
class FigureSettings(AnalysisSettings):
    """The paper's figures: the smoothing of the n_occ curves and the PNGs' resolution."""

    smoothing_span: float = setting(0.05, "a number in [0, 1]", lambda v: is_number(v) and 0 <= v <= 1,
                                    convert=float)
    dpi: int = setting(200, f"an integer in [{DPI[0]}, {DPI[1]}]", _dpi_ok)


@dataclass(frozen=True)
class BatterySettings(AnalysisSettings):
    """The battery's analysis and figures: the PNGs' resolution, the recovery's measures and the reference's window."""

    dpi: int = setting(200, f"an integer in [{DPI[0]}, {DPI[1]}]", _dpi_ok)
    baseline_window: int = setting(10, "an integer >= 1", lambda v: is_int(v) and v >= 1)
    plot_before: int = setting(50, "an integer >= 0", lambda v: is_int(v) and v >= 0)
    recovery_fraction: float = setting(0.9, "a number in (0, 1]", lambda v: is_number(v) and 0 < v <= 1,
                                       convert=float)
    reference_window: int = setting(10, "an integer >= 1", lambda v: is_int(v) and v >= 1)


def read_csv(path: Path, what: str):
    """A table the steps before wrote (pandas.DataFrame); a missing or broken one is a RunFileError naming it."""
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing ({what})") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise RunFileError(f"{path}: unreadable {what} ({e})") from e
    if what == "metrics" and df.empty:  # `edqd metrics` writes a row per run and refuses no runs
        raise RunFileError(f"{path}: no runs in the metrics table; rerun `edqd metrics`")
    return df


def read_stats(path: Path):
    """A pairwise statistics table of `edqd stats` (its empty notes as "")."""
    df = read_csv(path, "pairwise statistics")
    if "note" in df.columns:
        df["note"] = df["note"].fillna("")
    return df


def read_experiments(dirs: list[Path], command: str) -> list[tuple[dict, Path]]:
    """(experiment.json's content, its directory) of each directory that `edqd {command}` wrote.

    One reading for every analysis of the battery, so that a missing or broken file is refused alike.
    """
    out = []
    for d in dirs:
        try:
            meta = json.loads((d / "experiment.json").read_text())
        except FileNotFoundError:
            raise RunFileError(f"{d / 'experiment.json'}: missing (run `edqd {command}` first)") from None
        except json.JSONDecodeError as e:
            raise RunFileError(f"{d / 'experiment.json'}: unreadable ({e})") from e
        out.append((meta, d))
    return out


def experiment_figures(args: argparse.Namespace, settings: BatterySettings, tables: dict[str, str],
                       write: Callable[..., None]) -> int:
    """``write`` on the tables ``tables`` names (flag -> what it is, in ``write``'s order), the figures' settings.

    The caller imports ``write``: each step then reaches only its own module (edqd.stages).
    """
    frames = [read_csv(getattr(args, flag), label) for flag, label in tables.items()]
    write(*frames, list(settings.treatments), args.out, dpi=settings.dpi)
    return 0
