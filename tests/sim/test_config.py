"""edqd.sim's SimConfig (sim/_config.py): a bad field or an unknown key is refused naming it; the battery's token
rules are off by default."""

from __future__ import annotations

import pytest

from edqd.sim import ConfigError, SimConfig


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("n_robots", 0, r"sim\.n_robots: got 0, allowed: an integer in \[1, 100000\]"),
        ("token_distribution", "poisson", r"sim\.token_distribution: got 'poisson'"),
        ("radio_mode", "wifi", r"sim\.radio_mode: got 'wifi'"),
        ("max_rotation", 200.0, r"sim\.max_rotation: got 200.0"),
    ],
)
def test_bad_config_names_the_field(field, value, match):
    with pytest.raises(ConfigError, match=match):
        SimConfig(**{field: value})


def test_unknown_config_key_is_an_error():
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['robots'\]"):
        SimConfig.from_dict({"robots": 3})
    assert SimConfig.from_dict({"token_counts": [10, 20]}).token_counts == (10, 20)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("token_min_radius", 1.0, "sim.token_min_radius: got 1.0, allowed: a fraction in [0, 1)"),
    ("token_min_radius", -0.1, "sim.token_min_radius: got -0.1, allowed: a fraction in [0, 1)"),
    ("token_values", (1.0, float("inf")), "sim.token_values: got (1.0, inf), allowed: a list of 2"),
    ("token_values", (1.0,), "sim.token_values: got (1.0,), allowed: a list of 2"),
])
def test_bad_rules_are_refused_naming_the_field(field, value, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")):
        SimConfig(**{field: value})


def test_the_rules_are_off_by_default():
    c = SimConfig()
    assert c.token_values == (1.0, 1.0)
    assert c.token_min_radius == 0.0
