"""The target `authors` (docs/authors-arm.md) plans correctly with a fake checkout: dry runs only, no authors' code."""

from __future__ import annotations

from pathlib import Path

import pytest

from edqd.authors_code import CHECKOUT_NEEDS

from .test_workflow import copy_workflow, job_counts, snakemake


@pytest.fixture(scope="module")
def wf(tmp_path_factory) -> Path:
    return copy_workflow(tmp_path_factory.mktemp("authors-wf"))


def fake_checkout(root: Path, leave_out: str = "") -> Path:
    """The files and folders check_checkout looks for, empty: enough to plan, nothing to build."""
    for name in CHECKOUT_NEEDS:
        if name == leave_out:
            continue
        p = root / name
        if "." in p.name or p.name == "Makefile":
            p.parent.mkdir(parents=True, exist_ok=True)
            p.touch()
        else:
            p.mkdir(parents=True, exist_ok=True)
    return root


def test_the_target_plans_one_run_and_one_conversion_per_treatment_and_seed(wf, tmp_path):
    code = fake_checkout(tmp_path / "EDQD-GECCO2018")
    r = snakemake(wf, "-n", "-p", "authors", "--config", f"authors_code={code}", "authors_seeds=2", "preset=smoke",
                  "authors_treatments=[EDQD-M1,mEDEA-fps]", "authors_generations=8")
    assert r.returncode == 0, r.stdout[-3000:]
    # our runs of the same treatments, seeds and length beside the arm's (authors_compare)
    assert job_counts(r.stdout) == {"authors_build": 1, "authors_run": 4, "authors_convert": 4, "simulate": 4,
                                    "authors_code_metrics": 1, "authors_compare": 1, "authors": 1}
    for t in ("EDQD-M1", "mEDEA-fps"):
        for s in (0, 1):
            assert f"edqd authors-run --code {code} --treatment {t} --seed {s} --out results/authors_code/{t}/{s}" \
                in r.stdout
            assert (f"--run-dir results/authors_code/{t}/{s}/logs --treatment {t} --seed {s} --generations 8"
                    in r.stdout)
    assert "results/authors_code/EDQD-R" not in r.stdout
    assert "--out results/metrics/authors_code_runs.csv" in r.stdout
    runs = " ".join(f"results/runs/{t}/{s}" for t in ("EDQD-M1", "mEDEA-fps") for s in (0, 1))
    assert (f"edqd authors-compare --arm results/metrics/authors_code_runs.csv --runs {runs} --out "
            "results/authors_code/tables/arm_runs.csv") in r.stdout
    # a dry run writes nothing but the settings files our runs' jobs read (as every plan of the workflow does)
    written = {p.relative_to(wf).parts[:2] for p in (wf / "results").rglob("*") if p.is_file()}
    assert written <= {("results", "settings")}


@pytest.mark.parametrize(("args", "message"), [
    ((), "authors_code: not set; name a checkout"),
    (("authors_code=/nonexistent/x",), "authors_code: /nonexistent/x is not a directory"),
    (("authors_code={missing}",), "is not a checkout of asteyven/EDQD-GECCO2018 with prj/EDQD: it lacks prj/EDQD/src"),
    (("authors_code={code}", "authors_seeds=0"), "authors_seeds: got 0, allowed: an integer in [1, 10000]"),
    (("authors_code={code}", "authors_treatments=[EDQD-X]"), "authors_treatments: got ['EDQD-X']"),
    (("authors_code={code}", "authors_generations=2000"), "authors_generations: got 2000, allowed"),
    (("authors_code={code}", "authors_sed=3"), "unknown key(s) ['authors_sed']"),
], ids=["unset", "not-a-dir", "not-a-checkout", "seeds", "treatment", "generations", "typo"])
def test_a_bad_checkout_or_setting_stops_the_plan_naming_it(wf, tmp_path, args, message):
    code = fake_checkout(tmp_path / "code")
    missing = fake_checkout(tmp_path / "missing", leave_out="prj/EDQD/src")
    args = [a.format(code=code, missing=missing) for a in args]
    r = snakemake(wf, "-n", "authors", *(["--config", *args] if args else []))
    assert r.returncode != 0
    assert message in " ".join(r.stdout.split()), r.stdout[-3000:]
    assert "authors_run" not in job_counts(r.stdout)


@pytest.mark.parametrize(("args", "what"), [
    (("authors_generations=20",), "20 generations"),
    (("authors_seeds=32",), "seeds = 31"),
], ids=["length", "seeds"])
def test_the_comparison_needs_our_runs_at_the_same_n_and_length(wf, tmp_path, args, what):
    code = fake_checkout(tmp_path / "code")
    r = snakemake(wf, "-n", "authors", "--config", f"authors_code={code}", *args)
    assert r.returncode != 0
    text = " ".join(r.stdout.split())
    assert "authors_compare: the arm" in text
    assert what in text
    assert "results/metrics/authors_code_runs.csv" in text
    ok = snakemake(wf, "-n", "results/metrics/authors_code_runs.csv", "--config", f"authors_code={code}", *args)
    assert ok.returncode == 0, ok.stdout[-3000:]  # the arm alone still plans
