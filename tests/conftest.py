"""Helpers shared by the test modules of several packages.

The layout mirrors src/edqd, one file per module: edqd/<pkg>/[_]<mod>.py is tested in tests/<pkg>/test_<mod>.py,
through the public names (``from edqd.sim import Swarm``) unless a test is about a private kernel; a package's
__init__ in test_<pkg>_package.py. The simulator's world is also tested by behaviour (sim/test_motion, test_sensors,
test_tokens, test_contacts, test_battery_rules) beside sim/test_world.py; files named after
no module test across modules, as a user would: test_bad_inputs, test_kill_resume, test_pinned_runs,
test_self_contained, test_benchmarks_workloads, test_reproduction_record (scripts/reproduction_record.py),
test_suite_order (the order the test workers get),
tests/workflow/ (the Snakefile). Each folder is a package (__init__.py), so that the same basename may appear in
two folders. Helpers that several test modules share are underscore modules beside them: _configs (the tiny
config), _swarms (random controllers), maps/_spec.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from hypothesis import settings

import edqd._numba_cache  # noqa: F401  first, before a module with a kernel: Numba's cache shared across clones

# Under CI=true the property tests draw the same examples every time: a submission's CI does not fail by chance
# (a local run still explores new examples; a failure it finds is printed with how to reproduce it).
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI", "").lower() == "true":
    settings.load_profile("ci")


@pytest.fixture
def modules_loaded_by():
    """``f(imports, wanted)``: the sorted names in sys.modules, after ``import <imports>`` in a fresh interpreter,
    for which ``wanted(name)`` holds. What a job pays for loading depends on what its imports pull in."""

    def run(imports: str, wanted: str) -> list[str]:
        code = f"import sys, {imports}; print(sorted(m for m in sys.modules if ({wanted})(m)))"
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
        return eval(out)  # a list of str, printed by the child

    return run


def pytest_configure(config):
    """Register xdist's group mark, so that a serial run (``-p no:xdist``) does not warn about it."""
    config.addinivalue_line("markers", "xdist_group(name): tests a pytest-xdist worker runs together")


def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n N --dist loadgroup`` (scripts/test.sh) a worker takes whole groups: a test module with its
    module-scoped fixtures, every test that reads the one smoke run (tests/workflow/conftest.py), which is then
    made once, not once per worker, and each test that changes a copy of it (smoke_copy) alone."""
    uses_smoke = [item for item in items if "smoke" in getattr(item, "fixturenames", ())]
    uses_copy = [item for item in items if "smoke_copy" in getattr(item, "fixturenames", ())]
    for item in items:
        group = "smoke" if item in uses_smoke else item.nodeid if item in uses_copy else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))
    # a pytest-xdist worker (workerinput) collects the order the controller schedules from: xdist sets the
    # worker's own --dist to "no", so that option alone would leave this order to the controller, which ignores it
    if hasattr(config, "workerinput") or config.getoption("dist", "no") != "no":
        # the smoke group goes first (the others share out the rest beside it); the copies' tests, minutes each,
        # spread among the rest from a quarter of the way on: the smoke run is made by then, so none waits for it.
        # scripts/test.sh keeps this order (--no-loadscope-reorder): by default xdist sorts the groups by size,
        # which put the two copies' tests, one test each, last and one after the other on one worker
        rest = [item for item in items if item not in uses_smoke and item not in uses_copy]
        at = [len(rest) // 4 + i * (len(rest) // 2) // max(len(uses_copy), 1) for i in range(len(uses_copy))]
        for i, item in reversed(list(zip(at, uses_copy, strict=True))):
            rest.insert(i, item)
        items[:] = uses_smoke + rest
