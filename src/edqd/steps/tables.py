"""`edqd tables`: the paper's tables (CSV, LaTeX, HTML) and the comparison with the paper's numbers."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import AnalysisSettings, read_csv, read_stats


@dataclass(frozen=True)
class Settings(AnalysisSettings):
    """The treatments in the tables' order, the tests' alpha and the drawn run."""


def main(args: argparse.Namespace) -> int:
    """Write each table of ``--out`` from the metrics and every statistics file of `edqd stats`."""
    from edqd.analysis._aggregate import PAIRWISE
    from edqd.analysis._tables import table_name, write_table

    s = Settings.from_json(args.config_json)
    for p in args.out:
        table_name(p)  # check every name before writing anything
    metrics = read_csv(args.metrics, "metrics")
    stats, omnibus = {}, None
    for p in args.stats:
        if p.stem in PAIRWISE:
            stats[p.stem] = read_stats(p)
        elif p.stem == "omnibus":
            omnibus = read_csv(p, "omnibus statistics")
        else:
            raise ValueError(f"--stats: {p.name}: not a statistics file; allowed: "
                             f"{sorted(f'{k}.csv' for k in [*PAIRWISE, 'omnibus'])}")
    missing = sorted(set(PAIRWISE) - set(stats)) + ([] if omnibus is not None else ["omnibus"])
    if missing:
        raise ValueError(f"--stats: missing {[f'{m}.csv' for m in missing]}")
    for p in args.out:
        write_table(p, metrics, stats, omnibus, list(s.treatments), s.drawn_seed, s.alpha)
    return 0
