"""The paper's published numbers (UNIQ_B, ... of edqd.analysis) against the paper's LaTeX source, where it is available.

The source (edqd-gecco2018.tex) is not part of the repository: set EDQD_PAPER_TEX to its path to check every entry;
without it the comparison is skipped and only the tables' shapes are checked.
"""

import os
import re
from itertools import combinations
from pathlib import Path

import pytest

from edqd.analysis import NUM_BEHAVIOURS, PAIRWISE_TABLES, PRECISION_LM, SWARM_P, TREATMENTS, UNIQ_B

TEX = Path(os.environ["EDQD_PAPER_TEX"]) if os.environ.get("EDQD_PAPER_TEX") else None
needs_tex = pytest.mark.skipif(TEX is None, reason="needs the paper's LaTeX source, not in the repository: "
                               "set EDQD_PAPER_TEX=/path/to/edqd-gecco2018.tex to run it")

CELL = re.compile(r"\$([<>=])\$\s*(\\textbf\{)?([0-9.]+e[-+][0-9]+)")


def _tabular(label: str) -> list[list[str]]:
    """Rows (cells split on &) of the tabular of the table with ``label``."""
    text = TEX.read_text()
    end = text.index(f"\\label{{{label}}}")
    start = text.rindex("\\begin{tabular}", 0, end)
    body = text[start:text.index("\\end{tabular}", start)]
    body = re.sub(r"^\\begin\{tabular\}\{[a-z]+\}", "", body)
    rows = []
    for line in body.split("\\\\"):
        line = line.replace("\\hline", "").strip()
        if line:
            rows.append([c.strip() for c in line.split("&")])
    return rows


def _pairwise(label: str) -> dict:
    header, *rows = _tabular(label)
    cols = header[1:]
    out = {}
    for row in rows:
        for col, cell in zip(cols, row[1:], strict=True):
            m = CELL.search(cell)
            if m:
                out[(row[0], col)] = (m.group(1), float(m.group(3)), m.group(2) is not None)
    return out


@needs_tex
@pytest.mark.parametrize(("label", "table"), [("tab:uniqB", UNIQ_B), ("tab:precisionLM", PRECISION_LM),
                                              ("tab:swarmP", SWARM_P)])
def test_pairwise_tables_match_the_paper_source(label, table):
    parsed = _pairwise(label)
    assert set(parsed) == set(table)
    for pair, (direction, p, bold) in parsed.items():
        assert table[pair].direction == direction, pair
        assert table[pair].p == pytest.approx(p, rel=1e-12), pair
        assert table[pair].significant == bold, pair


@needs_tex
def test_num_behaviours_matches_the_paper_source():
    _, *rows = _tabular("tab:numBehaviours")
    parsed = {r[1]: (int(r[2]), int(r[3])) for r in rows}
    assert parsed == NUM_BEHAVIOURS


def test_tables_cover_the_papers_pairs_in_order():
    edqd = [t for t in TREATMENTS if t.startswith("EDQD")]
    assert list(UNIQ_B) == list(combinations(TREATMENTS, 2))
    assert list(PRECISION_LM) == list(SWARM_P) == list(combinations(edqd, 2))
    assert list(NUM_BEHAVIOURS) == list(TREATMENTS)
    for name, (label, table) in PAIRWISE_TABLES.items():
        assert label.startswith("Table ")
        for pp in table.values():
            assert (pp.direction == "=") == (not pp.significant), name
            assert (pp.p < 0.05) == pp.significant, name
