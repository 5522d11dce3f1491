"""Tests of the elite rule: its fields, its checks, and its reading from an ``evo`` config (Q3-Q5)."""

import pytest

from edqd.evo import EvoConfig
from edqd.maps import AUTHORS_RULE, TIE_CELL_CENTRE, TIE_MISSCALED, EliteRule, tie_mode_code


def test_the_default_rule_is_the_authors():
    assert EliteRule() == AUTHORS_RULE == EliteRule(1.0, 0.0, True, TIE_MISSCALED)
    assert EliteRule.from_config(EvoConfig()) == AUTHORS_RULE
    assert EliteRule.from_config({}) == AUTHORS_RULE  # a record's config that names none of the switches


def test_the_rule_of_a_config_reads_the_four_switches():
    paper = {"insert_fit_epsilon": 0.0, "merge_fit_epsilon": 0.5, "merge_tie_break": False, "tie_break": "cell_centre"}
    want = EliteRule(insert_eps=0.0, merge_eps=0.5, merge_tie_break=False, tie_mode=TIE_CELL_CENTRE)
    assert EliteRule.from_config(paper) == want
    assert EliteRule.from_config(EvoConfig(**paper)) == want == EvoConfig(**paper).elite_rule


def test_tie_mode_code_names_the_allowed_values():
    assert tie_mode_code("misscaled") == TIE_MISSCALED
    assert tie_mode_code("cell_centre") == TIE_CELL_CENTRE
    with pytest.raises(ValueError, match="tie_break must be one of"):
        tie_mode_code("centre")


@pytest.mark.parametrize(("fields", "match"), [({"insert_eps": -1.0}, "insert_eps must be >= 0"),
                                              ({"merge_eps": float("nan")}, "merge_eps must be >= 0"),
                                              ({"tie_mode": 2}, "tie_mode must be one of")])
def test_a_rule_the_kernels_cannot_apply_is_refused(fields, match):
    with pytest.raises(ValueError, match=match):
        EliteRule(**fields)
