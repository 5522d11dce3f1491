"""The repository is self-contained: no tracked file refers to a file outside it, and every reference into the
repository's own docs (a path, a section "§N" of a doc, a quirk "Qn" of docs/authors-code.md) names something that
exists. Reads the tracked text files only (``git ls-files``); imports nothing of edqd.
"""

from __future__ import annotations

import re
import subprocess
from functools import cache
from pathlib import Path, PurePosixPath

import pytest

ROOT = Path(__file__).resolve().parents[1]
THIS = PurePosixPath(Path(__file__).relative_to(ROOT).as_posix())  # holds the patterns below, so it is skipped

# Names of things outside the repository that files used to cite: the shared folder beside the checkout (its
# specification, design notes, style guide, paper source, reviews), and the old short form "spec §N" / "spec Qn"
# for the specification that docs/authors-code.md replaces.
OUTSIDE = [
    re.compile(r"\.\./shared\b"),
    re.compile(r"\bshared/(?:spec|design|style|paper|reviews|hooks)\b"),
    re.compile(r"/work/"),
    re.compile(r"\bspec\s*§|\bspec\s+Q\d|\bspec'?s\s+(?:§|switch|list)", re.IGNORECASE),
    re.compile(r"\bstyle\s+\d+\.\d+"),  # sections of a style guide that is not here
]
# A file name cited without a path: allowed only if the repository has a file of that name.
NAMED_FILES = re.compile(r"\b((?:design|style|spec|authors-code|fidelity|metrics|reproduction)\.md)\b")
# A path into the repository's docs; it must exist.
DOC_PATH = re.compile(r"(?<![\w./-])(docs/[\w./-]*\w\.(?:md|png|rst|csv))")
# "docs/X.md §N", "`docs/X.md` §N" (also "§N.M", "§N-M", "§N, §M", "§9 step 3, §11"): the sections must exist.
SECTION_LIST = r"§\s*\d+(?:\.\d+)*(?:(?:\s*(?:[-\u2013,]|and|to)\s*|\s+step\s+\d+\s*,?\s*)§?\s*\d+(?:\.\d+)*)*"
DOC_SECTIONS = re.compile(r"(?<![\w./-])(docs/[\w/-]+\.md|authors-code)(?:\.md)?`?\s*,?\s*(" + SECTION_LIST + ")")
QUIRK = re.compile(r"\bQ(\d+)\b")
HEADING = re.compile(r"^#{2,6}\s+(\d+(?:\.\d+)*)\.?\s", re.MULTILINE)


@cache
def tracked() -> dict[str, str]:
    """Every tracked text file (path -> text) except this one; binary and non-UTF-8 files are left out."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout, so the tracked files are unknown: run it in a git clone")
    files = {}
    for name in out.decode().split("\0"):
        path = ROOT / name
        if not name or PurePosixPath(name) == THIS or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:8192]:
            continue
        try:
            files[name] = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
    return files


def _where(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def sections(doc: str) -> set[str]:
    """Numbers of the numbered headings ("## 3.", "### 3.5 ...") of a tracked Markdown file."""
    return set(HEADING.findall(tracked().get(doc, "")))


def section_numbers(refs: str) -> list[str]:
    """The section numbers of a list such as "§9 step 3, §11" or "§10-14" (a range gives both ends)."""
    return re.findall(r"\d+(?:\.\d+)*", re.sub(r"step\s+\d+", "", refs))


def quirks() -> set[str]:
    """The quirk numbers defined in the table of docs/authors-code.md §19."""
    return set(re.findall(r"^\| Q(\d+) \|", tracked().get("docs/authors-code.md", ""), re.MULTILINE))


def test_the_checks_see_the_repository():
    files = tracked()
    assert "README.md" in files
    assert "config.yaml" in files
    assert "docs/authors-code.md" in files, "the authors' code must be described inside the repository"
    assert {"1", "2", "9", "10.2", "11", "13.7", "19"} <= sections("docs/authors-code.md")
    assert quirks() == {str(n) for n in range(1, 37)}


def test_no_file_refers_outside_the_repository():
    names = {PurePosixPath(n).name for n in tracked()}
    bad = []
    for name, text in tracked().items():
        for pat in OUTSIDE:
            bad += [f"{name}:{_where(text, m.start())}: {m.group(0)!r}" for m in pat.finditer(text)]
        bad += [f"{name}:{_where(text, m.start())}: {m.group(1)!r} (no such file here)"
                for m in NAMED_FILES.finditer(text) if m.group(1) not in names]
    assert not bad, "references to files outside the repository:\n" + "\n".join(bad)


def test_every_docs_path_exists():
    bad = [f"{name}:{_where(text, m.start())}: {m.group(1)}"
           for name, text in tracked().items() for m in DOC_PATH.finditer(text)
           if not (ROOT / m.group(1)).exists()]
    assert not bad, "paths into docs/ that do not exist:\n" + "\n".join(bad)


def test_every_section_reference_names_a_section_that_exists():
    bad = []
    for name, text in tracked().items():
        for m in DOC_SECTIONS.finditer(text):
            doc = "docs/authors-code.md" if m.group(1) == "authors-code" else m.group(1)
            missing = [n for n in section_numbers(m.group(2)) if n not in sections(doc)]
            if missing:
                bad.append(f"{name}:{_where(text, m.start())}: {m.group(0)!r}: no section {', '.join(missing)} "
                           f"in {doc}")
    # inside docs/authors-code.md a bare "§N" is one of its own sections
    text = tracked()["docs/authors-code.md"]
    for m in re.finditer(SECTION_LIST, text):
        if re.search(r"docs/[\w/-]+\.md`?\s*,?\s*$", text[max(0, m.start() - 60):m.start()]):
            continue  # a section of another doc
        missing = [n for n in section_numbers(m.group(0)) if n not in sections("docs/authors-code.md")]
        if missing:
            bad.append(f"docs/authors-code.md:{_where(text, m.start())}: {m.group(0)!r}: no section "
                       f"{', '.join(missing)}")
    assert not bad, "section references that name no section:\n" + "\n".join(bad)


def test_every_quirk_number_is_defined_in_authors_code():
    known = quirks()
    bad = [f"{name}:{_where(text, m.start())}: Q{m.group(1)}"
           for name, text in tracked().items() for m in QUIRK.finditer(text) if m.group(1) not in known]
    assert not bad, "quirk numbers not in docs/authors-code.md §19:\n" + "\n".join(bad)


@pytest.mark.parametrize(("refs", "numbers"), [("§9 step 3, §11", ["9", "11"]), ("§10-14", ["10", "14"]),
                                                 ("§3.4\u20133.5", ["3.4", "3.5"]), ("§13-§15", ["13", "15"])])
def test_section_lists_are_read_as_their_numbers(refs, numbers):
    assert section_numbers(re.fullmatch(SECTION_LIST, refs).group(0)) == numbers
