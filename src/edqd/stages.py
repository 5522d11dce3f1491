"""What each workflow step runs: the edqd source files in its import closure, and a hash of their code.

Snakemake reruns a job when its ``params`` change, not when the package its command imports changes, so each
rule carries ``stage_hash(subcommand)``: an edit of the code of a file that the step's command can import reruns
the step (and what follows), an edit of any other file, or of a comment or docstring, reruns nothing. The set is
computed from the sources, so it cannot drift from them as a hand-kept list did.

The entry point of a step is its step module, ``edqd/steps/<subcommand>.py`` (``-`` as ``_``): its ``Settings``
and ``main``. Its closure is every ``edqd`` module that the step module imports, and that any reached module
imports, at its top or inside a function (a lazy import counts: the step may run it), and the ``__init__.py`` of
every package on the way (Python runs them first). ``edqd/cli.py`` is in no step: it is the parser and a dispatch
table that imports the step modules by name, so its help texts and flags rerun nothing (its flags' defaults and
ranges are the step modules'). Only ``edqd.*`` is followed; the third-party packages are pinned by
environment.lock instead. Imports by a computed name (``importlib.import_module(name)``) are not seen; the
package has them only in cli.py's dispatch and in the ``__getattr__`` of ``edqd.viz`` and ``edqd.analysis`` (their
public names, imported on first use), through which the package's own code imports nothing.

The hash is over each file's path and its meaning, not its bytes: the syntax tree (``ast.dump`` without line
numbers, so comments, blank lines and formatting are not in it) with every statement that is a string alone
(docstrings, attribute docstrings) removed. A docstring is part of a program's output only through ``__doc__``
(or ``inspect.getdoc``): if any file of a step names either, every file of that step keeps its docstrings in the
hash (no step does now: cli.py, whose description is its ``__doc__``, is in no step). The tree's form is Python's
own, so another Python version (environment.lock pins it) may hash every step anew; so did the change from bytes
to code (every stage's hash changed once then).
"""

from __future__ import annotations

import ast
import functools
import hashlib
from collections.abc import Iterable
from pathlib import Path

PACKAGE = "edqd"
STEPS = "edqd.steps"
KEEP_DOCSTRINGS = (b"__doc__", b"getdoc")
"""A step with a file that names one of these may read a docstring at run time: its docstrings stay in its hash."""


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
            # `from edqd.sim import _grid`: a submodule, if there is one of that name
            names.update(f"{base}.{a.name}" for a in n.names if a.name != "*")
    return {m for name in names for m in _with_packages(name, src)}


def _with_packages(name: str, src: Path) -> set[str]:
    """``name`` and the packages above it (``import edqd.a.b`` runs edqd/a/__init__.py), those that are files."""
    if name != PACKAGE and not name.startswith(PACKAGE + "."):
        return set()
    parts = name.split(".")
    prefixes = (".".join(parts[:i]) for i in range(1, len(parts) + 1))
    return {p for p in prefixes if _module_file(src, p) is not None}


def module_closure(roots: Iterable[str], src: Path) -> set[str]:
    """Every ``edqd`` module that importing ``roots`` can import, lazily or not, the roots included.

    ``src`` is the package's directory (``.../src/edqd``); a root or import that names no file there is left
    out (e.g. a name imported from a module rather than a submodule).
    """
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
        st = path.stat()
        todo.extend(_file_imports(path, st.st_mtime_ns, st.st_size, name, src) - seen)
    return seen


def step_module(subcommand: str) -> str:
    """The module of ``edqd <subcommand>``'s code: ``edqd.steps.<subcommand>`` (``-`` as ``_``)."""
    return f"{STEPS}.{subcommand.replace('-', '_')}"


def stage_modules(subcommand: str, src: Path) -> set[str]:
    """The ``edqd`` modules that ``edqd <subcommand>`` can import (dotted names)."""
    root = step_module(subcommand)
    if _module_file(src, root) is None:
        raise KeyError(f"edqd {subcommand}: no step module {root} under {src}")
    return module_closure([root], src)


def closure_files(roots: Iterable[str], src: Path) -> list[Path]:
    """The source files of ``module_closure(roots, src)``, sorted by their path under ``src``."""
    files = {_module_file(src, m) for m in module_closure(roots, src)}
    return sorted((f for f in files if f is not None), key=lambda f: f.relative_to(src).as_posix())


def stage_files(subcommand: str, src: Path) -> list[Path]:
    """The source files of ``edqd <subcommand>``'s import closure, sorted by their path under ``src``."""
    stage_modules(subcommand, src)  # a KeyError for a step without a module
    return closure_files([step_module(subcommand)], src)


def _is_docstring(node: ast.stmt) -> bool:
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)


def reads_docstrings(path: Path) -> bool:
    """Whether the file names ``__doc__`` or ``getdoc``: its step's docstrings may be part of an output."""
    text = path.read_bytes()
    return any(k in text for k in KEEP_DOCSTRINGS)


def code_digest(path: Path, keep_docstrings: bool = False) -> bytes:
    """What a file's code means: its syntax tree without positions or comments, and without docstrings (SHA-256).

    Every statement that is a string alone (a module's, class's or function's docstring, or an attribute's) is
    left out unless ``keep_docstrings``: it does nothing but, first in its body, set ``__doc__``.
    """
    st = path.stat()
    return _digest(path, st.st_mtime_ns, st.st_size, keep_docstrings)


@functools.cache
def _digest(path: Path, mtime_ns: int, size: int, keep_docstrings: bool) -> bytes:
    tree = ast.parse(path.read_bytes(), filename=str(path))  # not _parse's tree: that one is cached, this is cut
    if not keep_docstrings:
        for node in ast.walk(tree):
            body = getattr(node, "body", None)
            if isinstance(body, list) and body and isinstance(body[0], ast.stmt):
                node.body = [s for s in body if not _is_docstring(s)] or [ast.Pass()]  # type: ignore[attr-defined]
    return hashlib.sha256(ast.dump(tree, include_attributes=False).encode()).digest()


def stage_hash(subcommand: str, src: Path) -> str:
    """SHA-256 (16 hex digits) of the files of ``edqd <subcommand>``, by path and code (``code_digest``).

    A touch, a checkout, a comment, a docstring or a reformatting changes nothing; an edit of the code of one of
    these files changes the hash.
    """
    src = Path(src)
    files = stage_files(subcommand, src)
    keep = any(reads_docstrings(f) for f in files)
    h = hashlib.sha256()
    for f in files:
        h.update(f.relative_to(src).as_posix().encode() + b"\0")
        h.update(code_digest(f, keep))
    return h.hexdigest()[:16]
