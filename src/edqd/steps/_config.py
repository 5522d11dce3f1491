"""The run config of a step that simulates (or reports it): ``--config`` with ``--preset``, or ``--config-json``.

Apart from ``_common``: what reads a run config imports the simulator's settings (edqd.config), which the analysis
steps do not (edqd.stages).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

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


def _preset_of(args: argparse.Namespace, digest: str, there: dict | None) -> str | None:
    """The preset of ``--config`` whose run config is the one with ``digest`` (or ``there``, but run.generations)."""
    from edqd._yaml import read_config_file
    from edqd.config import RunConfig, apply_preset, check_keys

    def same(a: dict, b: dict) -> bool:  # a run of `edqd run --generations N` differs in that field only
        return {**a, "run": {**a["run"], "generations": 0}} == {**b, "run": {**b["run"], "generations": 0}}

    try:
        raw = read_config_file(Path(args.config))
        check_keys(raw)
        names = ["paper", *sorted(map(str, raw.get("presets") or {}))]
        for name in names:
            cfg = RunConfig.from_dict(apply_preset(raw, name))
            mine = json.loads(json.dumps(cfg.simulation_dict()))
            if cfg.digest() == digest or (there is not None and same(mine, there)):
                return name
    except (OSError, ValueError, TypeError, KeyError, AttributeError):  # a hint only: no preset named
        return None
    return None


@contextmanager
def naming_the_preset(args: argparse.Namespace) -> Iterator[None]:
    """A state of another config (edqd.run.ForeignStateError) said with the preset of ``--config`` it was run with."""
    from edqd.run import ForeignStateError

    try:
        yield
    except ForeignStateError as e:
        preset = None if getattr(args, "config_json", None) else _preset_of(args, e.digest, e.there)
        if preset is None:
            raise
        raise ValueError(e.message(preset, args.config)) from None
