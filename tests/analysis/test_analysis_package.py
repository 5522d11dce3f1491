"""The analysis package (edqd.analysis): its public names, the heavier ones imported on first use."""

from __future__ import annotations

import pytest

import edqd.analysis


def test_importing_the_package_loads_no_plotting_library_and_no_other_steps_module(modules_loaded_by):
    """Each step imports only its own modules (edqd.stages); the package's public names must not undo that."""
    assert modules_loaded_by("edqd.analysis", "lambda m: m.split('.')[0] == 'matplotlib' or m.startswith("
                             "('edqd.analysis._aggregate', 'edqd.analysis._tables', 'edqd.analysis._figures', "
                             "'edqd.analysis._ablation', "
                             "'edqd.analysis._battery'))") == []


def test_every_public_name_is_found_in_its_module():
    import importlib

    for name in edqd.analysis.__all__:
        value = getattr(edqd.analysis, name)
        if name in edqd.analysis._HOME:
            module, attr = edqd.analysis._HOME[name]
            home = importlib.import_module(f"edqd.analysis.{module}")
            assert value is (home if attr is None else getattr(home, attr)), name
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        edqd.analysis.nothing  # noqa: B018
