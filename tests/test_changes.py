"""edqd.changes: the battery's named changes of the world, from its settings: their names in both colour
directions, the settings refused naming the field, and the map cells each change favours. What each change does
to a run: test_battery.py."""

from __future__ import annotations

import re

import numpy as np
import pytest

from edqd.changes import Change, battery_changes, change_named

NAMES = ["vanish-green", "vanish-red", "vanish_replace-green", "vanish_replace-red", "poison-green", "poison-red",
         "relocate", "scarcity", "neutral-green", "neutral-red", "relocate_distance"]
TOKEN_COUNTS = (15, 15)  # the smoke preset's world (test_battery.py's SIM.token_counts)


def test_the_battery_names_each_change_in_both_colour_directions():
    assert [c.name for c in battery_changes({})] == NAMES
    two = battery_changes({"changes": ["poison", "relocate"], "colours": ["red"]})
    assert [c.name for c in two] == ["poison-red", "relocate"]
    assert change_named("poison-red", {"poison_value": -2}).poison_value == -2


@pytest.mark.parametrize(("settings", "message"), [
    ({"changes": ["poison", "flood"]}, "battery.changes: got 'flood', allowed: ['vanish', 'vanish_replace', "
                                       "'poison', 'relocate', 'scarcity', 'neutral', "
                                       "'relocate_distance']"),
    ({"relocate_distance_value": 0}, "battery.relocate_distance_value: got 0, allowed: a number in (0, 1e6]"),
    ({"colours": ["blue"]}, "battery.colours: got ['blue'], allowed: distinct names of ['green', 'red']"),
    ({"poison_value": 0.5}, "battery.poison_value: got 0.5, allowed: a finite number < 0"),
    ({"relocate_min_radius": 1.2}, "battery.relocate_min_radius: got 1.2, allowed: a fraction"),
    ({"scarcity_counts": [3]}, "battery.scarcity_counts: got [3], allowed: two integers >= 0"),
])
def test_bad_settings_are_refused_naming_the_field(settings, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        battery_changes(settings)


def test_a_scarcity_beyond_the_world_and_a_bad_name_are_refused():
    with pytest.raises(ValueError, match=r"battery.scarcity_counts: got \[30, 30\], allowed: at most "
                                         r"sim.token_counts \(\[15, 15\]\)"):
        Change("scarcity").check(TOKEN_COUNTS)
    with pytest.raises(ValueError, match=r"--change: got 'poison', allowed: \["):
        change_named("poison", {})


def test_expected_cells_lie_on_the_axis_each_change_moves():
    n = 15
    green_bad = Change("poison", 0).expected_cells(n)
    assert green_bad[:7].all()
    assert not green_bad[7:].any()
    red_bad = Change("vanish", 1).expected_cells(n)
    assert red_bad[8:].all()
    assert not red_bad[:8].any()
    far = Change("relocate").expected_cells(n)
    assert far[:, 8:].all()
    assert not far[:, :8].any()
    assert Change("scarcity").expected_cells(n) is None
    np.testing.assert_array_equal(Change("neutral", 0).expected_cells(n), green_bad)  # green worth 0: the red end
    assert Change("neutral", 1).expectation() == "cells that collected mostly green tokens"
    np.testing.assert_array_equal(Change("relocate_distance").expected_cells(n), far)
