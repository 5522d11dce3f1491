"""The paper's published numbers (Hart, Steyven & Paechter, GECCO 2018), for the report's comparison table.

Transcribed by hand from the paper's LaTeX source (edqd-gecco2018.tex, section "Results");
tests/analysis/test_paper.py parses the same tables from the source where it is available and checks
every entry. Pairs read "row <direction> column", as in the paper's tables.

    PAPER                      the citation
    NUM_BEHAVIOURS             Table 3 (tab:numBehaviours): n_occ of the single run shown, median over 30 runs
    UNIQ_B                     Table 2 (tab:uniqB): pairwise n_occ at the final generation
    PRECISION_LM               Table 4 (tab:precisionLM): pairwise median LocalMap precision
    SWARM_P                    Table 5 (tab:swarmP): pairwise swarm-map precision
    PAIRWISE_TABLES            comparison name (as in edqd.analysis._aggregate.PAIRWISE) -> (label, table)
    PaperPair                  one cell of a pairwise table
"""

from __future__ import annotations

from typing import NamedTuple

PAPER = "Hart, Steyven & Paechter (GECCO 2018)"


class PaperPair(NamedTuple):
    """One cell of the paper's pairwise tables: "row <direction> column", the p-value, bold or not."""

    direction: str
    p: float
    significant: bool


NUM_BEHAVIOURS: dict[str, tuple[int, int]] = {
    # treatment: (count in the single run of Fig. 4, median count over 30 runs)
    "EDQD-R": (86, 87),
    "EDQD-M1": (94, 94),
    "EDQD-M2": (91, 91),
    "EDQD-M3": (94, 93),
    "mEDEA-fps": (71, 69),
}
"""Table 3 (tab:numBehaviours): unique behaviours expressed by the swarm at the final generation."""

UNIQ_B: dict[tuple[str, str], PaperPair] = {
    ("EDQD-R", "EDQD-M1"): PaperPair("<", 9.21e-06, True),
    ("EDQD-R", "EDQD-M2"): PaperPair("<", 2.67e-03, True),
    ("EDQD-R", "EDQD-M3"): PaperPair("<", 1.16e-03, True),
    ("EDQD-R", "mEDEA-fps"): PaperPair(">", 1.28e-11, True),
    ("EDQD-M1", "EDQD-M2"): PaperPair("=", 1.05e-01, False),
    ("EDQD-M1", "EDQD-M3"): PaperPair("=", 1.4e-01, False),
    ("EDQD-M1", "mEDEA-fps"): PaperPair(">", 1.28e-11, True),
    ("EDQD-M2", "EDQD-M3"): PaperPair("=", 7.03e-01, False),
    ("EDQD-M2", "mEDEA-fps"): PaperPair(">", 1.28e-11, True),
    ("EDQD-M3", "mEDEA-fps"): PaperPair(">", 1.29e-11, True),
}
"""Table 2 (tab:uniqB): pairwise comparison of n_occ of the active swarm at the final generation."""

PRECISION_LM: dict[tuple[str, str], PaperPair] = {
    ("EDQD-R", "EDQD-M1"): PaperPair("<", 2.48e-10, True),
    ("EDQD-R", "EDQD-M2"): PaperPair("<", 1.34e-11, True),
    ("EDQD-R", "EDQD-M3"): PaperPair("<", 1.34e-11, True),
    ("EDQD-M1", "EDQD-M2"): PaperPair("<", 1.35e-09, True),
    ("EDQD-M1", "EDQD-M3"): PaperPair("<", 1.34e-11, True),
    ("EDQD-M2", "EDQD-M3"): PaperPair("<", 1.34e-11, True),
}
"""Table 4 (tab:precisionLM): pairwise comparison of the median precision of the 200 LocalMaps."""

SWARM_P: dict[tuple[str, str], PaperPair] = {
    ("EDQD-R", "EDQD-M1"): PaperPair("=", 2.63e-01, False),
    ("EDQD-R", "EDQD-M2"): PaperPair("<", 8.29e-03, True),
    ("EDQD-R", "EDQD-M3"): PaperPair("<", 9.78e-03, True),
    ("EDQD-M1", "EDQD-M2"): PaperPair("<", 2.63e-02, True),
    ("EDQD-M1", "EDQD-M3"): PaperPair("=", 5.12e-02, False),
    ("EDQD-M2", "EDQD-M3"): PaperPair("=", 9.31e-01, False),
}
"""Table 5 (tab:swarmP): pairwise comparison of swarm-map precision."""

PAIRWISE_TABLES: dict[str, tuple[str, dict[tuple[str, str], PaperPair]]] = {
    "n_occ": ("Table 2 (tab:uniqB)", UNIQ_B),
    "localmap_precision": ("Table 4 (tab:precisionLM)", PRECISION_LM),
    "swarm_map_precision": ("Table 5 (tab:swarmP)", SWARM_P),
}
"""Comparison name -> (the paper's table, its cells)."""
