"""The run config of a step that simulates (or reports it): ``--config`` with ``--preset``, or ``--config-json``.

Apart from ``_common``: what reads a run config imports the simulator's settings (edqd.config), which the analysis
steps do not (edqd.stages).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._common import config_json


@dataclass(frozen=True)
class ConfigSource:
    """Where a simulating step's run config comes from: a YAML file and a preset, or the workflow's JSON."""

    config: str = "config.yaml"
    preset: str | None = None  # None: as the file is (edqd.config.apply_preset)
    config_json: str | None = None


def read_config(args: argparse.Namespace) -> dict:
    """The run config of ``--config-json``, or of ``--config`` with ``--preset``."""
    if getattr(args, "config_json", None):
        return config_json(args.config_json)
    from edqd.config import load_config

    return load_config(args.config, args.preset)


def run_config(args: argparse.Namespace):
    """The run config (edqd.config.RunConfig) of ``--config-json`` or ``--config`` with ``--preset``, checked."""
    from edqd.config import RunConfig

    return RunConfig.from_dict(read_config(args))
