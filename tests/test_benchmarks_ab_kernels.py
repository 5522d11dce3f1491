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
