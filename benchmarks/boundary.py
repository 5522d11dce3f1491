"""The generation boundary's selection step, timed per treatment: a base git ref (A) and this tree (B), side by side.

Run: ``python benchmarks/boundary.py --base main [--treatment EDQD-M1 EDQD-M2 EDQD-M3] [--rounds 2] [--reps 9]``.

Selection (authors-code §13) is where evolution spends its time: for EDQD-M1..M3 every robot merges the maps of
the robots it heard. Each measurement is a process of one tree (``ab.py``'s worktree and Numba caches) that
continues the treatment's evolved swarm (``_workloads.evolved_state``, ``--evo-generations``; made once per tree)
to its next boundary, runs the boundary's first half (collection, every robot's insert), and then times
``Evolution.select`` ``--reps`` times, each on fresh copies of the maps, the robots' arrays and the random streams
(process CPU time; making the copies leaves the maps out of the cache, as a lifetime of simulation does). It
prints the median per call and an md5 of everything the selection wrote: equal md5s in A and B mean the same
results. Rounds alternate A B, B A; the table gives the medians and the ratio A / B.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from ab import base_checkout, child_env, describe_trees, spread  # noqa: E402

MERGING = ("EDQD-M1", "EDQD-M2", "EDQD-M3")


def measure(treatment: str, reps: int, evo_generations: int) -> dict[str, Any]:
    """In the child: the selection of ``treatment``'s next boundary, ``reps`` times on copies; times and md5."""
    import numpy as np
    from _workloads import evolved_run

    import edqd

    r = evolved_run(treatment, generations=evo_generations)
    r.swarm.step(r.boundary())
    r.collect_and_insert()
    sw, st = r.swarm, r.swarm.state
    contacts = sw.contacts()
    times, digests = [], set()
    for _ in range(reps + 1):  # the first call loads the compiled kernels: untimed
        ev = copy.deepcopy(r.evolution)
        arrays = [a.copy() for a in (st.genome, st.active, st.start, sw.robot_pos, st.max_dist)]
        genome, active, start, position, max_dist = arrays
        t0 = time.process_time()
        ev.select(st.order, sw.iteration, contacts, genome, active, start, position, max_dist)
        times.append(time.process_time() - t0)
        h = hashlib.md5()
        for a in [*ev.maps.arrays(), *ev.memory.arrays(), ev.sigma, ev.birth, *arrays,
                  np.array([ev.rng_selection.random(), ev.rng_mutation.random(), ev.rng_init.random()])]:
            h.update(np.ascontiguousarray(a).tobytes())
        digests.add(h.hexdigest()[:12])
    return {"ms": statistics.median(times[1:]) * 1e3, "md5": sorted(digests), "edqd_file": edqd.__file__}


def run_child(tree: Path, cache: Path, treatment: str, a: argparse.Namespace) -> dict[str, Any]:
    """One measurement in a fresh process of ``tree``."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", treatment, "--reps", str(a.reps),
           "--evo-generations", str(a.evo_generations)]
    p = subprocess.run(cmd, env=child_env(tree, cache), capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"boundary: {treatment} in {tree} failed ({p.returncode}):\n{p.stderr[-4000:]}")
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    if (tree / "src").resolve() not in Path(rec["edqd_file"]).parents:
        raise SystemExit(f"boundary: the child imported edqd from {rec['edqd_file']}, not from {tree / 'src'}")
    return rec


def main() -> None:
    """Build the base, then the alternating rounds per treatment, and the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", help="git ref of A (B is this working tree, uncommitted edits included)")
    ap.add_argument("--treatment", nargs="+", default=list(MERGING), help=f"of {', '.join(MERGING)}, EDQD-R, mEDEA-fps")
    ap.add_argument("--rounds", type=int, default=2, help="processes per tree and treatment")
    ap.add_argument("--reps", type=int, default=9, help="timed calls per process")
    ap.add_argument("--evo-generations", type=int, default=100, help="generations of the run the state ends")
    ap.add_argument("--child", metavar="TREATMENT", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        print(json.dumps(measure(a.child, a.reps, a.evo_generations)))
        return
    from edqd.evo import TREATMENTS

    bad = [t for t in a.treatment if t not in TREATMENTS]
    if bad:
        ap.error(f"--treatment: {bad} unknown, allowed: {sorted(TREATMENTS)}")
    if a.base is None:
        ap.error("--base is required")
    if a.rounds < 1 or a.reps < 1 or a.evo_generations < 2:
        ap.error("--rounds and --reps must be >= 1, --evo-generations >= 2")
    with base_checkout(ap, a.base, None) as (base_tree, tmp, base_sha):
        print(describe_trees(a.base, base_sha, base_tree), flush=True)
        trees = {"A": (base_tree, tmp / "numba-A"), "B": (HERE.parent, tmp / "numba-B")}
        recs: dict[str, dict[str, list[dict[str, Any]]]] = {t: {"A": [], "B": []} for t in a.treatment}
        for t in a.treatment:
            for side in "AB":  # compile and make the evolved state: untimed
                run_child(*trees[side], t, argparse.Namespace(reps=1, evo_generations=a.evo_generations))
            for rnd in range(a.rounds):
                for side in ("A", "B") if rnd % 2 == 0 else ("B", "A"):
                    rec = run_child(*trees[side], t, a)
                    recs[t][side].append(rec)
                    print(f"{t} round {rnd} {side}: {rec['ms']:.2f} ms per selection, md5 {rec['md5']}", flush=True)
        print(f"\n{'treatment':<10} {'A ms':>7} {'B ms':>7}   {'A / B: median [min-max]':<26} same results")
        for t in a.treatment:
            ms = {s: [r["ms"] for r in recs[t][s]] for s in "AB"}
            same = {m for s in "AB" for r in recs[t][s] for m in r["md5"]}
            print(f"{t:<10} {statistics.median(ms['A']):>7.2f} {statistics.median(ms['B']):>7.2f}   "
                  f"{spread([x / y for x, y in zip(ms['A'], ms['B'], strict=True)]):<26} "
                  f"{'yes' if len(same) == 1 else 'NO'}")
        print(f"(process CPU time of one Evolution.select over {a.reps} calls per process, the median; "
              f"swarms of {a.evo_generations}-generation runs, seed 0)")


if __name__ == "__main__":
    main()
