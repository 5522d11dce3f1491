"""Simulator throughput: 200 robots x 800 iterations x a few generations, random controllers, one core.

Prints the compile (first-call) time on its own line, one line per repetition, and as its last line
``robot_steps_per_s=<median>``. Run: ``python benchmarks/sim_throughput.py [--generations 3] [--reps 5]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from edqd.sim import SimConfig, Swarm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--robots", type=int, default=200)
    ap.add_argument("--lifetime", type=int, default=800)
    ap.add_argument("--generations", type=int, default=3)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    cfg = SimConfig(n_robots=a.robots)
    t0 = time.perf_counter()
    warm = Swarm(cfg, a.seed)
    warm.run_generation(2)
    warm.run_generation(2)
    print(f"compile_and_first_call_s={time.perf_counter() - t0:.2f}")
    rates = []
    for rep in range(a.reps):
        sw = Swarm(cfg, a.seed + rep)
        t = time.perf_counter()
        for _ in range(a.generations):
            sw.run_generation(a.lifetime)
        dt = time.perf_counter() - t
        rate = a.robots * a.lifetime * a.generations / dt
        rates.append(rate)
        print(f"rep={rep} seconds={dt:.3f} robot_steps_per_s={rate:.0f}")
    print(f"robot_steps_per_s={statistics.median(rates):.0f}")


if __name__ == "__main__":
    main()
