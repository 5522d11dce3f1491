"""edqd.stages: the import closure of each workflow step, on a made-up package and on edqd itself.

On edqd the static closure is checked against Python's own imports: a fresh interpreter that imports a module
must load no edqd module outside that module's closure (the closure may hold more: lazy imports that this
import does not run).
"""

from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from edqd.stages import module_closure, stage_files, stage_hash, stage_modules, step_module

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "edqd"
# the subcommands that the workflow's rules run (workflow/rules/*.smk)
STEPS = ("run", "optimum", "metrics", "stats", "tables", "figures", "config-report", "animate", "ablation-compare",
         "battery", "battery-analyse", "battery-figures")


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    src = tmp_path / "edqd"
    for rel, text in {"__init__.py": "", **files}.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_text(textwrap.dedent(text))
    return src


def test_closure_follows_relative_lazy_and_submodule_imports_and_runs_package_inits(tmp_path):
    src = _package(tmp_path, {
        "a/__init__.py": "from edqd.a._x import X\n",
        "a/_x.py": "from ._y import Y\nX = 1\n",
        "a/_y.py": "Y = 2\n",
        "b/__init__.py": "",
        "b/_p.py": "from edqd.b import _q\nimport numpy as np\n",
        "b/_q.py": "def f():\n    from ..c import deep\n    return deep\n",
        "c/__init__.py": "",
        "c/deep.py": "import edqd.d._e\n",
        "d/__init__.py": "",
        "d/_e.py": "",
        "unused.py": "import edqd.a\n",
        "star.py": "from edqd.a._y import *\n",
    })
    assert module_closure(["edqd.a._y"], src) == {"edqd", "edqd.a", "edqd.a._x", "edqd.a._y"}
    assert module_closure(["edqd.b._p"], src) == {"edqd", "edqd.b", "edqd.b._p", "edqd.b._q", "edqd.c",
                                                  "edqd.c.deep", "edqd.d", "edqd.d._e"}
    assert module_closure(["edqd.star"], src) == {"edqd", "edqd.star", "edqd.a", "edqd.a._x", "edqd.a._y"}
    assert module_closure(["edqd.nothing"], src) == set()


def test_a_step_is_the_closure_of_its_step_module_and_cli_is_in_none(tmp_path):
    src = _package(tmp_path, {
        "cli.py": """
            import importlib
            from edqd._base import check

            def main(command):
                return importlib.import_module("edqd.steps." + command).main()
            """,
        "steps/__init__.py": "",
        "steps/_common.py": "from edqd._base import check\n",
        "steps/one.py": """
            from edqd.steps._common import check

            def main():
                from edqd.one import run
                return run()
            """,
        "steps/two_words.py": "def main():\n    import edqd.two\n",
        "_base.py": "", "shared.py": "", "one.py": "import edqd.shared\n", "two.py": "", "other.py": "",
    })
    common = {"edqd", "edqd.steps"}
    assert stage_modules("one", src) == common | {"edqd.steps.one", "edqd.steps._common", "edqd._base", "edqd.one",
                                                  "edqd.shared"}
    assert stage_modules("two-words", src) == common | {"edqd.steps.two_words", "edqd.two"}
    assert [f.relative_to(src).as_posix() for f in stage_files("two-words", src)] == [
        "__init__.py", "steps/__init__.py", "steps/two_words.py", "two.py"]
    with pytest.raises(KeyError, match=r"edqd\.steps\.three"):
        stage_modules("three", src)


def test_the_hash_changes_with_an_edit_of_the_code_of_a_file_of_the_step_only(tmp_path):
    src = _package(tmp_path, {"steps/__init__.py": "", "steps/a.py": "def main():\n    import edqd.x\n",
                              "x.py": '"""X."""\nN = 1\n', "y.py": ""})
    before = stage_hash("a", src)
    (src / "y.py").write_text("N = 2\n")
    (src / "x.py").touch()
    assert stage_hash("a", src) == before
    (src / "x.py").write_text('"""X, said otherwise."""\n# a comment\nN = (\n    1\n)\n"""N\'s docstring."""\n')
    assert stage_hash("a", src) == before
    (src / "x.py").write_text('"""X."""\nN = 2\n')
    assert stage_hash("a", src) != before


def test_a_step_that_reads_docstrings_keeps_them_in_its_hash(tmp_path):
    src = _package(tmp_path, {"steps/__init__.py": "", "steps/a.py": "import edqd.x\nprint(edqd.x.__doc__)\n",
                              "steps/b.py": "import edqd.x\n", "x.py": '"""X."""\n'})
    before = {s: stage_hash(s, src) for s in "ab"}
    (src / "x.py").write_text('"""X, said otherwise."""\n')
    assert stage_hash("a", src) != before["a"]
    assert stage_hash("b", src) == before["b"]


def test_docstrings_comments_and_help_texts_rerun_nothing_code_reruns_exactly_its_steps(tmp_path):
    """Issue 36: a docstring and a comment of the kernels and a --help text of cli.py leave every stage's hash as it
    was; a constant of the kernels changes the hash of exactly the steps whose closure holds them."""
    src = tmp_path / "edqd"
    shutil.copytree(SRC, src, ignore=shutil.ignore_patterns("__pycache__"))
    before = {step: stage_hash(step, src) for step in STEPS}
    kernels, cli = src / "sim/_loop.py", src / "cli.py"
    text, cli_text = kernels.read_text(), cli.read_text()
    tree = ast.parse(text)
    doc = ast.get_docstring(tree, clean=False)
    fn = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and ast.get_docstring(n, clean=False))
    fn_doc = ast.get_docstring(fn, clean=False)
    edited = text.replace(doc, doc + " (edited)", 1).replace(fn_doc, fn_doc + " Edited.", 1) + "\n# a comment\n"
    assert ast.get_docstring(ast.parse(edited), clean=False) == doc + " (edited)"
    assert fn_doc + " Edited." in edited
    kernels.write_text(edited)
    help_text = "one run: run.npz, history.csv, final_state.npz"
    assert help_text in cli_text
    cli.write_text(cli_text.replace(help_text, "one run, said otherwise"))
    assert {step: stage_hash(step, src) for step in STEPS} == before
    kernels.write_text(edited + "_AN_EDIT = 1\n")
    changed = {step for step in STEPS if stage_hash(step, src) != before[step]}
    assert changed == {step for step in STEPS if src / "sim/_loop.py" in stage_files(step, src)}
    assert changed == {"run", "animate", "battery", "config-report"}  # the config checks import sim


def test_every_subcommand_dispatches_to_its_step_module():
    """Each subcommand of cli.py is the ``main`` of edqd.steps.<name>, with its ``Settings`` (a frozen dataclass)."""
    import dataclasses

    from edqd import cli

    sub = next(a for a in cli.build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == set(cli.STEPS) >= set(STEPS)
    for name in sub.choices:
        module = cli.step(name)
        assert module.__name__ == step_module(name), name
        assert callable(module.main), name
        assert dataclasses.is_dataclass(module.Settings), name
        assert module.Settings.__dataclass_params__.frozen, name


_LIGHT = """
import sys
from edqd.cli import main
assert main(sys.argv[1:]) == 0
heavy = sorted(m for m in sys.modules if m.split(".")[0] in ("pandas", "matplotlib") or m.startswith("scipy.stats"))
print(heavy)
"""


@pytest.mark.parametrize("args", [["run", "--help"], ["--help"], ["snapshot", "--help"]])
def test_the_command_starts_without_pandas_matplotlib_or_scipy_stats(args):
    """cli.py imports the step modules to build its parser: they import what their step needs only when it runs
    (scipy's package itself comes with numba)."""
    r = subprocess.run([sys.executable, "-c", _LIGHT, *args], capture_output=True, text=True, check=False,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_what_the_review_found_each_file_belongs_to_exactly_its_steps():
    """The review's examples (issue 11): the GIF palette is the animations' only; the package's __init__ is every
    step's, the config checks every step's that reads settings; the parser (cli.py, _args.py), the progress monitor,
    this module and the placing of Numba's cache are no step's (issue 36)."""
    files = {step: {f.relative_to(SRC).as_posix() for f in stage_files(step, SRC)} for step in STEPS}

    def steps_of(rel: str) -> set[str]:
        return {step for step, fs in files.items() if rel in fs}

    assert steps_of("viz/animation.py") == {"animate"}
    assert steps_of("viz/colours.py") == {"animate"}  # the GIF palette
    for rel in ("__init__.py", "_io.py", "steps/__init__.py"):
        assert steps_of(rel) == set(STEPS), rel
    for rel in ("_validate.py", "steps/_common.py"):  # `edqd optimum` reads no settings
        assert steps_of(rel) == set(STEPS) - {"optimum"}, rel
    assert steps_of("steps/_config.py") == {"run", "animate", "config-report", "battery"}
    assert steps_of("cli.py") == set()
    assert steps_of("_args.py") == set()  # the parser's argument types
    assert steps_of("progress.py") == set()
    assert steps_of("steps/progress.py") == set()  # `edqd progress` is no rule's
    assert steps_of("steps/_analysis.py") == {"stats", "tables", "figures", "ablation-compare", "battery-analyse",
                                              "battery-figures"}
    assert steps_of("stages.py") == set()
    assert steps_of("_numba_cache.py") == set()  # where compiled code is kept changes no output
    assert steps_of("battery.py") == {"battery"}
    assert steps_of("changes.py") == {"battery", "battery-analyse", "battery-figures"}  # names, expected cells
    assert steps_of("analysis/_battery.py") == {"battery-analyse", "battery-figures"}
    assert steps_of("run.py") == {"run", "animate", "battery"}
    # the analysis does not import the simulator
    for step in ("optimum", "metrics", "stats", "tables", "figures", "ablation-compare", "battery-analyse",
                 "battery-figures"):
        assert not any(f.startswith("sim/") for f in files[step]), step


_RUNTIME = """
import importlib, json, os, sys
# the third-party packages, loaded once before the forks (each child then runs only edqd's modules)
import numba, numpy, pandas, scipy.stats, yaml, PIL.Image  # noqa: F401
import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot, matplotlib.animation  # noqa: E401, E702
out = {}
for name in json.loads(sys.argv[1]):
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        importlib.import_module(name)
        os.write(w, json.dumps(sorted(m for m in sys.modules if m == "edqd" or m.startswith("edqd."))).encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as f:
        out[name] = json.loads(f.read() or "null")
    os.waitpid(pid, 0)
print(json.dumps(out))
"""


@pytest.mark.skipif(sys.platform == "win32", reason="needs os.fork: runs on Linux and macOS")
def test_python_imports_nothing_outside_the_static_closure():
    names = sorted(".".join(("edqd", *p.relative_to(SRC).with_suffix("").parts)).removesuffix(".__init__")
                   for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
    r = subprocess.run([sys.executable, "-c", _RUNTIME, json.dumps(names)], capture_output=True, text=True,
                       check=False, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    loaded = json.loads(r.stdout)
    assert set(loaded) == set(names)
    for name, mods in loaded.items():
        assert mods is not None, name
        assert set(mods) <= module_closure([name], SRC), name
