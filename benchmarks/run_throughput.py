"""Run throughput: one full-size treatment for a few generations, simulator plus evolution, one core.

Prints per repetition the seconds in the simulator and in evolution (inserts, selection, variation,
history), the peak resident memory, and as its last line ``run_robot_steps_per_s=<median>``.
Run: ``python benchmarks/run_throughput.py [--treatment EDQD-M3] [--generations 30] [--reps 3]``.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time

from edqd.config import RunConfig
from edqd.run import Run


def main() -> None:
    """Time one treatment's runs and print the simulator's and the evolution's shares."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--treatment", default="EDQD-M3")
    ap.add_argument("--generations", type=int, default=30)
    ap.add_argument("--reps", type=int, default=3)
    a = ap.parse_args()
    cfg = RunConfig(generations=a.generations)
    warm = Run(RunConfig(generations=2, lifetime=4), a.treatment, 0)
    for _ in range(3):
        warm.step_generation()
    warm.collect_and_insert()
    rates, shares = [], []
    for rep in range(a.reps):
        r = Run(cfg, a.treatment, rep)
        t0 = time.perf_counter()
        for _g in range(a.generations):
            r.step_generation()
        dt = time.perf_counter() - t0
        t_evo = r.seconds_evolution
        st = r.swarm.state
        steps = cfg.sim.n_robots * cfg.lifetime * a.generations
        rates.append(steps / dt)
        shares.append(t_evo / (dt - t_evo))
        print(f"rep={rep} seconds={dt:.2f} sim_s={dt - t_evo:.2f} evolution_s={t_evo:.2f} "
              f"evolution_over_sim={t_evo / (dt - t_evo):.3f} active={int(st.active.sum())} "
              f"run_robot_steps_per_s={steps / dt:.0f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak_rss_mib={peak:.0f}")
    print(f"median_evolution_over_sim={statistics.median(shares):.3f}")
    print(f"run_robot_steps_per_s={statistics.median(rates):.0f}")


if __name__ == "__main__":
    main()
