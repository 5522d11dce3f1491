"""The simulator's package (edqd.sim): its public names, and that it draws nothing."""

from __future__ import annotations

import subprocess
import sys

import edqd.sim


def test_importing_the_simulator_loads_no_plotting_library():
    """Pictures are edqd.viz's: a simulation job does not pay for loading matplotlib (or PIL)."""
    code = ("import sys, edqd.sim, edqd.evo, edqd.run; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'PIL', 'edqd') "
            "and (m.split('.')[0] != 'edqd' or m.startswith('edqd.viz'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_public_names_are_there():
    for name in edqd.sim.__all__:
        assert getattr(edqd.sim, name) is not None
    assert "snapshot" not in edqd.sim.__all__
