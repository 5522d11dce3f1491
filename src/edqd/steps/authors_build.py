"""`edqd authors-build`: build the authors' code in the user's checkout (docs/authors-arm.md)."""

from __future__ import annotations

import argparse
import json
import logging
from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """None: the checkout's own Makefile says how."""


def main(args: argparse.Namespace) -> int:
    """Check the checkout, run its Makefile, write --out (a JSON stamp naming the binary)."""
    import subprocess

    from edqd.authors_code import build, check_checkout

    check_checkout(args.code)
    if args.setup is not None:
        if not args.setup.is_file():
            raise ValueError(f"--setup: {args.setup} is not a file")
        subprocess.run(["bash", str(args.setup)], check=True)
    binary = build(args.code)
    args.out.write_text(json.dumps({"binary": str(binary), "size": binary.stat().st_size}, indent=1) + "\n")
    logging.getLogger("edqd.authors").info("built %s", binary)
    return 0
