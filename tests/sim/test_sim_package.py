"""The simulator's package (edqd.sim): its public names, and that it draws nothing."""

from __future__ import annotations

import edqd.sim


def test_importing_the_simulator_loads_no_plotting_library(modules_loaded_by):
    """Pictures are edqd.viz's: a simulation job does not pay for loading matplotlib (or PIL)."""
    assert modules_loaded_by("edqd.sim, edqd.evo, edqd.run",
                             "lambda m: m.split('.')[0] in ('matplotlib', 'PIL') or m.startswith('edqd.viz')") == []


def test_the_public_names_are_there():
    for name in edqd.sim.__all__:
        assert getattr(edqd.sim, name) is not None
    assert "snapshot" not in edqd.sim.__all__
