"""`edqd definitions`: the paper's tables under every measurement definition and run count, side by side."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import AnalysisSettings, read_csv


@dataclass(frozen=True)
class Settings(AnalysisSettings):
    """The drawn run of Table 3's "Count" (the treatments and alpha are the tables')."""


def main(args: argparse.Namespace) -> int:
    """Write one HTML page from each view's runs.csv and paper_z.csv (given in the same order as ``--labels``)."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._definitions import definitions_page

    s = Settings.from_json(args.config_json)
    n = len(args.labels)
    if len(args.metrics) != n or len(args.paper_z) != n:
        raise ValueError(f"--metrics, --paper-z: got {len(args.metrics)} and {len(args.paper_z)} files, allowed: "
                         f"one per --labels ({n})")
    if len(args.out) != 1 or args.out[0].suffix != ".html":
        raise ValueError(f"--out: got {[str(p) for p in args.out]}, allowed: one .html file")
    data = [(label, read_csv(m, "metrics"), read_csv(z, "paper_z"))
            for label, m, z in zip(args.labels, args.metrics, args.paper_z, strict=True)]
    atomic_write_bytes(args.out[0], definitions_page(data, s.drawn_seed).encode())
    return 0
