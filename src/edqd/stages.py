"""What each workflow step runs: the edqd source files in its import closure, and a hash of them.

Snakemake reruns a job when its ``params`` change, not when the package its command imports changes, so each
rule carries ``stage_hash(subcommand)``: an edit of a file that the step's command can import reruns the step
(and what follows), an edit of any other file reruns nothing. The set is computed from the sources, so it cannot
drift from them as a hand-kept list did.

The entry point of a step is its subcommand's function in ``edqd/cli.py``, ``cmd_<subcommand>`` (``-`` as
``_``). Its closure starts from what every subcommand runs (cli.py's module-level code, ``main``,
``build_parser`` and the helpers they reach, but no other ``cmd_`` function) and what ``cmd_<subcommand>``
reaches (its own imports and those of the cli.py helpers it names); from there every ``edqd`` module that any
reached module imports, at its top or inside a function (a lazy import counts: the step may run it), and the
``__init__.py`` of every package on the way (Python runs them first). ``edqd/cli.py`` itself is part of every
step: it holds the step's code. Only ``edqd.*`` is followed; the third-party packages are pinned by
environment.lock instead. Imports by a computed name (``importlib.import_module(name)``) are not seen; the
package has them only in the ``__getattr__`` of ``edqd.viz`` and ``edqd.analysis`` (their public names, imported
on first use), through which the package's own code imports nothing.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from collections.abc import Iterable
from pathlib import Path

PACKAGE = "edqd"
CLI = "edqd.cli"
ENTRY_PREFIX = "cmd_"


def _module_file(src: Path, name: str) -> Path | None:
    """The file of module ``name`` (``edqd.a.b``) under ``src`` (the package's directory), or None."""
    parts = name.split(".")[1:]
    base = src.joinpath(*parts)
    for f in (base.with_suffix(".py") if parts else None, base / "__init__.py"):
        if f is not None and f.is_file():
            return f
    return None


@functools.cache
def _parse(path: Path, mtime_ns: int, size: int) -> ast.Module:
    return ast.parse(path.read_bytes(), filename=str(path))


def _tree(path: Path) -> ast.Module:
    st = path.stat()
    return _parse(path, st.st_mtime_ns, st.st_size)


@functools.cache
def _file_imports(path: Path, mtime_ns: int, size: int, module: str, src: Path) -> frozenset[str]:
    return frozenset(_imported(_parse(path, mtime_ns, size), module, path.name == "__init__.py", src))


def _imported(node: ast.AST, module: str, is_package: bool, src: Path) -> set[str]:
    """The ``edqd`` modules that the import statements in ``node`` (walked whole) name, their packages included."""
    names: set[str] = set()
    for n in ast.walk(node):
        if isinstance(n, ast.Import):
            names.update(a.name for a in n.names)
        elif isinstance(n, ast.ImportFrom):
            if n.level:
                package = module.split(".") if is_package else module.split(".")[:-1]
                base_parts = package[: len(package) - (n.level - 1)]
                base = ".".join([*base_parts, *([n.module] if n.module else [])])
            else:
                base = n.module or ""
            names.add(base)
            # `from edqd.sim import _kernels`: a submodule, if there is one of that name
            names.update(f"{base}.{a.name}" for a in n.names if a.name != "*")
    return {m for name in names for m in _with_packages(name, src)}


def _with_packages(name: str, src: Path) -> set[str]:
    """``name`` and the packages above it (``import edqd.a.b`` runs edqd/a/__init__.py), those that are files."""
    if name != PACKAGE and not name.startswith(PACKAGE + "."):
        return set()
    parts = name.split(".")
    prefixes = (".".join(parts[:i]) for i in range(1, len(parts) + 1))
    return {p for p in prefixes if _module_file(src, p) is not None}


def module_closure(roots: Iterable[str], src: Path, opaque: Iterable[str] = ()) -> set[str]:
    """Every ``edqd`` module that importing ``roots`` can import, lazily or not, the roots included.

    ``src`` is the package's directory (``.../src/edqd``); a root or import that names no file there is left
    out (e.g. a name imported from a module rather than a submodule). The imports of an ``opaque`` module are
    not followed (cli.py: what a step reaches of it is found function by function).
    """
    opaque = set(opaque)
    todo = [r for r in roots if _module_file(src, r) is not None]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = _module_file(src, name)
        assert path is not None
        todo.extend(_with_packages(name, src) - seen)
        if name in opaque:
            continue
        st = path.stat()
        todo.extend(_file_imports(path, st.st_mtime_ns, st.st_size, name, src) - seen)
    return seen


def _entry_roots(subcommand: str, src: Path) -> set[str]:
    """The ``edqd`` modules that cli.py imports on the way to ``cmd_<subcommand>``, and cli.py itself."""
    cli_file = _module_file(src, CLI)
    if cli_file is None:
        raise FileNotFoundError(f"{src}: no cli.py")
    tree = _tree(cli_file)
    defs: dict[str, ast.AST] = {
        n.name: n for n in tree.body if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
    }
    entry = ENTRY_PREFIX + subcommand.replace("-", "_")
    if entry not in defs:
        raise KeyError(f"edqd {subcommand}: cli.py has no function {entry}")
    # what every subcommand runs: module-level code, main and build_parser; then what the entry point names
    reached: list[ast.AST] = [n for n in tree.body if not isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef
                                                                         | ast.ClassDef)]
    reached += [defs[n] for n in ("main", "build_parser") if n in defs]
    reached.append(defs[entry])
    done: set[int] = set()
    roots = {CLI}
    while reached:
        node = reached.pop()
        if id(node) in done:
            continue
        done.add(id(node))
        roots |= _imported(node, CLI, False, src)
        for n in ast.walk(node):
            name = n.id if isinstance(n, ast.Name) else None
            if name in defs and (not name.startswith(ENTRY_PREFIX) or name == entry):
                reached.append(defs[name])
    return roots


def stage_modules(subcommand: str, src: Path) -> set[str]:
    """The ``edqd`` modules that ``edqd <subcommand>`` can import (dotted names)."""
    return module_closure(_entry_roots(subcommand, src), src, opaque={CLI})


def stage_files(subcommand: str, src: Path) -> list[Path]:
    """The source files of ``edqd <subcommand>``'s import closure, sorted by their path under ``src``."""
    files = {_module_file(src, m) for m in stage_modules(subcommand, src)}
    return sorted((f for f in files if f is not None), key=lambda f: f.relative_to(src).as_posix())


def stage_hash(subcommand: str, src: Path) -> str:
    """SHA-256 (16 hex digits) of the files of ``edqd <subcommand>``, by path and content.

    A touch or a checkout changes nothing; an edit of one of these files changes the hash.
    """
    src = Path(src)
    h = hashlib.sha256()
    for f in stage_files(subcommand, src):
        h.update(f.relative_to(src).as_posix().encode() + b"\0")
        h.update(f.read_bytes() + b"\0")
    return h.hexdigest()[:16]
