"""scripts/doc_numbers.py: the numbers the documents state that config.yaml knows are the ones config.yaml gives.

Also the README's limits as a user's document (issue 35): its length, no commit hashes, and no speed-up figures
in the package's docstrings (measurements live in docs/performance.md).
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "doc_numbers.py"


def _script():
    spec = importlib.util.spec_from_file_location("doc_numbers", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_documents_numbers_are_config_yamls():
    r = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True, cwd=ROOT, check=False)
    assert r.returncode == 0, r.stderr


def test_the_readme_marks_the_presets_table_and_the_paper_size():
    text = (ROOT / "README.md").read_text()
    assert "<!-- doc_numbers: presets -->" in text
    assert "<!--n:paper.runs-->" in text


def test_a_stale_number_is_found_and_rewritten(tmp_path):
    (tmp_path / "config.yaml").write_text((ROOT / "config.yaml").read_text().replace("seeds: 31 ", "seeds: 7 "))
    (tmp_path / "README.md").write_text("runs: <!--n:paper.runs-->150<!--/n-->, seeds <!--n:smoke.seeds-->2<!--/n-->\n"
                                        "<!-- doc_numbers: presets -->\nold\n<!-- /doc_numbers -->\n")
    mod = _script()
    assert mod.main(["--root", str(tmp_path)]) == 1
    assert mod.main(["--root", str(tmp_path), "--write"]) == 0
    text = (tmp_path / "README.md").read_text()
    assert "<!--n:paper.runs-->35<!--/n-->" in text
    assert "<!--n:smoke.seeds-->2<!--/n-->" in text
    assert "| `paper` | 35 (5 x 7) |" in text
    assert mod.main(["--root", str(tmp_path)]) == 0


def test_an_unknown_number_is_an_error():
    with pytest.raises(ValueError, match=r"unknown number 'paper\.colour'"):
        _script().render("<!--n:paper.colour-->1<!--/n-->", {"paper": {"runs": "1"}}, "X.md")


def test_the_readme_is_a_users_document():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 170
    assert not re.search(r"`[0-9a-f]{7,12}`", text), "a commit hash in the README (docs/performance.md holds those)"


def test_no_speed_up_figures_in_the_packages_docstrings():
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in sorted((ROOT / "src").rglob("*.py"))
            for i, line in enumerate(p.read_text().splitlines(), 1) if re.search(r"[0-9]\.[0-9]+x", line)]
    assert hits == [], f"measurements belong in docs/performance.md: {hits}"


def test_what_is_where_names_every_module_and_subpackage():
    text = (ROOT / "README.md").read_text()
    table = text[text.index("## What is where"):]
    table = table[:table.index("\n## ")]
    pkg = ROOT / "src" / "edqd"
    names = [p.name for p in pkg.glob("*.py") if p.name != "__init__.py"] + [
        p.name + "/" for p in pkg.iterdir() if (p / "__init__.py").exists()]
    missing = [n for n in sorted(names) if f"`{n}`" not in table and f"`src/edqd/{n}`" not in table]
    assert missing == [], f"README, What is where: {missing}"
