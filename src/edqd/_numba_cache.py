"""Numba's on-disk cache shared by every copy of the same sources: a fresh clone, CI, a second working tree.

``edqd/__init__.py`` points NUMBA_CACHE_DIR at ``<base>/<a hash of the files with kernels>``, and inside it Numba
places each file's compiled kernels by the file's absolute folder: a clone elsewhere compiled every kernel again
(about 8 of the test suite's minutes on a fresh clone). ``share_across_clones`` makes two changes, only where
NUMBA_CACHE_DIR is that folder of ours (one a user sets keeps Numba's own rules):

- the folder is keyed by the files with kernels *and every package file they can import* (the import closure of
  ``edqd.stages``): Numba checks only the cached function's own file, but a kernel inlines the kernels it calls
  from other files and freezes the constants it imports, so an edit of those must start from a fresh cache too;
- inside it, the package's files are placed by their path within the package, so copies of the same sources
  elsewhere share one cache. Numba still checks each file's content hash, its own version and the CPU before it
  loads a kernel.

The key's digest is remembered per package content (remembered_closure_digest): only the first process of new
sources parses the import closure.

Importing this module runs it; it must run before any module with a kernel is imported (Numba picks a kernel's
cache place when its decorator runs): ``edqd.cli`` and the test suite's conftest import it first. It is in no
workflow step (no step imports it): where compiled code is kept changes no output, so an edit here reruns nothing.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

from numba.core.caching import CacheImpl, UserProvidedCacheLocator

from edqd.stages import closure_files

_ROOT = Path(__file__).resolve().parent
_OURS = re.compile(r"[0-9a-f]{16}")
"""The name of a cache folder that edqd/__init__.py or share_across_clones chose (a 16-digit hash)."""


def cache_base() -> Path:
    """Where the hashed cache folders live: $EDQD_NUMBA_CACHE_DIR, else ~/.cache/edqd/numba (as edqd/__init__.py)."""
    return Path(os.environ.get("EDQD_NUMBA_CACHE_DIR", Path.home() / ".cache" / "edqd" / "numba"))


def _module_name(path: Path, src: Path) -> str:
    parts = path.relative_to(src).with_suffix("").parts
    return ".".join(("edqd", *(parts[:-1] if parts[-1] == "__init__" else parts)))


_KERNEL = re.compile(rb"^[ \t]*@njit\b", re.M)
"""A line that decorates a kernel (every kernel of the package is an ``@njit``), not a mention of the word."""


def kernel_files(src: Path = _ROOT) -> list[Path]:
    """Every package file that holds a Numba kernel, and every package file that one of them can import.

    This module and edqd.stages are not among them (no kernel imports them): an edit of either keeps the cache.
    """
    kernels = [_module_name(p, src) for p in sorted(src.rglob("*.py")) if _KERNEL.search(p.read_bytes())]
    return closure_files(kernels, src)


def closure_digest(src: Path = _ROOT) -> str:
    """A hash of kernel_files' paths within the package and their bytes: the name of the shared cache folder.

    Bytes, not meaning (as the stage hash): Numba's own check of a kernel's file is over its bytes too.
    """
    h = hashlib.sha256()
    for p in kernel_files(src):
        h.update(p.relative_to(src).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def _sources_digest(src: Path) -> str:
    """A hash of every package file's path within the package and its bytes: the memo's key for closure_digest.

    It reads the files but parses none of them: the parse of the kernels' import closure is what the memo saves.
    """
    h = hashlib.sha256()
    for p in sorted(src.rglob("*.py")):
        h.update(p.relative_to(src).as_posix().encode() + b"\0")
        h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()[:16]


def remembered_closure_digest(src: Path = _ROOT) -> str:
    """closure_digest(src), remembered in ``<cache_base()>/closures/<a hash of every package file>``.

    closure_digest is a function of the package files' paths and bytes alone, so the same files give it again
    without parsing them. A memo that does not hold a digest is ignored and written anew; one that cannot be
    written costs only the parse next time.
    """
    memo = cache_base() / "closures" / _sources_digest(src)
    try:
        text = memo.read_text(encoding="ascii")
        if _OURS.fullmatch(text):
            return text
    except (OSError, UnicodeError):
        pass
    digest = closure_digest(src)
    try:
        memo.parent.mkdir(parents=True, exist_ok=True)
        part = memo.with_name(f"{memo.name}.{os.getpid()}.part")
        part.write_text(digest, encoding="ascii")
        os.replace(part, memo)  # whole or absent: two processes may write the same memo at once
    except OSError:
        pass
    return digest


def share_across_clones() -> bool:
    """Use the shared cache folder and place the package's kernels in it by their path within the package.

    Returns False (and changes nothing) where NUMBA_CACHE_DIR is not a folder of ours. Exported to the
    environment, so the jobs and tests it starts use the same folder.
    """
    import numba

    current = Path(os.environ.get("NUMBA_CACHE_DIR", ""))
    if current.parent != cache_base() or not _OURS.fullmatch(current.name):
        return False
    path = str(cache_base() / remembered_closure_digest())
    os.environ["NUMBA_CACHE_DIR"] = path
    numba.config.CACHE_DIR = path
    if _PackageLocator not in CacheImpl._locator_classes:
        CacheImpl._locator_classes.insert(0, _PackageLocator)
    return True


class _PackageLocator(UserProvidedCacheLocator):
    """Numba's locator for NUMBA_CACHE_DIR, with a package file placed by its folder within the package."""

    @classmethod
    def get_suitable_cache_subpath(cls, py_file: str) -> str:
        return "/".join(("edqd", *Path(py_file).resolve().parent.relative_to(_ROOT).parts))

    @classmethod
    def from_function(cls, py_func, py_file):  # Numba's signature
        if not Path(py_file).resolve().is_relative_to(_ROOT):
            return None  # not ours: the next of Numba's locators
        return super().from_function(py_func, py_file)


share_across_clones()
