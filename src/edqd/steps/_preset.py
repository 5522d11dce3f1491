"""A run state of another config, said with the preset of ``--config`` it was run with (issue 35).

Apart from ``_config``: this reads the run driver's error (edqd.run), which only the steps that load a run state
(animate, battery) import; config-report, which reads a config only, does not (edqd.stages).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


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
