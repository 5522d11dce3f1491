"""edqd.analysis's treatment names (analysis/_names.py): the paper's table order, the baseline, which are EDQD
variants; the same five names as the simulator's treatments."""

from __future__ import annotations

from edqd.analysis import TREATMENTS, is_edqd
from edqd.analysis._names import MEDEA  # the module's own name for the baseline (not re-exported)


def test_the_treatments_in_the_papers_table_order():
    assert TREATMENTS == ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")
    assert TREATMENTS[-1] == MEDEA == "mEDEA-fps"


def test_the_edqd_variants_are_all_but_the_baseline():
    assert [t for t in TREATMENTS if is_edqd(t)] == ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3"]
    assert not is_edqd(MEDEA)
    assert not is_edqd("edqd-r")  # the names are case-sensitive, as in the tables and paths


def test_the_names_are_those_of_the_evolutions_treatments():
    from edqd.evo import TREATMENTS as EVO_TREATMENTS

    assert tuple(EVO_TREATMENTS) == TREATMENTS
