"""The package itself (edqd/__init__.py): importing it points Numba's on-disk cache at a folder keyed by the sources
of the kernels, so that an edit to any kernel starts from a fresh cache; a NUMBA_CACHE_DIR given wins."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

_PRINT = "import os, numba, edqd; print(os.environ['NUMBA_CACHE_DIR']); print(numba.config.CACHE_DIR)"


def _cache_dirs(env: dict[str, str]) -> list[str]:
    base = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "EDQD_NUMBA_CACHE_DIR")}
    out = subprocess.run([sys.executable, "-c", _PRINT], env={**base, **env}, capture_output=True, text=True,
                         check=True, timeout=120).stdout
    return out.split()


def test_the_cache_folder_is_keyed_by_the_kernels_sources(tmp_path):
    env_dir, numba_dir = _cache_dirs({"EDQD_NUMBA_CACHE_DIR": str(tmp_path)})
    assert env_dir == numba_dir
    assert Path(env_dir).parent == tmp_path
    assert re.fullmatch(r"[0-9a-f]{16}", Path(env_dir).name)
    assert _cache_dirs({"EDQD_NUMBA_CACHE_DIR": str(tmp_path)})[0] == env_dir  # the same sources, the same key


def test_a_numba_cache_dir_given_is_kept(tmp_path):
    assert _cache_dirs({"NUMBA_CACHE_DIR": str(tmp_path / "mine")}) == [str(tmp_path / "mine")] * 2


def test_no_module_imports_another_modules_private_names():
    """A private name (``_x``) is its module's own: another module that needs it gets a public name (issue 36)."""
    import ast

    src = Path(__file__).resolve().parents[1] / "src"
    found = []
    for path in sorted((src / "edqd").rglob("*.py")):
        module = ".".join(path.relative_to(src).with_suffix("").parts).removesuffix(".__init__")
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("edqd") and node.module != module:
                own_package = module.startswith(node.module + ".")  # its package's private submodule: its own
                found += [f"{module}: from {node.module} import {a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__")
                          and not (own_package and (src / node.module.replace(".", "/") / f"{a.name}.py").exists())]
    assert found == []
