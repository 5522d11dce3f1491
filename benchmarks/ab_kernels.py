"""A/B of the simulator's kernels in one process: a base ref's ``sim/_kernels.py`` (A) against this tree's (B).

Run: ``python benchmarks/ab_kernels.py --base main [--workload evolved-m3 evolved-medea random] [--rounds 30]
[--iterations 800]``; ``--control`` runs this tree's kernels against a copy of themselves (the harness's own
noise: its ratios should sit at 1.00).

Why beside ``ab.py``: this VM's speed drifts by up to 1.4x between minutes, so ``ab.py``'s processes of 20
lifetimes each read ratios from 0.6 to 1.6 for one pair of trees. Here both kernel modules live in one
process and run the same lifetime from the same saved state, A and B alternating every lifetime (A B, B A,
...), so each pair of timings sees nearly the same machine; the median of 30 pairs resolves 1-2 %.

How: the base's ``src/edqd/sim/_kernels.py`` (``git show``) and a copy of this tree's are loaded as modules of
their own, compiled alike into one temporary Numba cache (so each call compiles both, under a minute). The
swarm, its state and the world (``_world.Swarm``) are this tree's, and each kernel module gets the swarm's
arrays in its own named tuples (fields matched by name; a base that needs a field this tree lacks cannot be
compared here: use ``ab.py``). Only ``run_iterations`` is timed (process CPU time), on the ordinary
iterations of one lifetime (``--iterations`` of them) of a swarm continued from the benchmark's evolved
state (``_workloads.evolved_state``: 100 generations of EDQD-M3 or mEDEA-fps) or of random controllers; the
contact table is made large enough first, so no run stops to grow it. After every pair it checks that A and
B left the same positions, sensors and contact table (``same results``).
Prints per workload the median rates and the B / A speed ratio, median and quartiles over the rounds.
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
KERNELS = "src/edqd/sim/_kernels.py"
TUPLES = ("Objects", "Motion", "Controllers", "Sensors", "Tokens", "Contacts", "Grid", "Params", "Scratch")


def load_module(path: Path, name: str) -> ModuleType:
    """The Python file ``path`` imported as module ``name`` (registered, so Numba's cache can find it)."""
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def convert(value: Any, cls: type, also: Any = None) -> Any:
    """The named tuple ``value`` as ``cls``, its fields matched by name (``cls`` may need fewer).

    A field ``value`` lacks is taken from ``also``'s attribute of that name, if it has one (the swarm's
    work arrays, for a kernel module that takes one more than this tree's).
    """
    missing = [f for f in cls._fields if not hasattr(value, f) and not hasattr(also, f)]
    if missing:
        raise SystemExit(f"ab_kernels: the base's {cls.__name__} needs {missing}, which this tree's swarm does not "
                         f"have: compare these two with benchmarks/ab.py")
    return cls(*(getattr(value, f) if hasattr(value, f) else getattr(also, f) for f in cls._fields))


def call_args(kernels: ModuleType, sw: Any) -> tuple:
    """``run_iterations``' arguments after ``n_iter`` and the streams, as ``kernels``' own named tuples."""
    own = {name: getattr(kernels, name) for name in TUPLES}
    st = sw.state
    return (st.order, convert(sw.objects(), own["Objects"]), convert(sw.motion(), own["Motion"]),
            convert(sw.controllers(), own["Controllers"]), convert(sw.sensors(), own["Sensors"]),
            convert(sw.tokens(), own["Tokens"]), convert(sw.contact_table(), own["Contacts"]),
            convert(sw.grid(), own["Grid"]), ray_table(kernels, sw), convert(sw.prm, own["Params"]),
            convert(sw.scratch(), own["Scratch"], sw))


def ray_table(kernels: ModuleType, sw: Any) -> Any:
    """The swarm's rays' table as ``kernels`` read it.

    Padded (``RAY_PAD``), or one column per ray for a base from before the padding, whose kernels take the
    table's width for the rays' count.
    """
    if hasattr(kernels, "RAY_PAD"):
        return sw.sens
    return np.ascontiguousarray(sw.sens[:, :sw.config.n_sensors])


def timed_lifetime(kernels: ModuleType, sw: Any, n: int) -> float:
    """Process CPU seconds of ``n`` ordinary iterations of ``sw`` by ``kernels``' ``run_iterations``."""
    args = call_args(kernels, sw)
    t0 = time.process_time()
    done, _ = kernels.run_iterations(n, sw.rng_order, sw.rng_tokens, *args)
    t = time.process_time() - t0
    if done != n:
        raise SystemExit(f"ab_kernels: run_iterations stopped after {done} of {n} iterations (contact table)")
    return t


def make_swarm(workload: str) -> Any:
    """The swarm a workload times: continued from the benchmark's evolved state, or of random controllers."""
    sys.path.insert(0, str(HERE))
    import _workloads

    from edqd.sim import _kernels

    kind, robots = _workloads.parse_workload(workload)
    if kind == "random":
        sw = _workloads.random_swarm(_workloads.scaled_config(robots), 1)
    else:
        sw = _workloads.evolved_run(_workloads.TREATMENTS[kind], robots).swarm
    sw.step(3)
    st = sw.state
    st.ckey, st.cfit = _kernels.grow_contacts(st.ckey, st.cfit, 100 * robots)  # room: no early stop
    return sw


def snapshot(sw: Any) -> tuple:
    """Everything a lifetime changes: the state and both streams."""
    return copy.deepcopy((sw.state, sw.rng_order.bit_generator.state, sw.rng_tokens.bit_generator.state))


def restore(sw: Any, snap: tuple) -> None:
    """Put ``snapshot``'s state back (a copy of it: the snapshot stays for the next run)."""
    st, r_order, r_tokens = copy.deepcopy(snap)
    sw.state = st
    sw.rng_order.bit_generator.state = r_order
    sw.rng_tokens.bit_generator.state = r_tokens


def outcome(sw: Any) -> tuple:
    """What two kernel modules must leave equal: positions, sensors, the contact table."""
    st = sw.state
    return st.opos.tobytes(), st.sdist.tobytes(), st.stype.tobytes(), st.sid.tobytes(), st.ckey.tobytes()


def compare(ka: ModuleType, kb: ModuleType, workload: str, rounds: int, iterations: int) -> dict[str, Any]:
    """Alternating timed lifetimes of A and B from one saved state; rates, ratios and whether they agree."""
    sw = make_swarm(workload)
    robots = sw.config.n_robots
    snap = snapshot(sw)
    for k in (ka, kb):  # compile (or load) both, untimed
        restore(sw, snap)
        timed_lifetime(k, sw, 20)
    ta, tb, same = [], [], True
    for rd in range(rounds):
        got = {}
        for side, k in ((("A", ka), ("B", kb)) if rd % 2 == 0 else (("B", kb), ("A", ka))):
            restore(sw, snap)
            got[side] = (timed_lifetime(k, sw, iterations), outcome(sw))
        ta.append(got["A"][0])
        tb.append(got["B"][0])
        same &= got["A"][1] == got["B"][1]
    ratios = sorted(a / b for a, b in zip(ta, tb, strict=True))
    q = statistics.quantiles(ratios, n=4) if len(ratios) >= 2 else [ratios[0]] * 3
    steps = iterations * robots
    return {"workload": workload, "rate_a": steps / statistics.median(ta) / 1e6,
            "rate_b": steps / statistics.median(tb) / 1e6, "ratio": statistics.median(ratios), "q1": q[0],
            "q3": q[2], "same": same}


def git_show(ref: str, option: str) -> str:
    """The kernels' source at git ref ``ref``; exits naming ``option`` if git cannot show it."""
    try:
        return subprocess.run(["git", "show", f"{ref}:{KERNELS}"], cwd=REPO, check=True, capture_output=True,
                              text=True).stdout
    except subprocess.CalledProcessError as e:
        sys.exit(f"ab_kernels: {option} {ref!r}: git show failed: {e.stderr.strip()}")


def kernel_modules(tmp: Path) -> tuple[ModuleType, ModuleType]:
    """A's and B's kernel modules from ``tmp``, with ``tmp``/numba as Numba's cache."""
    os.environ["NUMBA_CACHE_DIR"] = str(tmp / "numba")
    import numba

    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
    return load_module(tmp / "kernels_a.py", "edqd_ab_kernels_a"), load_module(tmp / "kernels_b.py",
                                                                               "edqd_ab_kernels_b")


def compile_into(tmp: Path) -> None:
    """The first process: compile both modules' ``run_iterations`` into ``tmp``'s cache (a short random run)."""
    for k in kernel_modules(tmp):
        sw = make_swarm("random")
        timed_lifetime(k, sw, 5)


def main() -> None:
    """Load both kernel modules, compare them per workload, print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", help="git ref of A's sim/_kernels.py")
    ap.add_argument("--control", action="store_true", help="A is a copy of B's kernels (the harness's noise)")
    ap.add_argument("--b", metavar="REF", help="B's kernels from this git ref, not the working tree (the swarm "
                    "around them stays the tree's)")
    ap.add_argument("--workload", nargs="+", default=["evolved-m3", "evolved-medea", "random"],
                    help="random, evolved-m3, evolved-medea, robots=N (paper density)")
    ap.add_argument("--rounds", type=int, default=30, help="pairs of timed lifetimes per workload")
    ap.add_argument("--iterations", type=int, default=800, help="iterations per timed lifetime")
    ap.add_argument("--compile-into", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.compile_into:
        compile_into(Path(a.compile_into))
        return
    if (a.base is None) == (not a.control):
        ap.error("give --base REF or --control (one of them)")
    if a.rounds < 1 or a.iterations < 1:
        ap.error(f"--rounds and --iterations must be >= 1, got {a.rounds} and {a.iterations}")
    sys.path.insert(0, str(HERE))
    import _workloads

    for w in a.workload:
        try:
            _workloads.parse_workload(w)
        except ValueError as e:
            ap.error(str(e))
    from edqd.sim import _kernels

    tree, tree_label = Path(_kernels.__file__).read_text(), f"this tree's {KERNELS}"
    if a.b:
        tree, tree_label = git_show(a.b, "--b"), f"{a.b}'s {KERNELS}"
    if a.control:
        base, label = tree, f"a copy of {tree_label}"
    else:
        base, label = git_show(a.base, "--base"), f"{a.base}'s {KERNELS}"
    with tempfile.TemporaryDirectory(prefix="ab-kernels-") as tmp:
        (Path(tmp) / "kernels_a.py").write_text(base)
        (Path(tmp) / "kernels_b.py").write_text(tree)
        # both sides are copies, compiled alike by a first process into one temporary cache and loaded from it
        # here, as a run loads the project's kernels (the swarm's own kernels, which set it up, keep the
        # project's cache). Compiled code and code loaded from a cache were not equally fast: the project's
        # kernels from its cache ran 4 % faster than a fresh compile of the same file
        p = subprocess.run([sys.executable, __file__, "--compile-into", tmp], capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"ab_kernels: compiling the two kernel modules failed:\n{p.stderr[-4000:]}")
        ka, kb = kernel_modules(Path(tmp))
        print(f"A = {label}; B = {tree_label}; {a.rounds} alternating pairs of {a.iterations} "
              f"iterations per workload", flush=True)
        rows = [compare(ka, kb, w, a.rounds, a.iterations) for w in a.workload]
    print(f"\n{'workload':<16} {'A M/s':>7} {'B M/s':>7}   B/A speed: median [quartiles]   same results")
    for r in rows:
        spread = f"{r['ratio']:.3f} [{r['q1']:.3f}-{r['q3']:.3f}]"
        print(f"{r['workload']:<16} {r['rate_a']:7.3f} {r['rate_b']:7.3f}   {spread:<32}{'yes' if r['same'] else 'NO'}")
    print("(rates: M robot-steps/s of run_iterations, process CPU time, medians over the rounds)")


if __name__ == "__main__":
    main()
