"""`edqd robustness-figures`: the robustness experiment's figures (PNG, PDF)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import ExperimentSettings, experiment_figures


@dataclass(frozen=True)
class Settings(ExperimentSettings):
    """The treatments and the PNGs' resolution (the other keys of the analysis are checked alike)."""


def main(args: argparse.Namespace) -> int:
    """Draw each figure of ``--out`` from the tables of `edqd robustness-analyse`."""
    from edqd.analysis._robustness_results import write_figures

    return experiment_figures(args, Settings.from_json(args.config_json),
                              {"metrics": "robustness metrics", "curves": "robustness curves"}, write_figures)
