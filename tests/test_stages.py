"""edqd.stages: the import closure of each workflow step, on a made-up package and on edqd itself.

On edqd the static closure is checked against Python's own imports: a fresh interpreter that imports a module
must load no edqd module outside that module's closure (the closure may hold more: lazy imports that this
import does not run).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from edqd.stages import module_closure, stage_files, stage_hash, stage_modules

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "edqd"
# the subcommands that the workflow's rules run (workflow/rules/*.smk)
STEPS = ("run", "optimum", "metrics", "stats", "tables", "figures", "config-report", "robustness",
         "robustness-analyse", "robustness-figures", "animate", "ablation-compare", "battery", "battery-analyse",
         "battery-figures")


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


def test_a_step_reaches_its_own_function_of_cli_and_the_shared_part_only(tmp_path):
    src = _package(tmp_path, {
        "cli.py": """
            from edqd._base import check

            def _helper():
                from edqd.shared import h
                return h

            def cmd_one(args):
                from edqd.one import run
                return run(_helper())

            def cmd_two_words(args):
                from edqd.two import run
                return run()

            def build_parser():
                return {"one": cmd_one, "two-words": cmd_two_words, "check": check}

            def main():
                return build_parser()
            """,
        "_base.py": "", "shared.py": "", "one.py": "", "two.py": "import edqd.shared\n", "other.py": "",
    })
    common = {"edqd", "edqd.cli", "edqd._base"}
    assert stage_modules("one", src) == common | {"edqd.one", "edqd.shared"}
    assert stage_modules("two-words", src) == common | {"edqd.two", "edqd.shared"}
    assert [f.name for f in stage_files("one", src)] == ["__init__.py", "_base.py", "cli.py", "one.py", "shared.py"]
    with pytest.raises(KeyError, match="cmd_three"):
        stage_modules("three", src)


def test_the_hash_changes_with_an_edit_of_a_file_of_the_step_only(tmp_path):
    src = _package(tmp_path, {"cli.py": "def cmd_a(args):\n    import edqd.x\n", "x.py": "", "y.py": ""})
    before = stage_hash("a", src)
    (src / "y.py").write_text("# an edit\n")
    (src / "x.py").touch()
    assert stage_hash("a", src) == before
    (src / "x.py").write_text("# an edit\n")
    assert stage_hash("a", src) != before


def test_every_step_of_the_workflow_has_its_function_in_cli():
    from edqd.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        assert parser.get_default("func").__name__ == "cmd_" + name.replace("-", "_"), name
    assert set(STEPS) <= set(sub.choices)


def test_what_the_review_found_each_file_belongs_to_exactly_its_steps():
    """The review's examples (issue 11): the GIF palette is the animations' only; the config checks and the
    package's __init__ are every step's, as is cli.py; the progress monitor and this module are no step's."""
    files = {step: {f.relative_to(SRC).as_posix() for f in stage_files(step, SRC)} for step in STEPS}

    def steps_of(rel: str) -> set[str]:
        return {step for step, fs in files.items() if rel in fs}

    assert steps_of("viz/animation.py") == {"animate"}
    assert steps_of("viz/colours.py") == {"animate"}  # the GIF palette
    for rel in ("_validate.py", "__init__.py", "cli.py", "_io.py"):
        assert steps_of(rel) == set(STEPS), rel
    assert steps_of("progress.py") == set()
    assert steps_of("stages.py") == set()
    assert steps_of("robustness.py") == {"robustness", "battery"}
    assert steps_of("battery.py") == {"battery"}
    assert steps_of("changes.py") == {"battery", "battery-analyse", "battery-figures"}  # names, expected cells
    assert steps_of("analysis/_battery.py") == {"battery-analyse", "battery-figures"}
    assert steps_of("run.py") == {"run", "robustness", "animate", "battery"}
    # the analysis does not import the simulator
    for step in ("optimum", "metrics", "stats", "tables", "figures", "robustness-analyse", "robustness-figures",
                 "ablation-compare", "battery-analyse", "battery-figures"):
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
