"""The benchmarks' workloads, shared by sim_throughput.py, ab.py and phases.py.

Workloads (names as ab.py and the child entry below take them):

    random          200 robots in the paper's arena, random controllers (the genomes a Swarm draws)
    robots=N        random controllers, N robots at the paper's density (``scaled_config``)
    evolved-m3      lifetimes continued from the final state of a short EDQD-M3 run (made once, cached)
    evolved-medea   the same for mEDEA-fps

The evolved state is ``final_state.npz`` of ``edqd.run.run`` (the state before a run's last generation) for
``--evo-generations`` generations (default 100), cached in ``$EDQD_BENCH_CACHE`` (default
``~/.cache/edqd/bench-states``) under a key of the edqd sources' hash (every .py of the package, so each tree
of an A/B comparison makes its own) and the parameters. A timed lifetime loads it into a fresh ``Run`` and
continues the run generation by generation: ``Run.boundary`` (collection, inserts, selection, variation,
and the boundary iteration's controllers and moves) is timed as "evolution", the ``lifetime - 1`` ordinary
iterations of ``Swarm.step`` as the simulator. The workloads call the boundary's verbs through
``_swarm_verbs`` and ``_run_verbs``, so that ab.py can run them on a base from before their names (issue 11 step 4).

Child entry (what ab.py and sim_throughput.py start, one process per measurement, with PYTHONPATH choosing
the edqd tree): ``python benchmarks/_workloads.py WORKLOAD [--lifetime 800] [--generations 3] [--reps 1]``
prints one JSON line: wall and process-CPU seconds per repetition, robot-steps, peak RSS, a checksum of
the state after the first repetition (equal in two trees that compute the same results) and edqd.__file__.
Compilation and the evolved state's making happen before any timing, in an untimed warm-up.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import resource
import shutil
import sys
import tempfile
import time
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

PAPER_ROBOTS = 200
TREATMENTS = {"evolved-m3": "EDQD-M3", "evolved-medea": "mEDEA-fps"}
# the arrays a result checksum covers: what a simulation produces, present in every version of SimState so far
# ("contact": the n x n matrix [sender, receiver] of older versions, rebuilt from the contact lists or the
# contact table of newer ones)
CHECKSUM_FIELDS = ("opos", "heading", "speed", "tokens", "fitness", "max_dist", "sdist", "stype", "sid", "ground",
                   "tvis", "tpending", "contact", "genome", "active")


def _contact_matrix(state: Any) -> Any:
    """[sender, receiver] bool of this generation's contacts, from either form of SimState."""
    import numpy as np

    if hasattr(state, "contact"):
        return state.contact
    if hasattr(state, "ckey"):  # a hash table of receiver * n + sender
        n = len(state.ground)
        keys = state.ckey[state.ckey >= 0]
        m = np.zeros((n, n), bool)
        m[keys % n, keys // n] = True
        return m
    n = len(state.chead)  # per-receiver linked lists
    m = np.zeros((n, n), bool)
    for r in range(n):
        c = int(state.chead[r])
        while c >= 0:
            m[state.csend[c], r] = True
            c = int(state.cnext[c])
    return m


# ---------------------------------------------------------------------- the paper's density at any size
def scaled_config(n: int, base: Any = None) -> Any:
    """The world of ``base`` (default: the paper's, SimConfig()) for ``n`` robots at the same density.

    Every arena length (world size, arena centre and radius, the robots' start box, the tokens' initial
    centre and spread) is scaled by sqrt(n / 200) about the origin, each token count by n / 200 (rounded).
    Body sizes, sensor range, speeds and the start gap are the robots' own and stay as they are.
    n = 200 gives ``base`` itself.
    """
    from edqd.sim import SimConfig

    base = SimConfig() if base is None else base
    if n == PAPER_ROBOTS:
        return replace(base, n_robots=n)
    s = math.sqrt(n / PAPER_ROBOTS)
    x, y, w, h = base.robot_init_area
    return replace(
        base,
        n_robots=n,
        world_size=base.world_size * s,
        arena_centre=(base.arena_centre[0] * s, base.arena_centre[1] * s),
        arena_radius=base.arena_radius * s,
        robot_init_area=(x * s, y * s, w * s, h * s),
        token_counts=tuple(round(c * n / PAPER_ROBOTS) for c in base.token_counts),
        token_init_centre=(base.token_init_centre[0] * s, base.token_init_centre[1] * s),
        token_init_size=(base.token_init_size[0] * s, base.token_init_size[1] * s),
    )


def scaled_run_config(n: int, lifetime: int = 800, generations: int = 100) -> Any:
    """A RunConfig at ``scaled_config(n)``; evolution's one arena length (dist_norm_radius, Q2) scaled too."""
    from edqd.config import RunConfig
    from edqd.evo import EvoConfig

    evo = EvoConfig()
    if n != PAPER_ROBOTS:
        evo = replace(evo, dist_norm_radius=evo.dist_norm_radius * math.sqrt(n / PAPER_ROBOTS))
    return RunConfig(sim=scaled_config(n), evo=evo, lifetime=lifetime, generations=generations,
                     checkpoint_every=10**6, log_every=10**6)


# ---------------------------------------------------------------------- helpers
def source_digest() -> str:
    """A hash of every .py file of the edqd package imported (kernels and evolution: both shape a run's state)."""
    import edqd

    root = Path(edqd.__file__).parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def state_checksum(state: Any) -> str:
    """sha256 (16 hex digits) of the simulation's result arrays; equal states give equal checksums."""
    import numpy as np

    h = hashlib.sha256()
    for name in CHECKSUM_FIELDS:
        a = _contact_matrix(state) if name == "contact" else getattr(state, name, None)
        if a is not None:
            h.update(name.encode())
            h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def state_mib(state: Any) -> float:
    import numpy as np

    from edqd.sim import SimState

    return sum(getattr(state, f.name).nbytes for f in fields(SimState)
               if isinstance(getattr(state, f.name), np.ndarray)) / 2**20


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux


def bench_cache() -> Path:
    return Path(os.environ.get("EDQD_BENCH_CACHE", Path.home() / ".cache" / "edqd" / "bench-states"))


# ---------------------------------------------------------------------- the evolved state
def evolved_state(treatment: str, generations: int = 100, lifetime: int = 800, robots: int = PAPER_ROBOTS,
                  seed: int = 0) -> Path:
    """final_state.npz of a run of ``treatment`` for ``generations`` generations; made once per code and params."""
    from edqd.run import FINAL_STATE_FILE, run

    if generations < 2:
        raise ValueError(f"--evo-generations: got {generations}, allowed: >= 2 (a state with evolution behind it)")
    cfg = scaled_run_config(robots, lifetime, generations)
    key = f"{treatment}-n{robots}-L{lifetime}-G{generations}-s{seed}-{source_digest()}-{cfg.digest()}"
    out = bench_cache() / key
    if (out / FINAL_STATE_FILE).exists():
        return out / FINAL_STATE_FILE
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{key}.", dir=out.parent))
    try:
        t0 = time.perf_counter()
        run(cfg, treatment, seed, tmp)
        print(f"made the evolved state {key} in {time.perf_counter() - t0:.1f}s", file=sys.stderr)
        try:
            os.replace(tmp, out)
        except OSError:  # made meanwhile by another process: keep that one
            pass
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / FINAL_STATE_FILE


def evolved_run(treatment: str, robots: int = PAPER_ROBOTS, generations: int = 100, lifetime: int = 800) -> Any:
    """A ``Run`` continued from ``evolved_state`` (seed 0): the swarm of an evolved workload, ready to step."""
    from edqd.run import Run, load_state

    r = Run(scaled_run_config(robots, lifetime, generations), treatment, 0)
    load_state(r, evolved_state(treatment, generations, lifetime, robots))
    return r


# ---------------------------------------------------------------------- timed workloads
def _clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _swarm_verbs(sw: Any) -> tuple[Any, Any]:
    """``sw.boundary_collect`` and ``sw.boundary_move``, or their older names on an older A/B base.

    On a base older than these names (issue 11 step 4) the same steps are ``begin_boundary`` and ``end_boundary``.
    """
    if hasattr(sw, "boundary_collect"):
        return sw.boundary_collect, sw.boundary_move
    return sw.begin_boundary, sw.end_boundary


def _run_verbs(r: Any) -> tuple[Any, Any]:
    """``r.boundary`` and ``r.collect_and_insert``; ``start_generation`` and ``finish`` on an older base."""
    if hasattr(r, "collect_and_insert"):
        return r.boundary, r.collect_and_insert
    return r.start_generation, r.finish


def lifetime_without_evolution(sw: Any, lifetime: int) -> None:
    """One lifetime of unchanged genomes.

    After the first, the boundary iteration's two halves with nothing between, then ``lifetime - 1`` ordinary
    iterations.
    """
    if sw.iteration == 0:
        sw.step(lifetime)
        return
    collect, move = _swarm_verbs(sw)
    collect()
    move()
    sw.step(lifetime - 1)


def random_swarm(cfg: Any, seed: int) -> Any:
    """A swarm of random controllers that every version of edqd builds alike (A/B needs the same workload).

    The genomes are drawn here as the simulator of older versions drew its default ones (which ``fa3d2b9``, the
    base of issue 10's measurements, still does), and passed to ``Swarm``: every version takes them.
    """
    from edqd._rng import stream
    from edqd.sim import Swarm

    genomes = stream(seed, "controller_init").integers(0, 800, size=(cfg.n_robots, cfg.n_weights)) / 400.0 - 1.0
    return Swarm(cfg, seed, genomes)


def time_random(cfg: Any, seed: int, lifetime: int, generations: int) -> dict[str, Any]:
    """``generations`` lifetimes without evolution from a fresh swarm (placement not timed)."""
    sw = random_swarm(cfg, seed)
    w0, c0 = _clocks()
    for _ in range(generations):
        lifetime_without_evolution(sw, lifetime)
    w1, c1 = _clocks()
    return {"wall_s": w1 - w0, "cpu_s": c1 - c0, "robot_steps": cfg.n_robots * lifetime * generations,
            "checksum": state_checksum(sw.state), "state_mib": state_mib(sw.state)}


def time_evolved(treatment: str, state: Path, robots: int, lifetime: int, evo_generations: int, seed: int,
                 generations: int) -> dict[str, Any]:
    """``generations`` generations of the run continued from ``state``; simulator and evolution timed apart."""
    from edqd.run import Run, load_state

    r = Run(scaled_run_config(robots, lifetime, evo_generations), treatment, seed)
    load_state(r, state)
    boundary, _ = _run_verbs(r)
    sim_w = sim_c = evo_w = evo_c = 0.0
    steps = 0
    for _ in range(generations):
        w0, c0 = _clocks()
        n = boundary()
        w1, c1 = _clocks()
        r.swarm.step(n)
        w2, c2 = _clocks()
        evo_w, evo_c = evo_w + w1 - w0, evo_c + c1 - c0
        sim_w, sim_c = sim_w + w2 - w1, sim_c + c2 - c1
        steps += n * robots
    return {"wall_s": sim_w, "cpu_s": sim_c, "robot_steps": steps, "evo_wall_s": evo_w, "evo_cpu_s": evo_c,
            "active": int(r.swarm.state.active.sum()), "checksum": state_checksum(r.swarm.state),
            "state_mib": state_mib(r.swarm.state)}


def parse_workload(name: str) -> tuple[str, int]:
    """(kind, robots): kind is "random" or a key of TREATMENTS; ValueError for an unknown name."""
    if name == "random":
        return "random", PAPER_ROBOTS
    if name in TREATMENTS:
        return name, PAPER_ROBOTS
    if name.startswith("robots="):
        try:
            n = int(name.split("=", 1)[1])
        except ValueError:
            n = 0
        if n >= 1:
            return "random", n
    raise ValueError(f"workload: got {name!r}, allowed: random, evolved-m3, evolved-medea, robots=N (N >= 1)")


def warm_up(kind: str, robots: int, lifetime: int, evo_generations: int, seed: int) -> Path | None:
    """Compile (or load) every kernel the workload calls, and make its evolved state; nothing here is timed."""
    from edqd.config import RunConfig
    from edqd.run import Run

    sw = random_swarm(scaled_config(robots), seed)
    lifetime_without_evolution(sw, 2)
    lifetime_without_evolution(sw, 2)
    if kind == "random":
        return None
    treatment = TREATMENTS[kind]
    r = Run(RunConfig(generations=2, lifetime=4), treatment, seed)
    for _ in range(3):
        r.step_generation()
    _run_verbs(r)[1]()
    return evolved_state(treatment, evo_generations, lifetime, robots, seed)


def measure(name: str, lifetime: int = 800, generations: int = 3, reps: int = 1, evo_generations: int = 100,
            seed: int = 1) -> dict[str, Any]:
    """Warm up, then ``reps`` timed repetitions of workload ``name``; a JSON-able record."""
    import edqd

    kind, robots = parse_workload(name)
    t0 = time.perf_counter()
    state = warm_up(kind, robots, lifetime, evo_generations, seed)
    warm_s = time.perf_counter() - t0
    out: dict[str, Any] = {"workload": name, "robots": robots, "lifetime": lifetime, "generations": generations,
                           "edqd_file": str(Path(edqd.__file__).resolve()), "warm_s": warm_s, "reps": []}
    cfg = scaled_config(robots)
    out["arena_radius"] = cfg.arena_radius
    out["tokens"] = cfg.n_tokens
    for rep in range(reps):
        if kind == "random":
            m = time_random(cfg, seed + rep, lifetime, generations)
        else:  # every repetition continues the same run from the same state: the same work each time
            m = time_evolved(TREATMENTS[kind], state, robots, lifetime, evo_generations, seed, generations)
        out["reps"].append(m)
    out["peak_rss_mib"] = peak_rss_mib()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description="One measurement of a benchmark workload, as one JSON line.")
    ap.add_argument("workload")
    ap.add_argument("--lifetime", type=int, default=800)
    ap.add_argument("--generations", type=int, default=3, help="timed lifetimes per repetition")
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--evo-generations", type=int, default=100, help="length of the run an evolved state ends")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--expect-src", help="fail unless edqd is imported from this directory")
    a = ap.parse_args()
    import edqd

    if a.expect_src:
        got, want = Path(edqd.__file__).resolve(), Path(a.expect_src).resolve()
        if want not in got.parents:
            sys.exit(f"edqd imported from {got}, not from {want}: PYTHONPATH does not choose the tree")
    rec = measure(a.workload, a.lifetime, a.generations, a.reps, a.evo_generations, a.seed)
    print(json.dumps(rec))


if __name__ == "__main__":
    main()
