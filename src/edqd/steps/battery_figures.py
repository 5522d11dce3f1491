"""`edqd battery-figures`: one figure per change of the battery (PNG, PDF)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import BatterySettings, experiment_figures


@dataclass(frozen=True)
class Settings(BatterySettings):
    """The treatments and the PNGs' resolution (the other keys of the analysis are checked alike)."""


def main(args: argparse.Namespace) -> int:
    """Draw one figure per change from the tables of `edqd battery-analyse`."""
    from edqd.analysis._battery import write_figures

    return experiment_figures(args, Settings.from_json(args.config_json),
                              {"curves": "battery curves", "references": "battery references"}, write_figures)
