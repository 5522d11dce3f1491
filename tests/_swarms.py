"""A swarm of random controllers for the tests: the genomes a run of that seed starts with."""

from __future__ import annotations

from edqd.evo import random_genomes
from edqd.sim import SimConfig, Swarm


def random_swarm(config: SimConfig, seed: int) -> Swarm:
    """``Swarm(config, seed)`` with evolution's random genomes of ``seed`` (the simulator has no initialiser)."""
    return Swarm(config, seed, random_genomes(config.n_robots, config.n_weights, seed))
