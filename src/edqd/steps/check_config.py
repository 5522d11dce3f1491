"""`edqd check-config`: config files read as the workflow reads them, before Snakemake does. No workflow step.

Snakemake parses every ``--configfile`` before the Snakefile runs, so a YAML syntax error, bytes that are not
UTF-8 or a missing file stop it with its own message, not one naming the file and line (docs/run-files.md).
scripts/reproduce.sh runs this first on each file it passes on, so that such a file is refused in our words.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """The files to check."""

    files: tuple[str, ...] = ()


def main(args: argparse.Namespace) -> int:
    """Read each file strictly (edqd._yaml: size, UTF-8, YAML syntax, no aliases, no key twice, a mapping).

    The first refusal is a ConfigFileError naming the file and, for what is inside it, the line.
    """
    from edqd._yaml import read_config_mapping

    for path in args.files:
        read_config_mapping(path)
    return 0
