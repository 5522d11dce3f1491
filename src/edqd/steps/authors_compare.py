"""`edqd authors-compare`: the authors' code's runs beside ours at the same N, under the authors' definition."""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass

from edqd.steps._common import out_names

OUT = {"arm_runs": (".csv",), "arm_pairs": (".csv",), "comparison": (".html",)}
"""The files of ``--out``: the two tables (edqd.analysis._authors_arm) and their page."""


@dataclass(frozen=True)
class Settings:
    """The family-wise level of the comparisons (the paper's alpha)."""

    alpha: float = 0.05


def main(args: argparse.Namespace) -> int:
    """Our runs (``--runs``: seeds 0..N-1 of the arm's treatments) against ``--arm`` (authors_code_runs.csv)."""
    import pandas as pd

    from edqd._io import atomic_write_bytes
    from edqd.analysis._authors import authors_run_metrics
    from edqd.analysis._authors_arm import arm_page, arm_pairs, arm_runs
    from edqd.steps._analysis import read_csv

    out = out_names(args.out, OUT)
    authors = read_csv(args.arm, "arm")
    ours = authors_run_metrics(args.runs)
    alpha = Settings().alpha
    runs, pairs = arm_runs(ours, authors, alpha), arm_pairs(ours, authors, alpha)
    for name, table in (("arm_runs", runs), ("arm_pairs", pairs)):
        atomic_write_bytes(out[name], pd.DataFrame(table).to_csv(index=False, float_format="%.6g").encode())
    atomic_write_bytes(out["comparison"], arm_page(runs, pairs).encode())
    logging.getLogger("edqd.authors").info("%d runs of ours against %d of the authors' code -> %s",
                                           len(ours), len(authors), ", ".join(map(str, out.values())))
    return 0
