"""How much CPU time Snakemake's benchmark files record for a job, with and without edqd._snakemake's sampling.

A synthetic workflow of ``--jobs`` jobs, each a Python process that keeps a core busy for ``--seconds`` and writes
the CPU time it used itself (``time.process_time``), runs ``--cores`` at a time, once as Snakemake ships and once
with the interval the project's Snakefile sets (``edqd._snakemake.benchmark_interval``). Prints, per variant and
job, the job's own CPU time, the benchmark file's ``cpu_time`` and ``mean_load``, and what the file missed.
Snakemake samples every 0.5 s for 15 s, then every 30 s, and not at the end: a job of 15-45 s is recorded at
about 15 s.

Run: ``python benchmarks/job_benchmarks.py [--jobs 2] [--seconds 25] [--cores 2]``.
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SNAKEFILE = """\
{patch}
rule all:
    input: expand("out/{{i}}.txt", i=range({jobs}))

rule burn:
    output: "out/{{i}}.txt"
    benchmark: "bench/{{i}}.tsv"
    shell: "{python} -c 'import time\\nt = time.process_time()\\nwhile time.process_time() - t < {seconds}: pass\\n"
           "open(\\"{{output}}\\", \\"w\\").write(str(time.process_time()))'"
"""
PATCH = "from edqd._snakemake import benchmark_interval\nbenchmark_interval()\n"
VARIANTS = {"snakemake as shipped": "", "sampled every 2 s": PATCH}


def run_variant(workdir: Path, patch: str, jobs: int, seconds: float, cores: int) -> list[tuple[float, float, float]]:
    """One workflow run from scratch: per job (its own CPU s, benchmark cpu_time s, benchmark mean_load %)."""
    shutil.rmtree(workdir, ignore_errors=True)
    workdir.mkdir(parents=True)
    (workdir / "Snakefile").write_text(SNAKEFILE.format(patch=patch, jobs=jobs, seconds=seconds,
                                                        python=sys.executable))
    snakemake = Path(sys.executable).with_name("snakemake")
    subprocess.run([str(snakemake), "--cores", str(cores), "--quiet", "all", "-d", str(workdir), "-s",
                    str(workdir / "Snakefile")], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")})
    out = []
    for i in range(jobs):
        own = float((workdir / "out" / f"{i}.txt").read_text())
        with open(workdir / "bench" / f"{i}.tsv") as f:
            row = next(csv.DictReader(f, delimiter="\t"))
        out.append((own, float(row["cpu_time"]), float(row["mean_load"])))
    return out


def main(argv: list[str] | None = None) -> int:
    """Run both variants and print what each benchmark file recorded."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=25.0, help="CPU seconds each job burns")
    ap.add_argument("--cores", type=int, default=2)
    a = ap.parse_args(argv)
    for name, value in (("--jobs", a.jobs), ("--seconds", a.seconds), ("--cores", a.cores)):
        if not value > 0:
            ap.error(f"{name}: got {value}, allowed: > 0")
    tmp = Path(tempfile.mkdtemp(prefix="edqd-job-benchmarks-"))
    try:
        print(f"{a.jobs} jobs of {a.seconds:g} s CPU, {a.cores} at a time")
        print(f"{'variant':<22} {'job':>3} {'own cpu s':>9} {'file cpu_time s':>15} {'missed s':>8} "
              f"{'mean_load %':>11}")
        for name, patch in VARIANTS.items():
            for i, (own, rec, load) in enumerate(run_variant(tmp / "wf", patch, a.jobs, a.seconds, a.cores)):
                print(f"{name:<22} {i:>3} {own:>9.2f} {rec:>15.2f} {own - rec:>8.2f} {load:>11.1f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
