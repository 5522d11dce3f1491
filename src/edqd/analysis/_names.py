"""The treatments' names, in the paper's table order, and which of them are EDQD variants.

Every analysis step imports these (the workflow hashes this file into each step's params).
"""

from __future__ import annotations

TREATMENTS: tuple[str, ...] = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")
"""The project's treatment names, in the paper's table order (Tables 2, 4, 5)."""

MEDEA = "mEDEA-fps"
"""The baseline: no LocalMaps in the paper's account (its precision uses the map of its expressed behaviours)."""


def is_edqd(treatment: str) -> bool:
    """True for the EDQD variants (EDQD-R, -M1, -M2, -M3), False for the mEDEA-fps baseline."""
    return str(treatment).startswith("EDQD-")
