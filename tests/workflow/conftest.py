"""The ``workflow`` marker and the smoke preset run once for the session (tests/workflow/test_workflow.py and
test_report_browser.py both read it)."""

from __future__ import annotations

from pathlib import Path

import pytest


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "workflow: runs the smoke preset of the workflow end to end (about a minute; -m 'not workflow')"
    )


@pytest.fixture(scope="session")
def smoke(tmp_path_factory) -> Path:
    """The smoke preset run to the end in a fresh copy, then its report.

    EDQD_SMOKE_DIR names a finished smoke run (with its report) to use instead, for working on the tests that
    read one; the tests of the run itself (its job counts, its terminal output) then read that run's.
    EDQD_SMOKE_RESULTS_COPY names a directory that gets a copy of the run's results/ as the run left them, before
    any test adds to them: CI's cluster check (scripts/test-slurm.sh) compares its SLURM run with it instead of
    making the same local run again.
    """
    import os

    from .test_workflow import copy_workflow, job_counts, jobs, snakemake

    if os.environ.get("EDQD_SMOKE_DIR"):
        return Path(os.environ["EDQD_SMOKE_DIR"])

    wd = copy_workflow(tmp_path_factory.mktemp("smoke"))
    # profiles/default loads by itself; the limit is for a hang, not for a loaded machine (2 min when quiet)
    r = snakemake(wd, "--cores", "2", "--config", "preset=smoke", timeout=1800)
    assert r.returncode == 0, r.stdout[-5000:]
    assert "Using workflow specific profile profiles/default" in r.stdout, r.stdout[:2000]
    if os.environ.get("EDQD_SMOKE_RESULTS_COPY"):
        import shutil

        shutil.copytree(wd / "results", Path(os.environ["EDQD_SMOKE_RESULTS_COPY"]) / "results", symlinks=True)
    (wd / "snakemake-run.txt").write_text(r.stdout)  # what the terminal showed (test_workflow reads it)
    counts = job_counts(r.stdout)
    assert counts == jobs(10), r.stdout[-3000:]
    # the report as the README and the Snakefile say: without the run's --config (it reads the results' own)
    r = snakemake(wd, "--report", "reports/report.html")
    assert r.returncode == 0, r.stdout[-3000:]
    return wd
