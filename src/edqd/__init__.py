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
import re
from pathlib import Path

__version__ = "0.1.0"


_ROOT = Path(__file__).parent
_IMPORT = re.compile(rb"^[ \t]*(?:from[ \t]+edqd((?:\.\w+)*)[ \t]+import[ \t]+(?:\(([^)]*)\)|([\w \t,]+))"
                     rb"|import[ \t]+edqd((?:\.\w+)+))", re.M)
"""``from edqd.X import a, b`` (or ``(a, b)`` over lines) and ``import edqd.X``: the package's own imports."""


def _package_file(module: str) -> Path | None:
    """The source file of ``edqd<module>`` (``module`` is ``""`` or ``.a.b``), if it is one of the package."""
    base = _ROOT.joinpath(*module.split(".")[1:])
    for p in (base.with_suffix(".py") if module else None, base / "__init__.py"):
        if p is not None and p.is_file():
            return p
    return None


def _kernel_source_digest() -> str:
    """A hash of every source file that holds Numba kernels, and of every package file they import.

    Numba's on-disk cache is invalidated only by a change to the file of the cached function itself, not to the
    kernels it calls from other files nor to the constants it imports (a kernel freezes a global's value when it
    compiles); a stale cache would silently run old code. Keying the cache directory by these sources makes any
    edit of them start from a fresh cache, and lets two copies of the same sources share one (_PackageLocator).
    """
    todo = [p for p in sorted(_ROOT.rglob("*.py")) if b"njit" in p.read_bytes()]
    seen: set[Path] = set()
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        for m in _IMPORT.finditer(p.read_bytes()):
            module = (m.group(4) if m.group(1) is None else m.group(1)).decode()
            names = (m.group(2) or m.group(3) or b"").decode().replace(",", " ").split()
            for mod in (module, *(f"{module}.{n}" for n in names if n != "as")):  # `from edqd.x import submodule`
                f = _package_file(mod)
                if f is not None and f not in seen:
                    todo.append(f)
    h = hashlib.sha256()
    for p in sorted(seen):
        h.update(str(p.relative_to(_ROOT)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _configure_numba_cache() -> None:
    base = Path(os.environ.get("EDQD_NUMBA_CACHE_DIR", Path.home() / ".cache" / "edqd" / "numba"))
    given = "NUMBA_CACHE_DIR" in os.environ
    os.environ.setdefault("NUMBA_CACHE_DIR", str(base / _kernel_source_digest()))
    import numba

    numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
    if not given:
        from numba.core.caching import CacheImpl

        CacheImpl._locator_classes.insert(0, _package_locator())


def _package_locator() -> type:
    """Numba's locator for NUMBA_CACHE_DIR, with the package's files placed by their path inside the package.

    Numba places a file's cache by its absolute folder, so a fresh clone of the same code elsewhere (CI, a second
    working tree) compiled every kernel again. Inside our folder keyed by the kernels' sources and their imports
    (_kernel_source_digest) the path within the package is enough; Numba still checks each file's own content
    hash, the numba version and the CPU before it loads a kernel. Files outside the package keep Numba's rule.
    """
    from numba.core.caching import UserProvidedCacheLocator

    class _PackageLocator(UserProvidedCacheLocator):
        @classmethod
        def get_suitable_cache_subpath(cls, py_file: str) -> str:
            rel = Path(py_file).resolve().parent.relative_to(_ROOT.resolve())
            return "/".join(("edqd", *rel.parts))

        @classmethod
        def from_function(cls, py_func, py_file):  # Numba's signature
            if not Path(py_file).resolve().is_relative_to(_ROOT.resolve()):
                return None
            return super().from_function(py_func, py_file)

    return _PackageLocator


_configure_numba_cache()
