"""`edqd ablation-compare`: the paper's conclusions under the authors' code and under its text."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._analysis import AnalysisSettings, read_csv, read_stats
from edqd.steps._common import out_names


@dataclass(frozen=True)
class Settings(AnalysisSettings):
    """The treatments and the tests' alpha; the captions read the other keys as given (preset, seeds, ...)."""


def main(args: argparse.Namespace) -> int:
    """Write the comparison of both readings (``--authors``, ``--paper``) to each file of ``--out``."""
    from edqd.analysis._ablation import READINGS, ablation_comparison, write_comparison
    from edqd.analysis._aggregate import PAIRWISE

    s = Settings.from_json(args.config_json)
    for p in args.out:  # check every name before reading anything
        out_names([p], {"comparison": (".csv", ".html", ".tex")})
    metrics, stats = {}, {}
    for reading, paths in zip(READINGS, (args.authors, args.paper), strict=True):
        stats[reading] = {}
        for p in paths:
            if p.name == "runs.csv":
                metrics[reading] = read_csv(p, "metrics")
            elif p.stem in PAIRWISE and p.suffix == ".csv":
                stats[reading][p.stem] = read_stats(p)
            else:
                raise ValueError(f"--{reading}: {p.name}: not an input of the comparison; allowed: runs.csv, "
                                 f"{', '.join(f'{k}.csv' for k in PAIRWISE)}")
        missing = ([] if reading in metrics else ["runs.csv"]) + [f"{k}.csv" for k in PAIRWISE
                                                                 if k not in stats[reading]]
        if missing:
            raise ValueError(f"--{reading}: missing {missing}")
    table = ablation_comparison(metrics, stats, list(s.treatments))
    settings = s.as_dict()
    for p in args.out:
        write_comparison(p, table, settings)
    return 0
