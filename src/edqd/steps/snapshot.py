"""`edqd snapshot`: a PNG of the arena after some iterations with random controllers."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd._validate import MAX_LIFETIME
from edqd.steps._common import setting
from edqd.steps._config import ConfigSource, run_config


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The run config is the settings file; the flags pick the controllers' seed, the moment and the view."""

    seed: int = 1
    iterations: int = setting(300, kind=int, lo=0, hi=MAX_LIFETIME)
    out: str = "figures/arena.png"  # a named folder (made if missing), not the current directory


def main(args: argparse.Namespace) -> int:
    """Draw the arena of seed ``--seed`` after ``--iterations`` iterations; print the PNG's path."""
    from edqd.evo import random_genomes
    from edqd.sim import Swarm
    from edqd.viz.arena import snapshot

    cfg = run_config(args)
    genomes = random_genomes(cfg.sim.n_robots, cfg.sim.n_weights, args.seed, cfg.evo.init_weights)
    sw = Swarm(cfg.sim, args.seed, genomes)  # the controllers a run of this seed starts with
    sw.step(args.iterations)
    zoom = tuple(args.zoom) if args.zoom else None
    path = snapshot(sw, args.out, rays=args.rays, zoom=zoom)
    print(path)
    return 0
