"""The evolution's package (edqd.evo): its public names are the private modules' own objects."""

from __future__ import annotations

import edqd.evo
from edqd.evo import _boundary, _config, _evolution, _variation


def test_the_public_names_are_the_modules_objects():
    assert len(set(edqd.evo.__all__)) == len(edqd.evo.__all__)
    for name in edqd.evo.__all__:
        obj = getattr(edqd.evo, name)
        assert any(getattr(m, name, None) is obj for m in (_boundary, _config, _evolution, _variation)), name
    assert {"EvoConfig", "Evolution", "treatment", "contacts_from_pairs"} <= set(edqd.evo.__all__)
