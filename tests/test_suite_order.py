"""The order tests/conftest.py gives the tests reaches pytest-xdist's scheduler: the smoke group first, the two
tests that change a copy of the smoke run a quarter and half of the way into the rest (docs/performance.md: xdist
sets a worker's own --dist to "no", and by default sorts the groups by size, so both once ran last on one worker)."""

from __future__ import annotations

from pathlib import Path

from tests.conftest import pytest_collection_modifyitems

ROOT = Path(__file__).resolve().parents[1]


class _Item:
    def __init__(self, nodeid: str, fixturenames: tuple[str, ...] = ()):
        self.nodeid, self.fixturenames, self.marks = nodeid, fixturenames, []

    def add_marker(self, mark) -> None:
        self.marks.append(mark)


class _Config:
    def __init__(self, dist: str, worker: bool):
        self.dist = dist
        if worker:
            self.workerinput = {"workerid": "gw0"}

    def getoption(self, name: str, default=None):
        return self.dist if name == "dist" else default


def _items() -> list[_Item]:
    rest = [_Item(f"tests/test_m{i // 10}.py::test_{i}") for i in range(40)]
    smoke = [_Item(f"tests/workflow/test_w.py::test_reads_{i}", ("smoke",)) for i in range(3)]
    copies = [_Item(f"tests/workflow/test_w.py::test_changes_{i}", ("smoke_copy",)) for i in range(2)]
    return rest[:5] + copies[:1] + smoke[:2] + rest[5:30] + copies[1:] + smoke[2:] + rest[30:]


def test_on_a_worker_the_smoke_group_goes_first_and_the_copies_spread_into_the_rest():
    items = _items()
    pytest_collection_modifyitems(_Config("no", worker=True), items)  # as xdist configures a worker
    names = [item.nodeid.split("::")[1] for item in items]
    assert names[:3] == ["test_reads_0", "test_reads_1", "test_reads_2"]
    rest = names[3:]
    assert rest.index("test_changes_0") == 40 // 4
    assert rest.index("test_changes_1") == 40 // 4 + 40 // 4 + 1  # half of the rest after the first, and itself
    groups = {item.nodeid: item.marks[0].args[0] for item in items}
    assert groups["tests/workflow/test_w.py::test_reads_0"] == "smoke"
    assert groups["tests/workflow/test_w.py::test_changes_1"] == "tests/workflow/test_w.py::test_changes_1"
    assert groups["tests/test_m3.py::test_31"] == "tests/test_m3.py"


def test_a_run_without_workers_keeps_the_collection_order():
    items = _items()
    before = [item.nodeid for item in items]
    pytest_collection_modifyitems(_Config("no", worker=False), items)
    assert [item.nodeid for item in items] == before


def test_the_readme_test_command_keeps_that_order():
    assert "--dist loadgroup --no-loadscope-reorder" in (ROOT / "scripts/test.sh").read_text()
