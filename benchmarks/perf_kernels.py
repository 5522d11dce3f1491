"""Where the simulator's time goes, by compiled kernel: Linux ``perf`` samples attributed to Numba's functions.

``perf report`` alone cannot name Numba's code: it is compiled in memory, and perf sees anonymous addresses
(``[JIT] tid ...``). This script runs a workload under ``perf record -e cpu-clock`` (a software clock, so it also
works in VMs without hardware counters), and the measured process writes the address of every function that its
compiled simulator holds (from Numba's code library; for that it compiles into a fresh, temporary Numba cache,
since a library loaded from the cache has no module to list). Each sample is then given to the function whose
code holds it, or to its shared library (libm: ``sin``/``cos``/``exp``). It prints the share of the simulator's
samples (compiled kernels and libm; not Python, the compiler or the kernel) per function and per library.

Kernels inlined into their caller (``inline="always"``) count as the caller's. A sample's share is where the
processor was, not what removing that code would save: work that overlaps other work costs less than its share
(replacing libm's ``sincos`` with an inline polynomial, 10 % of the samples, saved nothing measurable).

Run: ``python benchmarks/perf_kernels.py [--workload evolved-m3|evolved-medea|random] [--generations 60]
[--freq 2000] [--annotate moves]``; needs ``perf`` (Debian's ``linux-perf``) and permission to sample this process.

``--annotate NAME`` also prints where inside the compiled function ``NAME`` (``moves``, ``controller_step``, ...)
the samples fell: its hottest 128-byte blocks of code and instructions, disassembled by ``objdump`` from the
process's memory. A software clock's sample names the instruction that was to retire next, so a long-latency
instruction (a load, a square root) puts its samples on the one after it.
"""

from __future__ import annotations

import argparse
import bisect
import collections
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
SIM_DSOS = ("libm.so",)  # shared libraries whose samples are the simulator's (the kernels call libm)


def short_name(symbol: str) -> str:
    """The dotted name of a function from Numba's mangled symbol: ``edqd.sim._kernels.moves`` for ``_ZN4edqd3sim...``.

    Itanium mangling: lengths and names, then ABI tags (dropped); a ``cfunc.`` wrapper keeps its prefix; other
    names come back as they are.
    """
    prefix = ""
    for p in ("cfunc.",):
        if symbol.startswith(p):
            prefix, symbol = p, symbol[len(p):]
    if not symbol.startswith("_ZN"):
        return prefix + symbol
    s, k, parts = symbol, 3, []
    while k < len(s) and s[k].isdigit():
        j = k
        while j < len(s) and s[j].isdigit():
            j += 1
        n = int(s[k:j])
        parts.append(s[j:j + n])
        k = j + n
    return prefix + ".".join(parts) if parts else prefix + symbol


def is_jit(dso: str) -> bool:
    """Whether perf's shared-object field names code compiled in memory (Numba's), not a library's."""
    return "perf-" in dso or "[JIT]" in dso


def attribute(samples: list[tuple[int, str]], symbols: list[tuple[int, str]]) -> collections.Counter[str]:
    """Samples (address, shared object) counted per compiled function, or per shared library.

    A JIT address goes to the function that starts nearest at or below it; one that no listed function holds
    counts as ``[JIT, unlisted]``.
    """
    symbols = sorted(symbols)
    starts = [a for a, _ in symbols]
    counts: collections.Counter[str] = collections.Counter()
    for ip, dso in samples:
        if is_jit(dso):
            k = bisect.bisect_right(starts, ip) - 1
            ok = k >= 0 and (k + 1 == len(starts) or ip < starts[k + 1]) and ip - starts[k] < 1 << 20
            counts[short_name(symbols[k][1]) if ok else "[JIT, unlisted]"] += 1
        else:
            counts[os.path.basename(dso.strip("()"))] += 1
    return counts


def hot_spots(samples: list[tuple[int, str]], base: int, size: int, block: int = 128
              ) -> tuple[collections.Counter[int], collections.Counter[int]]:
    """JIT samples inside [base, base + size): counted per address, and per ``block``-byte block (its offset)."""
    at = collections.Counter(ip for ip, dso in samples if is_jit(dso) and base <= ip < base + size)
    blocks: collections.Counter[int] = collections.Counter()
    for ip, n in at.items():
        blocks[(ip - base) // block * block] += n
    return at, blocks


def print_annotation(name: str, code: bytes, base: int, samples: list[tuple[int, str]], top: int = 12) -> None:
    """The hottest blocks and instructions of function ``name`` (its machine code ``code``, loaded at ``base``)."""
    at, blocks = hot_spots(samples, base, len(code))
    total = sum(at.values())
    print(f"\n{name}: {total} samples; hottest 128-byte blocks (offset from the function's start)")
    for off, n in blocks.most_common(top):
        print(f"  +{off:#07x}  {n:>7} {100 * n / max(total, 1):>6.1f}%")
    objdump = shutil.which("objdump")
    if objdump is None:
        print("  (no objdump: Debian's binutils disassembles the instructions)")
        return
    with tempfile.NamedTemporaryFile(suffix=".bin") as f:
        f.write(code)
        f.flush()
        dis = subprocess.run([objdump, "-D", "-b", "binary", "-mi386:x86-64", f"--adjust-vma={base}", f.name],
                             capture_output=True, text=True, check=True).stdout
    text = {}
    for line in dis.splitlines():
        addr, _, rest = line.strip().partition(":")
        try:
            text[int(addr, 16)] = rest.split("\t")[-1].strip()
        except ValueError:
            continue
    print("  hottest instructions (the sample falls on the instruction after a slow one)")
    for ip, n in at.most_common(top):
        print(f"  +{ip - base:#07x}  {n:>7} {100 * n / max(total, 1):>6.1f}%  {text.get(ip, '?')}")


def child(a: argparse.Namespace) -> None:
    """The measured process: warm up (compile), list the compiled functions, run the workload."""
    sys.path.insert(0, str(HERE))
    import _workloads

    from edqd.sim import _kernels as kernels

    if a.workload == "random":
        sw = _workloads.random_swarm(_workloads.scaled_config(a.robots), 1)
    else:
        sw = _workloads.evolved_run(_workloads.TREATMENTS[a.workload], a.robots).swarm
    _workloads.lifetime_without_evolution(sw, 800)  # compiles
    symbols = []
    for cres in kernels.run_iterations.overloads.values():
        lib = cres.library
        for f in lib._final_module.functions:  # Numba keeps the linked module there
            if not f.is_declaration:
                addr = lib.get_pointer_to_function(f.name)
                if addr:
                    symbols.append((addr, f.name))
    Path(a.symbols).write_text(json.dumps(symbols))
    if a.annotate:  # the function's code, from its start to the next function's (at most 1 MiB)
        import ctypes

        ss = sorted(symbols)
        for k, (addr, name) in enumerate(ss):
            if short_name(name).split(".")[-1] == a.annotate:
                end = ss[k + 1][0] if k + 1 < len(ss) else addr + (1 << 16)
                Path(a.symbols + ".code").write_bytes(ctypes.string_at(addr, min(end - addr, 1 << 20)))
                Path(a.symbols + ".base").write_text(str(addr))
                break
    for _ in range(a.generations):
        _workloads.lifetime_without_evolution(sw, 800)


def main() -> None:
    """Record, attribute and print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workload", default="evolved-m3", choices=["random", "evolved-m3", "evolved-medea"])
    ap.add_argument("--robots", type=int, default=200)
    ap.add_argument("--generations", type=int, default=60, help="lifetimes of 800 iterations sampled")
    ap.add_argument("--freq", type=int, default=2000, help="samples per second")
    ap.add_argument("--annotate", metavar="NAME", help="also the hot spots inside this compiled function (moves, ...)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--symbols", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.generations < 1 or a.freq < 1 or a.robots < 1:
        ap.error("--generations, --freq and --robots must be >= 1")
    if a.child:
        child(a)
        return
    perf = shutil.which("perf")
    if perf is None:
        sys.exit("perf_kernels: `perf` not found (Debian: apt-get install linux-perf)")
    with tempfile.TemporaryDirectory(prefix="perf-kernels-") as tmp:
        data, syms = Path(tmp) / "perf.data", Path(tmp) / "symbols.json"
        env = {**os.environ, "EDQD_NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}  # compile: the library has its module
        cmd = [perf, "record", "-q", "-e", "cpu-clock", "-F", str(a.freq), "-o", str(data), sys.executable,
               str(Path(__file__).resolve()), "--child", "--symbols", str(syms), "--workload", a.workload,
               "--robots", str(a.robots), "--generations", str(a.generations)]
        cmd += ["--annotate", a.annotate] if a.annotate else []
        p = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if p.returncode != 0 or not syms.exists():
            sys.exit(f"perf_kernels: the recording failed ({p.returncode}; is sampling allowed? see "
                     f"/proc/sys/kernel/perf_event_paranoid):\n{p.stderr[-3000:]}")
        out = subprocess.run([perf, "script", "-i", str(data), "-F", "ip,dso"], capture_output=True, text=True,
                             check=True).stdout
        samples = []
        for line in out.splitlines():
            parts = line.split(None, 1)
            if len(parts) == 2:
                samples.append((int(parts[0], 16), parts[1]))
        counts = attribute(samples, [tuple(s) for s in json.loads(syms.read_text())])
        code = Path(str(syms) + ".code")
        annotation = (code.read_bytes(), int(Path(str(syms) + ".base").read_text())) if code.exists() else None
    sim = {k: v for k, v in counts.items() if k.startswith(("edqd.", "cfunc.", "[JIT")) or k.startswith(SIM_DSOS)}
    total = sum(sim.values())
    print(f"{a.workload}, {a.robots} robots, {a.generations} lifetimes: {total} samples of the simulator "
          f"({sum(counts.values())} in all, the rest Python, the compiler and the OS)")
    print(f"{'function or library':<48} {'samples':>8} {'share':>7}")
    for k, v in sorted(sim.items(), key=lambda kv: -kv[1]):
        print(f"{k:<48} {v:>8} {100 * v / max(total, 1):>6.1f}%")
    if a.annotate:
        if annotation is None:
            sys.exit(f"perf_kernels: no compiled function named {a.annotate!r} in the simulator")
        print_annotation(a.annotate, *annotation, samples)


if __name__ == "__main__":
    main()
