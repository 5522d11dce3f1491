"""Simulator throughput: random controllers, one core, at one or more swarm sizes at the paper's density.

``--robots 50 200 1000 5000`` runs each size in its own process (so each peak RSS is its own) in the
world of ``_workloads.scaled_config``: every arena length scaled by sqrt(n / 200), token counts by n / 200
(200 robots is the paper's arena). Each size: an untimed warm-up (compile or cache load), then ``--reps``
repetitions of ``--generations`` lifetimes of ``--lifetime`` iterations from a fresh swarm.

Prints per size the compile (first-call) time and one line per repetition, then a table (robots, arena
radius, tokens, ns per robot-step from wall and from process CPU time, M robot-steps/s, peak RSS, the
state's arrays), the spread of the CPU cost per robot-step over the sizes, and as its last line
``robot_steps_per_s=<median>`` (wall time, of 200 robots if measured, else of the first size).
Run: ``python benchmarks/sim_throughput.py [--robots 200] [--generations 3] [--reps 5]``.

``--treatment EDQD-M3`` times a run instead: one full-size treatment (the paper's world) for ``--generations``
generations (30 unless given), simulator plus evolution, one core, ``--reps`` runs (3 unless given). It prints per
repetition the seconds in the simulator and in evolution (inserts, selection, variation, history), then the peak
resident memory, and as its last line ``run_robot_steps_per_s=<median>``. (This was ``run_throughput.py``.)
Run: ``python benchmarks/sim_throughput.py --treatment EDQD-M3 [--generations 30] [--reps 3]``.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> None:
    """Time the simulator per swarm size and print the table of rates and costs per robot-step."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", type=int, nargs="+", default=[200])
    ap.add_argument("--lifetime", type=int, default=800)
    ap.add_argument("--generations", type=int, help="lifetimes per repetition (default 3; with --treatment 30)")
    ap.add_argument("--reps", type=int, help="repetitions (default 5; with --treatment 3)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--treatment", help="time full runs of this treatment (simulator plus evolution) instead")
    a = ap.parse_args()
    run = a.treatment is not None
    a.generations = (30 if run else 3) if a.generations is None else a.generations
    a.reps = (3 if run else 5) if a.reps is None else a.reps
    if a.generations < 1 or a.reps < 1:
        ap.error(f"--generations and --reps: got {a.generations} and {a.reps}, allowed: integers >= 1")
    if run:
        from edqd.evo import TREATMENTS

        if a.treatment not in TREATMENTS:
            ap.error(f"--treatment: got {a.treatment!r}, allowed: {', '.join(TREATMENTS)}")
        run_throughput(a.treatment, a.generations, a.reps)
        return
    if any(n < 1 for n in a.robots):
        ap.error("--robots: every size must be >= 1")
    rows = []
    for n in a.robots:
        cmd = [sys.executable, str(HERE / "_workloads.py"), f"robots={n}", "--lifetime", str(a.lifetime),
               "--generations", str(a.generations), "--reps", str(a.reps), "--seed", str(a.seed)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"sim_throughput: {n} robots failed ({p.returncode}):\n{p.stderr[-4000:]}")
        rec = json.loads(p.stdout.strip().splitlines()[-1])
        print(f"robots={n} compile_and_first_call_s={rec['warm_s']:.2f}")
        for k, r in enumerate(rec["reps"]):
            print(f"robots={n} rep={k} seconds={r['wall_s']:.3f} cpu_seconds={r['cpu_s']:.3f} "
                  f"robot_steps_per_s={r['robot_steps'] / r['wall_s']:.0f}", flush=True)
        ns_w = statistics.median(r["wall_s"] / r["robot_steps"] * 1e9 for r in rec["reps"])
        ns_c = statistics.median(r["cpu_s"] / r["robot_steps"] * 1e9 for r in rec["reps"])
        rows.append((n, rec["arena_radius"], rec["tokens"], ns_w, ns_c, rec["peak_rss_mib"],
                     rec["reps"][0]["state_mib"]))
    print()
    print(f"{'robots':>7} {'arena_r':>8} {'tokens':>7} {'ns/step wall':>12} {'ns/step cpu':>12} "
          f"{'M steps/s wall':>14} {'M steps/s cpu':>13} {'peak RSS MiB':>12} {'state MiB':>9}")
    for n, rad, tok, w, c, rss, smib in rows:
        print(f"{n:>7} {rad:>8.1f} {tok:>7} {w:>12.1f} {c:>12.1f} {1e3 / w:>14.3f} {1e3 / c:>13.3f} "
              f"{rss:>12.0f} {smib:>9.1f}")
    if len(rows) > 1:
        cpu = [r[4] for r in rows]
        print(f"cost per robot-step (CPU), largest over smallest: {max(cpu) / min(cpu):.2f}x (the issue asks <= 1.5x)")
    ref = next((r for r in rows if r[0] == 200), rows[0])
    print(f"robot_steps_per_s={1e9 / ref[3]:.0f}")


def run_throughput(treatment: str, generations: int, reps: int) -> None:
    """Time ``reps`` runs of ``treatment`` and print the simulator's and the evolution's shares."""
    from edqd.config import RunConfig
    from edqd.run import Run

    cfg = RunConfig(generations=generations)
    warm = Run(RunConfig(generations=2, lifetime=4), treatment, 0)  # compile (or load) the kernels, untimed
    for _ in range(3):
        warm.step_generation()
    warm.collect_and_insert()
    rates, shares = [], []
    for rep in range(reps):
        r = Run(cfg, treatment, rep)
        t0 = time.perf_counter()
        for _g in range(generations):
            r.step_generation()
        dt = time.perf_counter() - t0
        t_evo = r.seconds_evolution
        st = r.swarm.state
        steps = cfg.sim.n_robots * cfg.lifetime * generations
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
