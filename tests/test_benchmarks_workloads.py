"""benchmarks/_workloads.py: the paper's density at any swarm size (no simulation)."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from edqd.sim import SimConfig

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "_workloads.py"
_spec = importlib.util.spec_from_file_location("edqd_bench_workloads", _PATH)
W = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = W
_spec.loader.exec_module(W)

LENGTHS = ("world_size", "arena_centre", "arena_radius", "robot_init_area", "token_init_centre", "token_init_size")


def test_200_robots_is_the_paper_arena():
    assert W.scaled_config(200) == SimConfig()


def test_800_robots_double_every_length_and_quadruple_the_tokens():
    base, big = SimConfig(), W.scaled_config(800)
    assert big.n_robots == 800
    assert big.token_counts == (600, 600)
    for name in LENGTHS:
        want, got = np.atleast_1d(getattr(base, name)), np.atleast_1d(getattr(big, name))
        assert got == pytest.approx(2 * want), name
    # what is the robots' own stays: bodies, sensors, speeds, the start gap
    for name in ("robot_radius", "token_body_radius", "token_footprint_radius", "sensor_range", "max_speed",
                 "max_rotation", "robot_init_min_gap"):
        assert getattr(big, name) == getattr(base, name)


@pytest.mark.parametrize("n", [50, 1000, 5000])
def test_density_is_kept(n):
    base, c = SimConfig(), W.scaled_config(n)
    area = math.pi * c.arena_radius**2
    assert n / area == pytest.approx(base.n_robots / (math.pi * base.arena_radius**2))
    assert c.n_tokens / area == pytest.approx(base.n_tokens / (math.pi * base.arena_radius**2), rel=0.02)


def test_run_config_scales_the_distance_normaliser():
    assert W.scaled_run_config(800).evo.dist_norm_radius == pytest.approx(1000.0)
    assert W.scaled_run_config(200).evo.dist_norm_radius == 500.0


def test_workload_names():
    assert W.parse_workload("random") == ("random", 200)
    assert W.parse_workload("robots=1000") == ("random", 1000)
    assert W.parse_workload("evolved-m3") == ("evolved-m3", 200)
    for bad in ("robots=0", "robots=x", "evolved"):
        with pytest.raises(ValueError, match="workload"):
            W.parse_workload(bad)
