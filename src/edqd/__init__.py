"""edqd: a reproduction of EDQD (Hart, Steyven, Paechter, GECCO 2018).

Subpackages:
    sim       the Numba swarm simulator (arena, sensors, motion, tokens, radio contacts)
    maps      the MAP-Elites maps: LocalMaps, descriptor and binning, the elite rule, insert, merge, the
              swarm-map, n_occ, coverage and QD-score (one library for evolution, the run and the analysis)
    evo       the treatments, the generation boundary (selection) and variation
    analysis  the expressed map, precision, optimum, the statistical test chain, tables and figures
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"


def _kernel_source_digest() -> str:
    """A hash of every source file that holds Numba kernels.

    Numba's on-disk cache is invalidated only by a change to the file of the cached function itself,
    not to the kernels it calls from other files; a stale cache would silently run old code. Keying
    the cache directory by the kernels' sources makes any edit start from a fresh cache.
    """
    h = hashlib.sha256()
    root = Path(__file__).parent
    for p in sorted(root.rglob("*.py")):
        text = p.read_bytes()
        if b"njit" in text:
            h.update(str(p.relative_to(root)).encode())
            h.update(text)
    return h.hexdigest()[:16]


def _configure_numba_cache() -> None:
    """Numba's cache folder for any import of the package (a benchmark script's too).

    The `edqd` command and the tests then move to a folder shared by every clone of the same code
    (edqd._numba_cache, which no workflow step imports, so that placing the cache reruns nothing).
    """
    base = Path(os.environ.get("EDQD_NUMBA_CACHE_DIR", Path.home() / ".cache" / "edqd" / "numba"))
    path = str(base / _kernel_source_digest())
    os.environ.setdefault("NUMBA_CACHE_DIR", path)
    import numba

    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]


_configure_numba_cache()
