"""`edqd progress`: where the latest workflow run stands (jobs done, runs going, time left). No workflow step."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd._validate import ConfigFileError


@dataclass(frozen=True)
class Settings:
    """The workflow's directory, and how often to print again (None: once)."""

    dir: str = "."
    watch: float | None = None


def main(args: argparse.Namespace) -> int:
    """Print the report of the latest Snakemake log in ``--dir``, every ``--watch`` seconds until it is done."""
    import time

    from edqd.progress import latest_log, parse_log, report

    log = latest_log(args.dir)
    if log is None:
        raise ConfigFileError(f"--dir: {args.dir} has no Snakemake log (.snakemake/log/): the workflow has not run "
                              "there")
    while True:
        p = parse_log(log.read_text(errors="replace"))
        p.log = log
        print(report(p, args.dir), flush=True)
        if args.watch is None or sum(p.done(r) for r in p.planned) == sum(p.planned.values()):
            return 0
        time.sleep(args.watch)
        print()
