"""`edqd authors-run`: one run of the authors' code, headless, for one treatment and seed (docs/authors-arm.md)."""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the run is the authors' properties file of the treatment with only the seed changed."""


def main(args: argparse.Namespace) -> int:
    """Run the authors' binary into --out/logs; --out/authors_run.json records treatment, seed and times."""
    from edqd.authors_code import check_checkout, check_seed, check_treatment, run

    check_checkout(args.code)
    check_treatment(args.treatment)
    check_seed(args.seed)
    rec = run(args.code, args.treatment, args.seed, args.out, args.max_it)
    logging.getLogger("edqd.authors").info("%s seed %d: %.1f s wall, %.1f s CPU -> %s", args.treatment, args.seed,
                                           rec["wall_s"], rec["cpu_s"], args.out)
    return 0
