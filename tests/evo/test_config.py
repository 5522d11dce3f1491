"""edqd.evo's treatments and EvoConfig (evo/_config.py): the five treatments' keys by name, the authors' values by
default with the paper's reading one switch away, and every bad value or key refused naming the field. The same
checks through a config file: test_config.py and test_bad_inputs.py."""

from __future__ import annotations

import pytest

from edqd.evo import TREATMENTS, EvoConfig, EvoConfigError, treatment
from edqd.maps import AUTHORS_RULE


def test_the_five_treatments_by_name():
    assert list(TREATMENTS) == ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps"]
    assert treatment("EDQD-M3").merge_all_maps_into_local_map
    assert not treatment("EDQD-M1").merge_all_maps_into_local_map
    assert not treatment("EDQD-M2").only_keep_maps_for_generation  # the persistent MemoryMap
    assert not treatment("mEDEA-fps").map_selection  # genomes, not maps
    assert [t.selection_method for t in TREATMENTS.values()] == [0, 1, 1, 1, 8]


def test_an_unknown_treatment_is_refused_listing_the_names():
    with pytest.raises(ValueError, match=r"treatment: got 'EDQD-X', allowed: \['EDQD-R', .*'mEDEA-fps'\]"):
        treatment("EDQD-X")


def test_the_defaults_are_the_authors_and_round_trip_through_a_dict():
    cfg = EvoConfig()
    assert (cfg.tie_break, cfg.bin_scale, cfg.insert_fit_epsilon, cfg.fps_all_zero) == ("misscaled", 14.5, 1.0,
                                                                                         "lowest_id")
    assert cfg.elite_rule == AUTHORS_RULE
    assert EvoConfig.from_dict(cfg.to_dict()) == cfg
    paper = EvoConfig(tie_break="cell_centre", bin_scale=15.0, insert_fit_epsilon=0.0, fps_all_zero="uniform")
    assert paper.elite_rule != AUTHORS_RULE
    assert EvoConfig.from_dict(paper.to_dict()) == paper
    assert EvoConfig(n_bins=10, bin_scale=10.0).bin_scale == 10.0  # the bin scale follows n_bins


@pytest.mark.parametrize(("fields", "match"), [
    ({"n_bins": 1}, r"evo\.n_bins: got 1, allowed: an integer in \[2, 1000\]"),
    ({"bin_scale": 13.0}, r"evo\.bin_scale: got 13\.0, allowed: n_bins - 0\.5 = 14\.5 \(authors\) or n_bins = 15"),
    ({"sigma_ref": 0.9}, r"evo\.sigma_ref: got 0\.9, allowed: sigma_min \(0\.001\) <= sigma_ref <= sigma_max"),
    ({"m3_mode": "global"}, r"evo\.m3_mode: got 'global', allowed: \('memory_into_local', 'paper'\)"),
    ({"ratio_when_no_tokens": 1.5}, r"evo\.ratio_when_no_tokens: got 1\.5, allowed: in \[0, 1\]"),
    ({"received_maps_live": "false"}, r"evo\.received_maps_live: got 'false', allowed: true or false"),
])
def test_a_bad_value_is_refused_naming_the_field(fields, match):
    with pytest.raises(EvoConfigError, match=match):
        EvoConfig(**fields)


def test_an_unknown_key_is_refused_listing_the_known_ones():
    with pytest.raises(EvoConfigError, match=r"evo: unknown key\(s\) \['mutation_rate'\]; allowed: \[.*'n_bins'"):
        EvoConfig.from_dict({"mutation_rate": 0.5})
