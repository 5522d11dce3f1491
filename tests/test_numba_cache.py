"""edqd/_numba_cache.py: Numba's on-disk cache shared by copies of the same sources in other folders (issue 36).

Each case runs in a fresh interpreter on a copy of the package, as a fresh clone would: which folder Numba uses,
and whether a kernel was loaded from the cache or compiled."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "src" / "edqd"

_KERNEL = ("import sys; sys.path.insert(0, sys.argv[1]); import edqd._numba_cache, numba; "
           "from edqd._hash import table_shift; assert edqd.__file__.startswith(sys.argv[1]); "
           "table_shift(1024); s = table_shift.stats; "
           "print(numba.config.CACHE_DIR, sum(s.cache_hits.values()), sum(s.cache_misses.values()))")


def _env(**given: str) -> dict[str, str]:
    base = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "EDQD_NUMBA_CACHE_DIR")}
    return {**base, **given}


def _kernel_run(src: Path, env: dict[str, str]) -> tuple[str, int, int]:
    out = subprocess.run([sys.executable, "-c", _KERNEL, str(src)], env=env, capture_output=True, text=True,
                         check=True, timeout=300).stdout.split()
    return out[0], int(out[1]), int(out[2])


def _copies(tmp_path: Path, *names: str) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    for name in names:
        shutil.copytree(PKG, tmp_path / name / "edqd", ignore=ignore)


def test_a_copy_of_the_same_sources_elsewhere_loads_the_compiled_kernels(tmp_path):
    """Numba placed a file's cache by its absolute folder, so a fresh clone compiled every kernel again. A copy in
    another folder (new mtimes) now loads them; an edit of a file the kernels import (no kernel in it) starts
    afresh, in a folder of its own."""
    _copies(tmp_path, "a", "b", "c")
    env = _env(EDQD_NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    first = _kernel_run(tmp_path / "a", env)
    assert Path(first[0]).parent == tmp_path / "cache"
    assert first[1:] == (0, 1)  # compiled: one signature missed
    assert _kernel_run(tmp_path / "b", env) == (first[0], 1, 0)  # the same folder, loaded from it
    rule = tmp_path / "c" / "edqd" / "maps" / "_rule.py"  # no kernel in it, but the maps' kernels import it
    assert b"njit" not in rule.read_bytes()
    rule.write_text(rule.read_text() + "\n_AN_EDIT = 1\n")
    third = _kernel_run(tmp_path / "c", env)
    assert third[0] != first[0]
    assert third[1:] == (0, 1)


def test_a_numba_cache_dir_given_keeps_numbas_own_rules(tmp_path):
    """A folder the user names is used as it is, and Numba places files in it by their absolute folder: a copy
    elsewhere compiles again (as without this module)."""
    _copies(tmp_path, "a", "b")
    env = _env(NUMBA_CACHE_DIR=str(tmp_path / "mine"))
    assert _kernel_run(tmp_path / "a", env) == (str(tmp_path / "mine"), 0, 1)
    assert _kernel_run(tmp_path / "b", env) == (str(tmp_path / "mine"), 0, 1)
    assert not (tmp_path / "mine" / "edqd").exists()


def test_the_jobs_it_starts_inherit_the_shared_folder(tmp_path):
    """The folder goes into the environment: an `edqd` job or a test's subprocess uses it (and keeps it)."""
    code = "import os, edqd._numba_cache, numba; print(os.environ['NUMBA_CACHE_DIR'], numba.config.CACHE_DIR)"
    env = _env(EDQD_NUMBA_CACHE_DIR=str(tmp_path))
    parent = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True,
                            timeout=120).stdout.split()
    assert parent[0] == parent[1]
    assert Path(parent[0]).parent == tmp_path
    child = subprocess.run([sys.executable, "-c", code], env={**env, "NUMBA_CACHE_DIR": parent[0]},
                           capture_output=True, text=True, check=True, timeout=120).stdout.split()
    assert child == parent


def test_the_command_places_every_kernel_by_its_path_in_the_package(tmp_path):
    """edqd.cli imports this module before any module with a kernel (Numba picks the place at decoration)."""
    code = ("import edqd.cli, edqd.sim, edqd.maps, edqd.evo, edqd._rng, edqd._numba_cache as n; "
            "from numba.core.registry import CPUDispatcher; import sys; "
            "ds = [v for m in list(sys.modules.values()) if (m.__name__ or '').startswith('edqd') "
            "for v in vars(m).values() if isinstance(v, CPUDispatcher) "
            "and type(v._cache).__name__ != 'NullCache']; "
            "print(len(ds), sum(type(d._cache._impl.locator) is n._PackageLocator for d in ds))")
    out = subprocess.run([sys.executable, "-c", code], env=_env(EDQD_NUMBA_CACHE_DIR=str(tmp_path)),
                         capture_output=True, text=True, check=True, timeout=120).stdout.split()
    assert int(out[0]) > 20
    assert out[0] == out[1]


def test_the_closure_digest_is_remembered_per_package_content(tmp_path):
    """Parsing the kernels' import closure cost every process about 0.1 s: its digest is kept in
    <base>/closures/ under a hash of every package file, read back by the next process of the same sources, and a
    memo that holds no digest is ignored and written anew."""
    _copies(tmp_path, "a")
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import edqd._numba_cache as n, numba; "
            "print(numba.config.CACHE_DIR, n.closure_digest())")
    env = _env(EDQD_NUMBA_CACHE_DIR=str(tmp_path / "cache"))

    def folder_and_parsed() -> tuple[str, str]:
        out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "a")], env=env, capture_output=True,
                             text=True, check=True, timeout=120).stdout.split()
        return Path(out[0]).name, out[1]

    folder, parsed = folder_and_parsed()
    assert folder == parsed
    memos = list((tmp_path / "cache" / "closures").iterdir())
    assert len(memos) == 1
    assert memos[0].read_text() == parsed
    memos[0].write_text("0" * 16)  # a digest, though not this code's: it is trusted, so no parse happened
    assert folder_and_parsed() == ("0" * 16, parsed)
    memos[0].write_text("not a digest")
    assert folder_and_parsed() == (parsed, parsed)
    assert memos[0].read_text() == parsed
    cli = tmp_path / "a" / "edqd" / "cli.py"
    cli.write_text(cli.read_text() + "\n# an edit of a file no kernel imports\n")
    assert folder_and_parsed() == (parsed, parsed)  # a memo of its own, the same digest
    assert len(list((tmp_path / "cache" / "closures").iterdir())) == 2


def test_the_cache_is_keyed_by_every_file_with_a_kernel_and_what_they_import_only():
    """Every file with an ``@njit`` line is in the key, and __init__ (every import runs it); this module and
    edqd.stages, which place the cache and hold no kernel, are not: an edit of them compiles nothing again."""
    from edqd._numba_cache import kernel_files

    files = {p.relative_to(PKG).as_posix() for p in kernel_files(PKG)}
    with_kernels = {p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py")
                    if any(line.lstrip().startswith("@njit") for line in p.read_text().splitlines())}
    assert len(with_kernels) > 10
    assert with_kernels | {"__init__.py"} <= files
    assert not files & {"_numba_cache.py", "stages.py", "cli.py"}
