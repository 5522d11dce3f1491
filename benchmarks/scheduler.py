"""What Snakemake's scheduler itself costs, with and without edqd._snakemake's one re-evaluation timer.

A synthetic workflow of ``--jobs`` jobs that only sleep (three small inputs each, as a run of the battery has)
runs on 2 cores, alternately as Snakemake ships and with the workaround the project's Snakefile applies. The
jobs use no CPU, so the CPU time of the Snakemake process and its children is the scheduler's. Prints, per
variant, the median wall and CPU time over the rounds, and the CPU ratio.

Run: ``python benchmarks/scheduler.py [--jobs 150] [--sleep 0.5] [--rounds 3]``.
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

SNAKEFILE = """\
{patch}
rule all:
    input: expand("out/{{i}}.txt", i=range({jobs}))

rule one:
    input: "in/a.txt", "in/b.txt", "in/c.txt"
    output: "out/{{i}}.txt"
    shell: "sleep {sleep}; touch {{output}}"
"""
PATCH = "from edqd._snakemake import one_reevaluation_timer\none_reevaluation_timer()\n"
VARIANTS = {"snakemake as shipped": "", "one re-evaluation timer": PATCH}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(workdir: Path, patch: str, jobs: int, sleep: float, cores: int) -> tuple[float, float]:
    """One workflow run from scratch: (wall seconds, CPU seconds of Snakemake and its jobs)."""
    shutil.rmtree(workdir, ignore_errors=True)
    (workdir / "in").mkdir(parents=True)
    for name in "abc":
        (workdir / "in" / f"{name}.txt").write_text(name)
    (workdir / "Snakefile").write_text(SNAKEFILE.format(patch=patch, jobs=jobs, sleep=sleep))
    snakemake = Path(sys.executable).with_name("snakemake")
    cmd = [str(snakemake), "--cores", str(cores), "--quiet", "all", "-d", str(workdir), "-s",
           str(workdir / "Snakefile")]
    cpu0, t0 = _children_cpu(), time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")})
    return time.perf_counter() - t0, _children_cpu() - cpu0


def main(argv: list[str] | None = None) -> int:
    """Alternate the two variants for --rounds rounds and print the medians."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=150, help="jobs in the synthetic workflow (the paper: 150 runs)")
    ap.add_argument("--sleep", type=float, default=0.5, help="seconds each job sleeps")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--cores", type=int, default=2)
    args = ap.parse_args(argv)
    results: dict[str, list[tuple[float, float]]] = {v: [] for v in VARIANTS}
    with tempfile.TemporaryDirectory(prefix="edqd-scheduler-") as tmp:
        for r in range(args.rounds):
            for name, patch in VARIANTS.items():  # alternating, so that a change of load hits both
                wall, cpu = run_once(Path(tmp) / "wf", patch, args.jobs, args.sleep, args.cores)
                results[name].append((wall, cpu))
                print(f"round {r + 1}: {name}: wall {wall:.1f} s, CPU {cpu:.2f} s", flush=True)
    print(f"\n{args.jobs} jobs sleeping {args.sleep} s on {args.cores} cores, median of {args.rounds} rounds:")
    print("| variant | wall_s | cpu_s | cpu_per_job_ms |\n|---|---|---|---|")
    med = {}
    for name, rows in results.items():
        wall = statistics.median(w for w, _ in rows)
        cpu = statistics.median(c for _, c in rows)
        med[name] = cpu
        print(f"| {name} | {wall:.1f} | {cpu:.2f} | {1000 * cpu / args.jobs:.1f} |")
    a, b = med["snakemake as shipped"], med["one re-evaluation timer"]
    print(f"\nCPU as shipped / with one timer: {a / b:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
