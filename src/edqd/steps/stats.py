"""`edqd stats`: the paper's test chain for every pair of treatments, per metric."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import AnalysisSettings, read_csv
from edqd.steps._common import out_names


@dataclass(frozen=True)
class Settings(AnalysisSettings):
    """The treatments compared and the tests' alpha."""


def main(args: argparse.Namespace) -> int:
    """Write the pairwise statistics of each metric named by ``--out``, and the omnibus tests."""
    from edqd._io import atomic_write_bytes
    from edqd.analysis._aggregate import PAIRWISE, omnibus_stats, pairwise_stats

    s = Settings.from_json(args.config_json)
    out = out_names(args.out, {**{k: (".csv",) for k in PAIRWISE}, "omnibus": (".csv",)})
    metrics = read_csv(args.metrics, "metrics")
    treatments = list(s.treatments)
    for name, path in out.items():
        if name == "omnibus":
            table = omnibus_stats(metrics, treatments, s.alpha)
        else:
            table = pairwise_stats(metrics, name, treatments, s.alpha)
        atomic_write_bytes(path, table.to_csv(index=False, float_format="%.6g").encode())
    return 0
