"""`edqd robustness`: a run's final swarm in a world where one token colour vanished."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd._validate import MAX_GENERATIONS
from edqd.steps._common import setting
from edqd.steps._config import ConfigSource, run_config
from edqd.steps._preset import naming_the_preset


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The run's config is the settings file; ``generations`` (K) is how long evolution goes on after the change."""

    generations: int = setting(None, kind=int, lo=1, hi=MAX_GENERATIONS)  # required


def main(args: argparse.Namespace) -> int:
    """Continue the run of ``--run-dir`` after the change into ``--out`` (edqd.robustness.robustness_run)."""
    from edqd.robustness import check_group, robustness_run

    cfg = run_config(args)
    with naming_the_preset(args):  # a run of another preset's final state: said with that preset
        robustness_run(cfg, args.treatment, args.seed, args.run_dir, args.out, check_group(args.vanish),
                       args.generations, args.move_to_other)
    return 0
