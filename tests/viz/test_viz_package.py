"""The pictures' package (edqd.viz): its names, imported on first use."""

from __future__ import annotations

import pytest

import edqd.viz


def test_the_page_kit_loads_neither_matplotlib_nor_the_simulator(modules_loaded_by):
    """The analysis' tables import edqd.viz.pages; that costs them no plotting library and no simulator."""
    assert modules_loaded_by("edqd.viz.pages", "lambda m: m.split('.')[0] == 'matplotlib' or m.startswith(("
                             "'edqd.sim', 'edqd.evo', 'edqd.viz.a', 'edqd.viz.c', 'edqd.viz.f'))") == []


def test_every_public_name_is_found_in_its_module():
    from edqd.viz import animation, arena, colours, figure, pages

    homes = {"arena": arena, "animation": animation, "colours": colours, "figure": figure, "pages": pages}
    for name in edqd.viz.__all__:
        assert getattr(edqd.viz, name) is getattr(homes[edqd.viz._HOME[name]], name)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        edqd.viz.nothing  # noqa: B018
