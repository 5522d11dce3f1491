"""The ``workflow`` marker and the smoke preset run once for the session (tests/workflow/test_workflow.py and
test_report_browser.py read it; the tests that change a finished run take a copy of it, smoke_copy)."""

from __future__ import annotations

import contextlib
import fcntl
import functools
import os
import shutil
from pathlib import Path

import pytest


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "workflow: runs the smoke preset of the workflow end to end (about a minute; -m 'not workflow')"
    )


@contextlib.contextmanager
def _locked(path: Path):
    with path.open("a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


@functools.cache
def _smoke_run(base: Path) -> tuple[Path, Path]:
    """The smoke run, made once per test session by the first pytest-xdist worker that asks (the others wait on
    its lock), and a copy of it as it was made, before any test changed it: ``(run, as made)``."""
    from .test_workflow import copy_workflow, job_counts, jobs, snakemake

    run, as_made, done = base / "smoke", base / "smoke-as-made", base / "smoke.done"
    with _locked(base / "smoke.lock"):
        if done.is_file():
            return run, as_made
        shutil.rmtree(run, ignore_errors=True)  # a worker that failed half-way
        wd = copy_workflow(run)
        # profiles/default loads by itself; the limit is for a hang, not for a loaded machine (2 min when quiet)
        r = snakemake(wd, "--cores", "2", "--config", "preset=smoke", timeout=1800)
        assert r.returncode == 0, r.stdout[-5000:]
        assert "Using workflow specific profile profiles/default" in r.stdout, r.stdout[:2000]
        if os.environ.get("EDQD_SMOKE_RESULTS_COPY"):
            shutil.copytree(wd / "results", Path(os.environ["EDQD_SMOKE_RESULTS_COPY"]) / "results", symlinks=True)
        counts = job_counts(r.stdout)
        assert counts == jobs(10), r.stdout[-3000:]
        # the report as the README and the Snakefile say: without the run's --config (it reads the results' own)
        rr = snakemake(wd, "--report", "reports/report.html")
        assert rr.returncode == 0, rr.stdout[-3000:]
        (wd / "snakemake-run.txt").write_text(r.stdout)  # what the terminal showed (test_workflow reads it)
        shutil.rmtree(as_made, ignore_errors=True)
        shutil.copytree(wd, as_made, symlinks=True)  # file times kept: Snakemake finds nothing to do in a copy
        done.touch()
        return run, as_made


def _smoke_dirs(tmp_path_factory) -> tuple[Path, Path]:
    """``(run, as made)``: EDQD_SMOKE_DIR as both where it is set, else this session's smoke run, made in a folder
    every pytest-xdist worker sees (their temporary folders' parent)."""
    if os.environ.get("EDQD_SMOKE_DIR"):
        return Path(os.environ["EDQD_SMOKE_DIR"]), Path(os.environ["EDQD_SMOKE_DIR"])
    base = tmp_path_factory.getbasetemp()
    return _smoke_run(base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base)


@pytest.fixture(scope="session")
def smoke(tmp_path_factory) -> Path:
    """The smoke preset run to the end in a fresh copy of the workflow, then its report.

    EDQD_SMOKE_DIR names a finished smoke run (with its report) to use instead, for working on the tests that
    read one; the tests of the run itself (its job counts, its terminal output) then read that run's.
    EDQD_SMOKE_RESULTS_COPY names a directory that gets a copy of the run's results/ as the run left them, before
    any test adds to them: CI's cluster check (scripts/test-slurm.sh) compares its SLURM run with it instead of
    making the same local run again.
    Every test that reads it runs in one pytest-xdist group (tests/conftest.py), so none sees another's change.
    """
    return _smoke_dirs(tmp_path_factory)[0]


@pytest.fixture
def smoke_copy(tmp_path_factory, tmp_path) -> Path:
    """A copy of the finished smoke run as it was made, for a test that changes it (an edit of the sources, a
    target of its own): such a test runs in a group of its own, on whichever worker is free, beside the others."""
    return Path(shutil.copytree(_smoke_dirs(tmp_path_factory)[1], tmp_path / "smoke", symlinks=True))
