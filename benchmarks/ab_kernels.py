"""A/B of the simulator's kernels in one process: a base ref's kernels (A) against this tree's (B).

Run: ``python benchmarks/ab_kernels.py --base main [--workload evolved-m3 evolved-medea random] [--rounds 30]
[--iterations 800]``; ``--control`` runs this tree's kernels against a copy of themselves (the harness's own
noise: its ratios should sit at 1.00).

Why beside ``ab.py``: this VM's speed drifts by up to 1.4x between minutes, so ``ab.py``'s processes of 20
lifetimes each read ratios from 0.6 to 1.6 for one pair of trees. Here both kernel modules live in one
process and run the same lifetime from the same saved state, A and B alternating every lifetime (A B, B A,
...), so each pair of timings sees nearly the same machine; the median of 30 pairs resolves 1-2 %.

How: the base's kernels (``git show``) and a copy of this tree's are loaded as modules of their own, compiled
alike into one temporary Numba cache (so each call compiles both, under a minute). The kernels are the files of
``src/edqd/sim/``, copied as a package of their own (their imports of each other rewritten to it); a base from
before the split into one file per subsystem has them in one file, ``sim/_kernels.py``, loaded as one module
(it imports the rest from this tree's ``edqd.sim``, as it did). The swarm, its state and the world
(``edqd.sim.Swarm``) are this tree's, and each kernel module gets the swarm's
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
SIM = "src/edqd/sim"
LEGACY = "_kernels.py"  # the kernels' one file, before the split into one file per subsystem
TUPLES = ("Objects", "Motion", "Controllers", "Sensors", "Tokens", "Contacts", "Grid", "Params", "Scratch")


def load_module(path: Path, name: str, package: bool = False) -> ModuleType:
    """The Python file ``path`` imported as module ``name`` (registered, so Numba's cache can find it)."""
    spec = importlib.util.spec_from_file_location(
        name, path, submodule_search_locations=[str(path.parent)] if package else None)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def write_kernels(sources: dict[str, str], where: Path, name: str) -> None:
    """Write one side's kernels under ``where`` as module ``name``: one file (``LEGACY``) or a package of files.

    In the package, ``edqd.sim._x`` imports of a file it holds name the copy (``name._x``), so that the copies
    call each other and not this tree's kernels.
    """
    where.mkdir(parents=True, exist_ok=True)
    if LEGACY in sources:
        (where / f"{name}.py").write_text(sources[LEGACY])
        return
    pkg = where / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for fname, text in sources.items():
        for other in sources:
            text = text.replace(f"edqd.sim.{other[:-3]} ", f"{name}.{other[:-3]} ")
            text = text.replace(f"edqd.sim.{other[:-3]}\n", f"{name}.{other[:-3]}\n")
        (pkg / fname).write_text(text)


def load_kernels(where: Path, name: str) -> ModuleType:
    """The kernels ``write_kernels`` wrote, as one module: a package's names gathered from all its files."""
    if (where / f"{name}.py").is_file():
        return load_module(where / f"{name}.py", name)
    pkg = where / name
    ns = load_module(pkg / "__init__.py", name, package=True)
    for f in sorted(pkg.glob("_*.py")):
        mod = importlib.import_module(f"{name}.{f.stem}")
        for attr, value in vars(mod).items():
            if not attr.startswith("__"):
                setattr(ns, attr, value)
    return ns


def tree_sources() -> dict[str, str]:
    """This working tree's kernel files: every ``src/edqd/sim/_*.py``."""
    return {f.name: f.read_text() for f in sorted((REPO / SIM).glob("_*.py"))}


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

    from edqd.sim._radio import grow_contacts

    kind, robots = _workloads.parse_workload(workload)
    if kind == "random":
        sw = _workloads.random_swarm(_workloads.scaled_config(robots), 1)
    else:
        sw = _workloads.evolved_run(_workloads.TREATMENTS[kind], robots).swarm
    sw.step(3)
    st = sw.state
    st.ckey, st.cfit = grow_contacts(st.ckey, st.cfit, 100 * robots)  # room: no early stop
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


def git_sources(ref: str, option: str) -> dict[str, str]:
    """The kernels' files at git ref ``ref`` (``LEGACY`` alone if it has it); exits naming ``option`` if git fails."""

    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", *args], cwd=REPO, check=True, capture_output=True, text=True).stdout
        except subprocess.CalledProcessError as e:
            sys.exit(f"ab_kernels: {option} {ref!r}: git {args[0]} failed: {e.stderr.strip()}")

    names = [Path(n).name for n in git("ls-tree", "--name-only", ref, f"{SIM}/").split()]
    if LEGACY in names:
        names = [LEGACY]
    return {n: git("show", f"{ref}:{SIM}/{n}") for n in names if n.startswith("_") and n.endswith(".py")}


def kernel_modules(tmp: Path) -> tuple[ModuleType, ModuleType]:
    """A's and B's kernel modules from ``tmp``, with ``tmp``/numba as Numba's cache."""
    os.environ["NUMBA_CACHE_DIR"] = str(tmp / "numba")
    import numba

    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
    return load_kernels(tmp, "edqd_ab_kernels_a"), load_kernels(tmp, "edqd_ab_kernels_b")


def compile_into(tmp: Path) -> None:
    """The first process: compile both modules' ``run_iterations`` into ``tmp``'s cache (a short random run)."""
    for k in kernel_modules(tmp):
        sw = make_swarm("random")
        timed_lifetime(k, sw, 5)


def main() -> None:
    """Load both kernel modules, compare them per workload, print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", help="git ref of A's kernels (src/edqd/sim/)")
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
    tree, tree_label = tree_sources(), f"this tree's {SIM}"
    if a.b:
        tree, tree_label = git_sources(a.b, "--b"), f"{a.b}'s {SIM}"
    if a.control:
        base, label = tree, f"a copy of {tree_label}"
    else:
        base, label = git_sources(a.base, "--base"), f"{a.base}'s {SIM}"
    with tempfile.TemporaryDirectory(prefix="ab-kernels-") as tmp:
        write_kernels(base, Path(tmp), "edqd_ab_kernels_a")
        write_kernels(tree, Path(tmp), "edqd_ab_kernels_b")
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
