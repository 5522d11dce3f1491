"""benchmarks/ab_kernels.py: another kernel module's named tuples filled from this tree's swarm, by field name."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "ab_kernels.py"
_spec = importlib.util.spec_from_file_location("edqd_bench_ab_kernels", _PATH)
AB = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = AB
_spec.loader.exec_module(AB)


class Ours(NamedTuple):
    cand: int
    rbest: int
    first: int


class TheirsFewer(NamedTuple):
    rbest: int
    cand: int


class TheirsMore(NamedTuple):
    cand: int
    wall: int


class Swarm:
    wall = 7


def test_fields_are_matched_by_name_and_a_module_may_take_fewer():
    assert AB.convert(Ours(1, 2, 3), TheirsFewer) == TheirsFewer(rbest=2, cand=1)


def test_a_field_the_tuple_lacks_comes_from_the_swarm_if_it_has_it():
    assert AB.convert(Ours(1, 2, 3), TheirsMore, Swarm()) == TheirsMore(cand=1, wall=7)


def test_a_field_nobody_has_stops_with_the_field_named():
    with pytest.raises(SystemExit, match=r"needs \['wall'\]"):
        AB.convert(Ours(1, 2, 3), TheirsMore)


@pytest.mark.parametrize(("args", "message"), [([], "give --base REF or --control"),
                                           (["--base", "HEAD", "--control"], "give --base REF or --control"),
                                           (["--control", "--rounds", "0"], "--rounds and --iterations must be >= 1"),
                                           (["--control", "--workload", "evolved-x"], "workload: got 'evolved-x'")])
def test_bad_arguments_are_refused_before_any_work(args, message):
    p = subprocess.run([sys.executable, str(_PATH), *args], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert message in p.stderr


def test_the_trees_kernels_load_as_a_package_of_their_own_that_calls_only_itself(tmp_path):
    AB.write_kernels(AB.tree_sources(), tmp_path, "edqd_ab_test_b")
    k = AB.load_kernels(tmp_path, "edqd_ab_test_b")
    for name in (*AB.TUPLES, "RAY_PAD", "run_iterations", "grow_contacts"):
        assert hasattr(k, name), name
    assert k.run_iterations.py_func.__module__ == "edqd_ab_test_b._loop"
    assert k.moves.py_func.__module__ == "edqd_ab_test_b._motion"
    assert k.run_iterations.py_func.__globals__["moves"] is k.moves  # the copy's loop calls the copy's moves
    imports = [line for f in (tmp_path / "edqd_ab_test_b").glob("*.py") for line in f.read_text().splitlines()
               if line.lstrip().startswith("from edqd.sim")]
    assert imports == []


def test_a_base_from_before_the_split_loads_as_its_one_file(tmp_path):
    AB.write_kernels({AB.LEGACY: "RAY_PAD = 8\n"}, tmp_path, "edqd_ab_test_a")
    assert AB.load_kernels(tmp_path, "edqd_ab_test_a").RAY_PAD == 8
