"""Helpers shared by the test modules of several packages."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.fixture
def modules_loaded_by():
    """``f(imports, wanted)``: the sorted names in sys.modules, after ``import <imports>`` in a fresh interpreter,
    for which ``wanted(name)`` holds. What a job pays for loading depends on what its imports pull in."""

    def run(imports: str, wanted: str) -> list[str]:
        code = f"import sys, {imports}; print(sorted(m for m in sys.modules if ({wanted})(m)))"
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
        return eval(out)  # a list of str, printed by the child

    return run
