"""`edqd run`: one run of one treatment and seed to run.npz and history.csv, resuming its checkpoint."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace

from edqd.steps._common import setting
from edqd.steps._config import ConfigSource, run_config


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The run config (edqd.config.RunConfig) is the settings file; ``generations`` overrides its run.generations."""

    generations: int | None = setting(None, kind=int, lo=1)


def main(args: argparse.Namespace) -> int:
    """Run one treatment and seed into ``--out`` (edqd.run.run)."""
    from edqd.run import run

    cfg = run_config(args)
    if args.generations is not None:
        cfg = replace(cfg, generations=args.generations)
    run(cfg, args.treatment, args.seed, args.out)
    return 0
