"""benchmarks/perf_kernels.py: perf's samples attributed to Numba's functions (no perf needed here)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "perf_kernels.py"
_spec = importlib.util.spec_from_file_location("edqd_bench_perf_kernels", _PATH)
P = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = P
_spec.loader.exec_module(P)


def test_numba_symbols_read_as_dotted_names():
    assert P.short_name("_ZN4edqd3sim8_kernels5movesB3v61B46c8tJTIeFIjxB2IKSgI4CrvSCKg1MMbCQQPKkLTj8NAE_3dE5Arr"
                        ) == "edqd.sim._kernels.moves"
    assert P.short_name("_ZN4edqd3sim8_kernels15controller_stepB3v72B46c8tJ") == "edqd.sim._kernels.controller_step"
    assert P.short_name("cfunc._ZN4edqd3sim8_kernels14run_iterationsB3v6") == "cfunc.edqd.sim._kernels.run_iterations"
    assert P.short_name("__sincos_fma") == "__sincos_fma"


def test_samples_go_to_the_function_that_holds_them_or_to_their_library():
    moves, ctl = "_ZN4edqd3sim8_kernels5movesB3v6", "_ZN4edqd3sim8_kernels15controller_stepB3"
    symbols = [(0x2000, ctl), (0x1000, moves)]  # unsorted on purpose
    jit = "(/tmp/perf-123.map)"
    samples = [(0x1000, jit), (0x1FFF, jit), (0x2000, jit), (0x2500, jit), (0x0FFF, jit),
               (0x7F00, "(/usr/lib/x86_64-linux-gnu/libm.so.6)")]
    counts = P.attribute(samples, symbols)
    assert counts == {"edqd.sim._kernels.moves": 2, "edqd.sim._kernels.controller_step": 2, "[JIT, unlisted]": 1,
                      "libm.so.6": 1}


def test_hot_spots_count_a_functions_samples_per_address_and_per_block():
    jit = "(/tmp/perf-123.map)"
    samples = [(0x1000, jit), (0x1000, jit), (0x107F, jit), (0x1080, jit), (0x1100, jit), (0x0FFF, jit),
               (0x1005, "(/usr/lib/x86_64-linux-gnu/libm.so.6)")]
    at, blocks = P.hot_spots(samples, base=0x1000, size=0x100)
    assert at == {0x1000: 2, 0x107F: 1, 0x1080: 1}  # 0x1100 is past the end, 0x0FFF before, libm not JIT code
    assert blocks == {0: 3, 0x80: 1}
