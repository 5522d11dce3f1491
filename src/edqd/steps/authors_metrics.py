"""`edqd authors-metrics`: runs.csv under the authors' measurement definition (docs/metrics.md)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the runs' authors.npz and run.npz say it all (the optimum (elite) is taken over exactly these runs)."""


def main(args: argparse.Namespace) -> int:
    """Write runs.csv (today's columns) of ``--runs`` under the authors' definition, formatted as `edqd metrics`'."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._definitions import authors_runs_table

    if len(args.out) != 1 or args.out[0].suffix != ".csv":
        raise ValueError(f"--out: got {[str(p) for p in args.out]}, allowed: one .csv file (runs.csv)")
    table = authors_runs_table(p.parent for p in args.runs)
    atomic_write_bytes(args.out[0], table.to_csv(index=False, float_format="%.10g").encode())
    return 0
