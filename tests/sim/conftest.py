"""Factories of hand-made arenas for the simulator tests."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.sim import SimConfig, Swarm


def make_scene(robots, tokens=(), **overrides) -> Swarm:
    """A Swarm holding exactly these robots (x, y, heading) and tokens (x, y, group), standing still."""
    robots = np.asarray(robots, float).reshape(-1, 3)
    tokens = np.asarray(tokens, float).reshape(-1, 3)
    counts = (int(np.sum(tokens[:, 2] == 0)), int(np.sum(tokens[:, 2] == 1)))
    cfg = SimConfig(n_robots=len(robots), token_counts=counts, **overrides)
    return Swarm.scene(cfg, robots, tokens)


@pytest.fixture
def scene():
    return make_scene
