"""A/B benchmark: the same workloads from a base git ref (A) and this working tree (B), side by side.

Run: ``python benchmarks/ab.py --base main [--rounds 5] [--workload random evolved-m3 robots=1000 ...]``.

The base is checked out into a temporary ``git worktree`` (removed on exit). Every measurement is its own
subprocess of this interpreter (so both sides use the same installed packages) with PYTHONPATH=<tree>/src
first, so ``import edqd`` is that tree's (each child checks it), and with its own Numba cache
(EDQD_NUMBA_CACHE_DIR=<tmp>/numba-A or -B), filled by an untimed warm-up child per tree before the rounds.
The workload code is this tree's benchmarks/_workloads.py for both sides. Rounds alternate the order,
A B, B A, A B, ..., and within a round the workloads follow each other. Each child times its run with
wall time and process CPU time (time.process_time). For each workload it prints the median rates of A and
B and the ratio B / A (median and min-max over the rounds, each round's ratio from that round's pair),
from wall time and from CPU time, and whether the two trees' final states are identical (same results).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
from _workloads import parse_workload  # noqa: E402


def git(*args: str, cwd: Path = REPO) -> str:
    """``git ARGS`` in ``cwd``; its stdout, stripped."""
    return subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def child_env(tree: Path, cache: Path) -> dict[str, str]:
    """The environment of a child process that imports edqd from ``tree`` with its own Numba cache ``cache``."""
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)  # edqd sets it from EDQD_NUMBA_CACHE_DIR only if it is unset
    env["EDQD_NUMBA_CACHE_DIR"] = str(cache)
    env["PYTHONPATH"] = os.pathsep.join([str(tree / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


def child(tree: Path, cache: Path, workload: str, a: argparse.Namespace, generations: int | None = None,
          reps: int = 1) -> dict[str, Any]:
    """One measurement (or, with generations=0 and reps=0, only the warm-up) in a fresh process."""
    env = child_env(tree, cache)
    cmd = [sys.executable, str(HERE / "_workloads.py"), workload, "--lifetime", str(a.lifetime),
           "--generations", str(a.generations if generations is None else generations), "--reps", str(reps),
           "--evo-generations", str(a.evo_generations), "--seed", str(a.seed), "--expect-src", str(tree / "src")]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"ab: {workload} in {tree} failed ({p.returncode}):\n{p.stderr[-4000:]}")
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    if (tree / "src").resolve() not in Path(rec["edqd_file"]).parents:  # the child checks it too
        raise SystemExit(f"ab: the child imported edqd from {rec['edqd_file']}, not from {tree / 'src'}")
    return rec


@contextlib.contextmanager
def base_checkout(ap: argparse.ArgumentParser, base: str, cache_dir: Path | None) -> Iterator[tuple[Path, Path, str]]:
    """The commit ``base`` checked out in a git worktree: yields (its tree, a temporary directory, its sha).

    Numba's cache entries record the source file's path and mtime: with ``cache_dir`` the base is checked out at a
    fixed path with its files' mtimes set to the commit's time, so a later call finds its kernels compiled. The
    worktree and the temporary directory are removed on exit.
    """
    try:
        base_sha = git("rev-parse", "--verify", "--quiet", f"{base}^{{commit}}")
    except subprocess.CalledProcessError:
        ap.error(f"--base: {base!r} is not a commit of this repository")
    tmp = Path(tempfile.mkdtemp(prefix="edqd-ab-"))
    base_tree = cache_dir.resolve() / f"base-{base_sha[:12]}" if cache_dir else tmp / "base"
    try:
        if base_tree.exists():  # left by a killed call
            subprocess.run(["git", "worktree", "remove", "--force", str(base_tree)], cwd=REPO, capture_output=True)
            shutil.rmtree(base_tree, ignore_errors=True)
        git("worktree", "add", "--detach", str(base_tree), base_sha)
        stamp = int(git("show", "-s", "--format=%ct", base_sha))
        for f in (base_tree / "src").rglob("*"):
            os.utime(f, (stamp, stamp))
        yield base_tree, tmp, base_sha
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", str(base_tree)], cwd=REPO, capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)


def describe_trees(base: str, base_sha: str, base_tree: Path) -> str:
    """What A and B are, as the benchmarks print it first."""
    head = git("rev-parse", "--short", "HEAD")
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    return (f"A = {base} ({base_sha[:10]}) in {base_tree}\nB = this tree {REPO} (HEAD {head}"
            f"{', with uncommitted changes' if dirty else ''})")


def rates(rec: dict[str, Any]) -> tuple[float, float]:
    """Robot-steps per second from wall time and from CPU time, over the child's repetitions."""
    steps = sum(r["robot_steps"] for r in rec["reps"])
    return steps / sum(r["wall_s"] for r in rec["reps"]), steps / sum(r["cpu_s"] for r in rec["reps"])


def spread(xs: list[float]) -> str:
    """Median and min-max, as the tables print them."""
    return f"{statistics.median(xs):.3f} [{min(xs):.3f}-{max(xs):.3f}]"


def main() -> None:
    """Build the base, warm both Numba caches, then the alternating rounds and the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="git ref of A (B is this working tree, uncommitted edits included)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--workload", nargs="+", default=["random", "evolved-m3", "evolved-medea"],
                    help="random, evolved-m3, evolved-medea, robots=N (paper density)")
    ap.add_argument("--lifetime", type=int, default=800)
    ap.add_argument("--generations", type=int, default=3, help="timed lifetimes per measurement")
    ap.add_argument("--evo-generations", type=int, default=100, help="generations of the runs the evolved states end")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cache-dir", type=Path,
                    help="keep the two Numba caches here (DIR/numba-A, DIR/numba-B; the base's checkout, removed on "
                         "exit, at DIR/base-<sha>) to compile once over several calls; "
                         "default: a temporary directory, removed on exit")
    ap.add_argument("--json", type=Path, help="also write every measurement here")
    a = ap.parse_args()
    for w in a.workload:  # refuse a bad name before building anything
        try:
            parse_workload(w)
        except ValueError as e:
            ap.error(str(e))
    if a.rounds < 1:
        ap.error("--rounds: must be >= 1")
    with base_checkout(ap, a.base, a.cache_dir) as (base_tree, tmp, base_sha):
        caches = a.cache_dir or tmp
        trees = {"A": (base_tree, caches / "numba-A"), "B": (REPO, caches / "numba-B")}
        print(describe_trees(a.base, base_sha, base_tree), flush=True)
        for side, (tree, cache) in trees.items():  # compile, make the evolved states: untimed
            for w in a.workload:
                rec = child(tree, cache, w, a, generations=0, reps=0)
                print(f"warm-up {side} {w}: {rec['warm_s']:.1f}s, edqd from {rec['edqd_file']}", flush=True)
        recs: dict[str, dict[str, list[dict[str, Any]]]] = {w: {"A": [], "B": []} for w in a.workload}
        for rnd in range(a.rounds):
            order = ("A", "B") if rnd % 2 == 0 else ("B", "A")
            for w in a.workload:
                for side in order:
                    rec = child(*trees[side], w, a)
                    recs[w][side].append(rec)
                    rw, rc = rates(rec)
                    print(f"round {rnd} {w} {side}: {rw / 1e6:.3f} M robot-steps/s wall, {rc / 1e6:.3f} cpu",
                          flush=True)
        print()
        print(f"{'workload':<16} {'A wall':>8} {'A cpu':>8} {'B wall':>8} {'B cpu':>8}   "
              f"{'B/A wall: median [min-max]':<28} {'B/A cpu: median [min-max]':<28} same results")
        for w in a.workload:
            ra = [rates(r) for r in recs[w]["A"]]
            rb = [rates(r) for r in recs[w]["B"]]
            same = {r["reps"][0]["checksum"] for r in recs[w]["A"] + recs[w]["B"]}
            print(f"{w:<16} {statistics.median(x[0] for x in ra) / 1e6:>8.3f} "
                  f"{statistics.median(x[1] for x in ra) / 1e6:>8.3f} "
                  f"{statistics.median(x[0] for x in rb) / 1e6:>8.3f} {statistics.median(x[1] for x in rb) / 1e6:>8.3f}"
                  f"   {spread([b[0] / x[0] for x, b in zip(ra, rb, strict=True)]):<28} "
                  f"{spread([b[1] / x[1] for x, b in zip(ra, rb, strict=True)]):<28} "
                  f"{'yes' if len(same) == 1 else 'NO'}")
        print("(rates: M robot-steps/s of the simulator, medians over rounds; evolved: the lifetimes' ordinary "
              "iterations, the boundaries timed apart)")
        for w in a.workload:
            if "evo_wall_s" in recs[w]["A"][0]["reps"][0]:
                share = {s: statistics.median(r["reps"][0]["evo_cpu_s"] / r["reps"][0]["cpu_s"] for r in recs[w][s])
                         for s in "AB"}
                print(f"{w}: evolution (boundaries) over simulator, CPU time: A {share['A']:.3f}, B {share['B']:.3f}")
        if a.json:
            a.json.write_text(json.dumps({"base": base_sha, "head": git("rev-parse", "--short", "HEAD"),
                                          "dirty": bool(git("status", "--porcelain", "--untracked-files=no")),
                                          "records": recs}, indent=1))


if __name__ == "__main__":
    main()
