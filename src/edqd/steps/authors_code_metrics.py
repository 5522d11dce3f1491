"""`edqd authors-code-metrics`: the per-run table of the authors' arm, in our authors' measurements' columns."""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the converted runs say it all."""


def main(args: argparse.Namespace) -> int:
    """One row per converted run (edqd.analysis.AUTHORS_METRIC_COLUMNS) into --out."""
    from edqd.authors_logs import arm_metrics

    df = arm_metrics(list(args.runs))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out, index=False)
    logging.getLogger("edqd.authors").info("%d runs -> %s", len(df), args.out)
    return 0
