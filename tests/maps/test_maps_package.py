"""The map library's package (edqd.maps): its public names are the private modules' own objects."""

from __future__ import annotations

import edqd.maps
from edqd.maps import _descriptor, _elites, _rule, _scores, _store


def test_the_public_names_are_the_modules_objects():
    assert len(set(edqd.maps.__all__)) == len(edqd.maps.__all__)
    for name in edqd.maps.__all__:
        obj = getattr(edqd.maps, name)
        assert any(getattr(m, name, None) is obj for m in (_descriptor, _elites, _rule, _scores, _store)), name
    assert {"LocalMaps", "insert", "merge", "swarm_map", "EliteRule"} <= set(edqd.maps.__all__)
