"""benchmarks/phases.py: it times the simulator's real loop, its own source with clock readings between phases."""

from __future__ import annotations

import importlib.util
import inspect
import sys
from pathlib import Path

import numpy as np

from edqd.sim import SimConfig, _loop

from ._swarms import random_swarm

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "phases.py"
_spec = importlib.util.spec_from_file_location("edqd_bench_phases", _PATH)
P = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = P
_spec.loader.exec_module(P)


def test_the_phases_are_the_kernels_the_loop_calls_in_its_order():
    src = inspect.getsource(_loop.run_iterations.py_func)
    at = [src.index(f"{name}(") for name in P.PHASES]
    assert at == sorted(at)
    assert len(P.PHASES) == len(set(P.PHASES)) >= 5


def test_the_timed_loop_ends_where_swarm_step_does_and_times_every_phase():
    cfg = SimConfig(n_robots=12, token_counts=(6, 6))
    ref, timed = random_swarm(cfg, 3), random_swarm(cfg, 3)
    ref.step(30)
    timer = P.Timer(timed, 7)
    timer(timed, 30)
    for f in ("opos", "heading", "sdist", "stype", "tokens", "fitness", "ckey", "gstart", "sobj"):
        assert np.array_equal(getattr(ref.state, f), getattr(timed.state, f)), f
    assert timed.iteration == ref.iteration == 30
    assert timer.est[-1] == 5  # estimates before iterations 0, 7, 14, 21, 28
    assert timer.acc.sum() > 0
