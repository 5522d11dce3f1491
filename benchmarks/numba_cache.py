"""What a second clone of the same code pays for Numba: compiling every kernel again, or loading them (issue 36).

Each round makes two fresh copies of this tree's package (``src/edqd``, as two clones would have it) and an empty
cache, then runs a short ``edqd run`` of every treatment (the smoke preset, 2 generations: every kernel of a run
compiled or loaded) in copy A, then the same in copy B, each in a fresh interpreter. Two placements, alternated
round by round:

- ``numba``: NUMBA_CACHE_DIR named, so Numba places each file's cache by its absolute folder (what every clone got
  before ``edqd._numba_cache``): copy B compiles everything again;
- ``shared``: the package's own folder (``EDQD_NUMBA_CACHE_DIR``), shared by copies of the same sources: copy B
  loads what copy A compiled.

Prints each round's CPU seconds (user + system of the child) for copy A and copy B, then the medians.

    python benchmarks/numba_cache.py [--rounds 3]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TREATMENTS = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")
_RUNS = """
import sys
sys.path.insert(0, sys.argv[1])
from edqd.cli import main
import edqd
assert edqd.__file__.startswith(sys.argv[1]), edqd.__file__
for t in sys.argv[4:]:
    assert main(["run", "--config", sys.argv[2], "--preset", "smoke", "--generations", "2", "--treatment", t,
                 "--seed", "0", "--out", f"{sys.argv[3]}/{t}"]) == 0
"""


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def runs_in(copy: Path, out: Path, env: dict[str, str]) -> tuple[float, float]:
    """CPU and wall seconds of one interpreter that runs every treatment briefly from ``copy``'s package."""
    cpu, wall = _child_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-c", _RUNS, str(copy), str(ROOT / "config.yaml"), str(out), *TREATMENTS],
                   env=env, check=True, capture_output=True, timeout=1800)
    return _child_cpu() - cpu, time.perf_counter() - wall


def one_round(mode: str, tmp: Path) -> tuple[float, float]:
    """(copy A's CPU s, copy B's CPU s) for one placement, from an empty cache."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    for name in ("a", "b"):
        shutil.copytree(ROOT / "src" / "edqd", tmp / name / "edqd", ignore=ignore)
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "EDQD_NUMBA_CACHE_DIR")}
    env["EDQD_NUMBA_CACHE_DIR"] = str(tmp / "cache")
    if mode == "numba":
        env["NUMBA_CACHE_DIR"] = str(tmp / "cache" / "named")
    a = runs_in(tmp / "a", tmp / "out-a", env)
    b = runs_in(tmp / "b", tmp / "out-b", env)
    print(f"{mode:>6}: copy A {a[0]:6.1f} s CPU ({a[1]:5.1f} s wall), copy B {b[0]:6.1f} s CPU ({b[1]:5.1f} s wall)",
          flush=True)
    return a[0], b[0]


def main() -> None:
    """Alternate the two placements round by round and print each round and the medians."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3, help="rounds per placement, alternated (default 3)")
    args = ap.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    got: dict[str, list[tuple[float, float]]] = {"numba": [], "shared": []}
    for r in range(args.rounds):
        for mode in (("numba", "shared") if r % 2 == 0 else ("shared", "numba")):
            with tempfile.TemporaryDirectory(prefix="edqd-numba-cache-") as d:
                got[mode].append(one_round(mode, Path(d)))
    for mode, rows in got.items():
        print(f"{mode:>6}: median copy A {statistics.median(a for a, _ in rows):.1f} s CPU, "
              f"copy B {statistics.median(b for _, b in rows):.1f} s CPU over {len(rows)} rounds")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
