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


def test_no_module_outside_the_package_imports_its_private_modules():
    """What other packages need is public in ``edqd.maps`` (its __init__), so its modules can move freely."""
    import re
    from pathlib import Path

    src = Path(edqd.maps.__file__).resolve().parents[1]
    private = re.compile(r"edqd\.maps\._\w|from\s+edqd\.maps\s+import\s+\(?\s*_")
    offenders = [str(p.relative_to(src)) for p in src.rglob("*.py")
                 if "maps" not in p.relative_to(src).parts[:1] and private.search(p.read_text())]
    assert offenders == []
    for line in ("from edqd.maps._elites import _merge_row", "from edqd.maps import _store"):
        assert private.search(line)  # the pattern sees what it must refuse
