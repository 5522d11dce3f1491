"""`edqd authors-convert`: an authors' run's logs -> authors.npz, authors_history.csv (docs/authors-arm.md)."""

from __future__ import annotations

import argparse
import logging
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the logs and --generations say it all."""


def main(args: argparse.Namespace) -> int:
    """Read --run-dir (eog_*, bestmap_*, properties_*, log.pipe), write our authors files into --out."""
    from edqd.authors_code import check_treatment
    from edqd.authors_logs import convert, write

    check_treatment(args.treatment)
    if args.generations is not None and args.generations < 1:
        raise ValueError(f"--generations: got {args.generations}, allowed: an integer >= 1")
    record, extras = convert(args.run_dir, args.treatment, args.generations)
    if args.seed is not None and record.seed != args.seed:
        raise ValueError(f"--seed: {args.seed}, but {args.run_dir}'s properties file says gRandomSeed = "
                         f"{record.seed}")
    write(record, extras, args.out, source=str(args.run_dir))
    logging.getLogger("edqd.authors").info(
        "%s seed %d: %d generations, n_occ (eog) %d, n_occ (end) %s, %d elite cells, %d start cells checked "
        "against the authors' cell_id -> %s", record.treatment, record.seed, record.generations,
        int(record.n_occ_eog[-1]), f"{extras.n_occ_end[-1]:g}", int((record.elite_fitness != -1).sum()),
        extras.start_cells_checked, args.out)
    return 0
