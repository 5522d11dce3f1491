"""`edqd optimum`: the best fitness per cell over every run of every treatment (precision's reference)."""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the runs alone say what the optimum is."""


def main(args: argparse.Namespace) -> int:
    """Write optimum.npz: the best fitness per cell of ``--runs``, their count and treatments."""
    import numpy as np

    from edqd._io import save_npz
    from edqd.analysis._aggregate import optimum_of_runs
    from edqd.record import read_run

    runs = [read_run(p) for p in args.runs]
    sizes = {d.localmap_fitness.shape[1:] for d in runs}
    if len(sizes) != 1:
        raise ValueError(f"runs: maps of different sizes {sorted(sizes)}; all runs must share evo.n_bins")
    opt = optimum_of_runs(runs)
    save_npz(args.out, {"fitness": opt, "n_runs": np.array(len(runs)),
                        "treatments": np.array(sorted({d.treatment for d in runs}))})
    logging.getLogger("edqd.analysis").info("optimum over %d runs: %d of %d cells filled -> %s", len(runs),
                                            int((opt != -1).sum()), opt.size, args.out)
    return 0
