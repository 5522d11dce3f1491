"""The Snakemake workflow: formatting and lint, job counts of the presets, config errors, the smoke preset end to
end with its report, and what reruns after an edit of the package.

The workflow runs in a copy (Snakefile, config.yaml, workflow/, profiles/ and src/edqd for the source hashes) under a
temporary directory, so the tests never touch results/ of the working tree, and a test may edit the copy's
sources to see what reruns. The jobs themselves run the installed `edqd` package.
"""

from __future__ import annotations

import ast
import contextlib
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TREATMENTS = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")


def copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "Snakefile", dest / "Snakefile")
    shutil.copy2(ROOT / "config.yaml", dest / "config.yaml")
    shutil.copytree(ROOT / "workflow", dest / "workflow", symlinks=True)
    shutil.copytree(ROOT / "profiles", dest / "profiles")
    shutil.copytree(ROOT / "src" / "edqd", dest / "src" / "edqd",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"))
    return dest


def snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """``snakemake ARGS`` in ``cwd`` with this interpreter; stdout and stderr together in ``.stdout``."""
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout, check=False)


def job_counts(output: str) -> dict[str, int]:
    """The first "Job stats" table of a Snakemake run or dry run, as {rule: count} (no "total")."""
    m = re.search(r"Job stats:\njob\s+count\n[- ]+\n(.*?)\ntotal\s+\d+", output, re.S)
    if not m:
        return {}
    return {name: int(n) for name, n in (line.split() for line in m.group(1).strip().splitlines())}


@pytest.fixture(scope="module")
def workflow_copy(tmp_path_factory) -> Path:
    return copy_workflow(tmp_path_factory.mktemp("workflow"))


# Many Snakemake calls in one process (Snakemake's own command-line entry, parse_args then args_to_api, as its main
# calls them, in a loop): each costs its DAG, not an interpreter with Snakemake, numba and the package imported
# (about 3 s of CPU each, half a smoke dry run's). The same status as `snakemake ARGS` (its main exits 0 when
# args_to_api holds, else 1; argparse's own exit as it is) and the same terminal output, a traceback included; each
# call sees its own sys.argv. It prints {label: [ok, terminal output]}.
_IN_PROCESS = """
import contextlib, io, json, sys, traceback
from pathlib import Path
from snakemake.cli import args_to_api, parse_args
runs, edit = json.loads(sys.argv[1]), sys.argv[2]
out = {}
for label, rel, args in runs:
    path = Path("src/edqd", rel) if rel else None
    text = path.read_text() if path else None
    buf = io.StringIO()
    try:
        if path:
            path.write_text(text + edit)
        sys.argv[:] = ["snakemake", *args]
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            parser, parsed = parse_args(args)
            ok = args_to_api(parsed, parser)
    except SystemExit as e:
        ok = e.code in (0, None)
    except BaseException:
        ok = False
        buf.write(traceback.format_exc())
    finally:
        if path:
            path.write_text(text)
    out[label] = [bool(ok), buf.getvalue()]
print(json.dumps(out))
"""


def snakemake_runs(wd: Path, runs: dict[str, tuple[str | None, list[str]]]) -> dict[str, tuple[bool, str]]:
    """``{label: (ok, terminal output)}`` of ``snakemake ARGS`` in ``wd`` for each ``{label: (file of src/edqd to
    edit for it or None, ARGS)}``, all in one process (_IN_PROCESS)."""
    import json

    r = subprocess.run([sys.executable, "-c", _IN_PROCESS, json.dumps([[k, *v] for k, v in runs.items()]), AN_EDIT],
                       cwd=wd, capture_output=True, text=True, timeout=1800, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
    return {label: (ok, text) for label, (ok, text) in json.loads(r.stdout.strip().splitlines()[-1]).items()}


ANALYSIS = {"optimum": 1, "metrics": 1, "authors_metrics": 1, "stats": 2, "tables": 1, "view_tables": 1,
            "figures": 1, "paper_comparison": 1, "definitions": 1, "config_report": 1,
            "battery_analyse_default_target": 1, "battery_figures_default_target": 1, "animate": 2, "all": 1}
N31 = {"optimum": 2, "metrics": 2, "authors_metrics": 2, "stats": 4, "view_tables": 3}
"""With 31 seeds or more: every view at N = 30 and at N = 31 (edqd.analysis._definitions)."""
DEFAULT_BATTERY_ANALYSIS = {"battery_analyse_default_target": 1, "battery_figures_default_target": 1, "all": 1}
BATTERY_RULES = {"battery_run", "battery_analyse", "battery_figures"}  # target `battery` (battery_run: `all` too)
# the target `authors`
AUTHORS_RULES = {"authors_build", "authors_run", "authors_convert", "authors_code_metrics", "authors_compare"}
BATTERY_CHANGES = ["vanish-green", "vanish-red", "vanish_replace-green", "vanish_replace-red", "poison-green",
                   "poison-red", "relocate", "scarcity", "neutral-green", "neutral-red", "relocate_distance"]


def jobs(n_sim: int, n31: bool = False) -> dict[str, int]:
    """Every job of the default target with ``n_sim`` runs: each run has two battery jobs (vanish green, red);
    ``n31``: the views at N = 31 too."""
    return {"simulate": n_sim, "battery_run": 2 * n_sim, **ANALYSIS, **(N31 if n31 else {})}

FIGURES = ["n_occ_violin", "expressed_map_occupancy", "n_occ_generations", "expressed_map_fitness",
           "precision_localmap_violin", "swarm_map_fitness", "precision_swarm_map_violin"]
TABLES = ["uniqB", "numBehaviours", "precisionLM", "swarmP", "paper_comparison", "paper_z"]
OUTPUTS = ([f"results/figures/{f}.{x}" for f in FIGURES for x in ("png", "pdf")]
           + [f"results/{v}tables/{t}.{x}" for v in ("", "authors/") for t in TABLES for x in ("csv", "tex", "html")]
           + [f"results/{v}stats/{s}.csv" for v in ("", "authors/") for s in ("n_occ", "omnibus")]
           + ["results/authors/metrics/runs.csv", "results/authors/tables/pairwise_tests.html",
              "results/tables/definitions.html"]
           + ["results/tables/pairwise_tests.html", "results/config.yaml", "results/config.html",
              "results/optimum.npz", "results/metrics/runs.csv", "results/metrics/n_occ_history.csv",
              "results/metrics/maps.npz", "results/metrics/localmaps.csv"] + [f"results/stats/{s}.csv" for s in
                                             ("n_occ", "localmap_precision", "swarm_map_precision", "omnibus")]
           + [f"results/battery/default_target/{f}" for f in ("metrics.csv", "curves.csv", "references.csv",
                                                              "stats.csv", "deploy.csv", "cells.csv", "summary.html",
                                                              "tests.html")]
           + [f"results/battery/default_target/figures/vanish-{c}.{x}" for c in ("green", "red")
              for x in ("png", "pdf")]
           + [f"results/animations/{t}.{x}" for t in ("EDQD-M3", "mEDEA-fps") for x in ("gif", "svg")]
           + [f"results/runs/{t}/{s}/{f}" for t in TREATMENTS for s in (0, 1)
              for f in ("final_state.npz", "authors.npz", "authors_history.csv")]
           + [f"results/battery/vanish-{c}/{t}/{s}/{f}" for c in ("green", "red") for t in TREATMENTS for s in (0, 1)
              for f in ("adaptation.csv", "library.csv", "deployed.csv", "experiment.json")])


# ---------------------------------------------------------------------------------------------------------
# static checks
# ---------------------------------------------------------------------------------------------------------


def test_snakefmt_check():
    r = subprocess.run([sys.executable, "-m", "snakefmt", "--check", "Snakefile", "workflow/"], cwd=ROOT,
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stdout + r.stderr


def test_lint(workflow_copy):
    r = snakemake(workflow_copy, "--lint")
    assert r.returncode == 0, r.stdout


def test_slurm_profile_sets_resources_of_every_rule(workflow_copy):
    import yaml

    prof = yaml.safe_load((ROOT / "workflow/profiles/slurm/config.yaml").read_text())
    assert prof["executor"] == "slurm"
    r = snakemake(workflow_copy, "--list-rules")
    rules = {line.strip() for line in r.stdout.splitlines() if line.strip() and " " not in line.strip()}
    rules -= {"all", "paper", "ablation", "battery", "authors"}  # targets
    assert rules == set(ANALYSIS) - {"all"} | {"simulate", "ablation_compare"} | BATTERY_RULES | AUTHORS_RULES, \
        r.stdout
    for rule in rules:
        assert {"runtime", "mem_mb"} <= set(prof["set-resources"][rule]), rule
    assert set(prof["groups"]) == rules, "every rule's jobs go to the cluster in a group (docs/cluster.md)"
    assert prof["slurm-status-command"] == "squeue"  # works with and without SLURM accounting


SLURM_RUN_GROUPS = {"smoke": (("--config", "preset=smoke"), 2), "paper": ((), 31)}


@pytest.mark.parametrize("case", list(SLURM_RUN_GROUPS))
def test_slurm_profile_groups_five_runs_per_job_and_the_analysis_in_two(planned, case):
    """A dry run with the SLURM profile (no cluster needed): five runs with their battery jobs per SLURM job,
    and the analysis steps in two more (docs/cluster.md)."""
    ok, out = planned[f"slurm {case}"]
    assert ok, out[-3000:]
    groups = re.findall(r"Group job (\w+) \(jobs in lexicogr. order\)", out)
    assert sorted(groups) == ["analysis", "report"] + ["run"] * SLURM_RUN_GROUPS[case][1], out[-3000:]


# ---------------------------------------------------------------------------------------------------------
# dry runs and config errors (no simulation)
# ---------------------------------------------------------------------------------------------------------


DRY_RUN_JOB_COUNTS = {"paper": ((), 155, True), "smoke": (("--config", "preset=smoke"), 10, False),
                      "quick": (("--config", "preset=quick"), 25, False),
                      "command-line-beats-preset": (("--config", "preset=smoke", "seeds=3"), 15, False),
                      "paper-30-seeds": (("--config", "seeds=30"), 150, False)}
BATTERY_JOB_COUNTS = {"smoke": (("--config", "preset=smoke"), 10), "quick": (("--config", "preset=quick"), 25),
                      "paper": ((), 155)}


@pytest.mark.parametrize("case", list(DRY_RUN_JOB_COUNTS))
def test_dry_run_job_counts(planned, case):
    ok, out = planned[f"counts {case}"]
    assert ok, out[-3000:]
    _, n_sim, n31 = DRY_RUN_JOB_COUNTS[case]
    assert job_counts(out) == jobs(n_sim, n31)


def _commands(output: str, command: str) -> list[str]:
    return [line.removeprefix("Shell command: ") for line in output.splitlines()
            if line.removeprefix("Shell command: ").startswith(f"edqd {command} ")]


def _out(command: str) -> str:
    return command.split(" --out ")[1].split()[0]


def test_the_views_at_30_runs_read_seeds_0_to_29_and_those_at_31_all_31(workflow_copy):
    """With 31 seeds, today's paths (ours, N = 30) and the authors' at N = 30 take exactly seeds 0..29 (their
    optimum too), so they are what `seeds: 30` gives; results/n31/ takes all 31."""
    r = snakemake(workflow_copy, "-n", "-p", "paper")
    assert r.returncode == 0, r.stdout[-3000:]
    got = {}
    for c in _commands(r.stdout, "optimum") + _commands(r.stdout, "authors-metrics"):
        seeds = {int(s) for s in re.findall(r"runs/EDQD-R/(\d+)/run\.npz", c)}
        got[_out(c)] = (len(re.findall(r"/run\.npz", c)), max(seeds))
    assert got == {"results/optimum.npz": (150, 29), "results/authors/metrics/runs.csv": (150, 29),
                   "results/n31/optimum.npz": (155, 30), "results/n31/authors/metrics/runs.csv": (155, 30)}
    figures = _commands(r.stdout, "figures")
    assert len(figures) == 1
    assert "runs/EDQD-R/29/run.npz" in figures[0]
    assert "runs/EDQD-R/30/" not in figures[0]
    # seeds: 30 plans today's paths with exactly these commands (the same inputs, settings and outputs)
    r30 = snakemake(workflow_copy, "-n", "-p", "paper", "--config", "seeds=30")
    assert r30.returncode == 0, r30.stdout[-3000:]
    for step in ("optimum", "metrics", "authors-metrics", "stats", "tables", "figures"):
        ours = sorted(c for c in _commands(r.stdout, step) if not _out(c).startswith("results/n31/"))
        assert sorted(_commands(r30.stdout, step)) == ours, step


@pytest.mark.parametrize("case", list(BATTERY_JOB_COUNTS))
def test_the_battery_is_its_own_target_one_job_per_run_and_change(planned, case):
    ok, out = planned[f"battery {case}"]  # -p: the target's inputs are not echoed
    assert ok, out[-3000:]
    n_sim = BATTERY_JOB_COUNTS[case][1]
    assert job_counts(out) == {"simulate": n_sim, "battery_run": len(BATTERY_CHANGES) * n_sim,
                               "battery_analyse": 1, "battery_figures": 1, "battery": 1}
    for c in BATTERY_CHANGES:
        assert f"results/battery/figures/{c}.png" in out


def test_the_changed_world_leaves_the_runs_as_they_are(planned):
    """Switched off (no default-target change), the target has no battery job, and every simulate command is the
    same as with it on."""
    (on_ok, on), (off_ok, off) = planned["changed world on"], planned["changed world off"]
    assert on_ok, on[-2000:]
    assert off_ok, off[-2000:]
    counts = job_counts(off)
    assert "battery_run" not in counts
    assert "battery_analyse_default_target" not in counts
    assert counts["simulate"] == 10

    def commands(out: str) -> list[str]:
        return sorted(line.removeprefix("Shell command: ") for line in out.splitlines()
                      if line.removeprefix("Shell command: ").startswith("edqd run "))

    assert len(commands(on)) == 10
    assert commands(on) == commands(off)


def test_a_planted_pickle_stops_the_simulate_job_unread(tmp_path):
    """Issue 37: a hostile results/runs/.../checkpoint.pkl ran its command in the simulate job. It is never read:
    the job fails saying to remove it; once removed the job runs (and writes run.json, the record of history.csv)."""
    import pickle

    class Payload:
        def __reduce__(self):
            return (shutil.os.system, (f"touch {tmp_path / 'pwned'}",))

    wd = copy_workflow(tmp_path / "wf")
    d = wd / "results" / "runs" / "EDQD-R" / "0"
    d.mkdir(parents=True)
    (d / "checkpoint.pkl").write_bytes(pickle.dumps({"treatment": "EDQD-R", "seed": 0, "x": Payload()}))
    target = "results/runs/EDQD-R/0/run.npz"
    r = snakemake(wd, target, "--cores", "1", "--config", "preset=smoke")
    assert r.returncode != 0, r.stdout[-3000:]
    log = (wd / "logs" / "simulate" / "EDQD-R" / "0.log").read_text()
    assert "checkpoint.pkl, a pickled run state of an edqd before issue 37, no longer read" in log, log
    assert not (tmp_path / "pwned").exists()
    (d / "checkpoint.pkl").unlink()
    r = snakemake(wd, target, "--cores", "1", "--config", "preset=smoke")
    assert r.returncode == 0, r.stdout[-3000:]
    assert sorted(p.name for p in d.iterdir()) == ["authors.npz", "authors_history.csv", "final_state.npz",
                                                   "history.csv", "run.json", "run.npz"]


CONFIG_ERRORS = dict(zip(
    ["range", "unknown-treatment", "unknown-key", "unknown-preset", "unknown-nested-key", "nested-range",
     "exclusive-maximum", "enum", "drawn-seed", "robustness-removed", "battery-default-target",
     "battery-change", "battery-poison", "battery-scarcity"],
    [(("--config", "seeds=0"), "seeds: 0 is less than the minimum of 1"),
    (("--config", "treatments=[EDQD-R,EDQD-X]"), "treatments.1: 'EDQD-X' is not one of"),
    (("--config", "seed=3"), "'seed' was unexpected"),
    (("--config", "preset=smok"), "preset: got 'smok', allowed: ['paper', 'quick', 'smoke']"),
    (("--config", "sim={n_robotz: 5}"), "sim: Additional properties are not allowed ('n_robotz' was unexpected)"),
    ("run:\n  generations: 0\n", "run.generations: 0 is less than the minimum of 1"),
    ("analysis:\n  alpha: 1.5\n", "analysis.alpha: 1.5 is greater than or equal to the maximum of 1"),
    ("evo:\n  tie_break: middle\n", "evo.tie_break: 'middle' is not one of ['misscaled', 'cell_centre']"),
    ("seeds: 2\nanalysis:\n  drawn_seed: 2\n", "analysis.drawn_seed: got 2, allowed: an integer below seeds (2)"),
    ("robustness:\n  generations: 200\n", "robustness: the robustness experiment is now the battery's `vanish` "
                                            "change: remove the section and use battery.default_target_changes"),
    ("battery:\n  default_target_changes: [flood]\n", "battery.default_target_changes.0: 'flood' is not one of"),
    ("battery:\n  changes: [flood]\n", "battery.changes.0: 'flood' is not one of ['vanish', 'vanish_replace', "
                                       "'poison', 'relocate', 'scarcity', 'neutral', "
                                       "'relocate_distance']"),
    ("battery:\n  poison_value: 1\n", "battery.poison_value: 1 is greater than or equal to the maximum of 0"),
    ("battery:\n  scarcity_counts: [30, 300]\n", "battery.scarcity_counts: got [30, 300], allowed: at most "
                                                 "sim.token_counts ([150, 150]) per colour"),
     ], strict=True))
"""{id: (--config arguments or a config file's text, what the error says)}."""


@pytest.mark.parametrize("case", list(CONFIG_ERRORS))
def test_config_errors_stop_the_workflow_naming_the_field(planned, case):
    ok, out = planned[f"error {case}"]
    assert not ok
    assert CONFIG_ERRORS[case][1] in out, out[-2000:]
    assert "simulate" not in job_counts(out)


@pytest.fixture(scope="module")
def planned(workflow_copy, tmp_path_factory) -> dict[str, tuple[bool, str]]:
    """Every dry run of the tests above, in one process (snakemake_runs): {label: (ok, terminal output)}."""
    files = tmp_path_factory.mktemp("configs")
    (files / "off.yaml").write_text("battery:\n  default_target_changes: []\n")
    smoke = ["--config", "preset=smoke"]
    runs = {f"slurm {k}": ["-n", "--workflow-profile", "workflow/profiles/slurm", *a]
            for k, (a, _) in SLURM_RUN_GROUPS.items()}
    runs |= {f"counts {k}": ["-n", *a] for k, (a, *_) in DRY_RUN_JOB_COUNTS.items()}
    runs |= {f"battery {k}": ["-n", "-p", "battery", *a] for k, (a, _) in BATTERY_JOB_COUNTS.items()}
    runs |= {"changed world on": ["-n", "-p", *smoke],
             "changed world off": ["-n", "-p", *smoke, "--configfile", str(files / "off.yaml")]}
    for k, (override, _) in CONFIG_ERRORS.items():
        if isinstance(override, str):  # nested values need a file (--config passes them as strings)
            (files / f"{k}.yaml").write_text(override)
            override = ("--configfile", str(files / f"{k}.yaml"))
        runs[f"error {k}"] = ["-n", *override]
    return snakemake_runs(workflow_copy, {label: (None, args) for label, args in runs.items()})


def test_schema_lists_exactly_the_config_fields():
    """The schema's sim, evo and run keys are the fields of SimConfig, EvoConfig and RunConfig (defaults there)."""
    from dataclasses import fields

    import yaml

    from edqd.config import RunConfig
    from edqd.evo import EvoConfig
    from edqd.sim import SimConfig

    props = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())["properties"]
    assert set(props["sim"]["properties"]) == {f.name for f in fields(SimConfig)}
    assert set(props["evo"]["properties"]) == {f.name for f in fields(EvoConfig)}
    run = {f.name: f.default for f in fields(RunConfig) if f.name not in ("sim", "evo")}
    assert {k: v["default"] for k, v in props["run"]["properties"].items()} == run
    for section in ("sim", "evo", "run", "analysis", "animation", "battery"):
        assert props[section]["default"] == {}
        assert props[section]["additionalProperties"] is False
    assert "robustness" not in props  # removed: edqd.workflow.REMOVED_SECTIONS refuses it before the schema


# ---------------------------------------------------------------------------------------------------------
# the smoke preset end to end, its report, and what reruns after an edit
# ---------------------------------------------------------------------------------------------------------


SMOKE_ANALYSIS_MD5 = {
    "metrics/localmaps.csv": "65ba2660dc089f2fe5beff828b4b55d5",
    "metrics/maps.npz": "ccbeac71c4a08da613f7fbbfc6c3e79c",
    "metrics/n_occ_history.csv": "4c78b2cb59d2d693aac45ec3f3e16e73",
    "metrics/runs.csv": "d0d0988db3509a969baa2c2bdd174f12",
    "optimum.npz": "43d4f79c038df6d5c236a65f006ae8ea",
    "stats/localmap_precision.csv": "3d2101780c247f44fd2a6de716fd4f32",
    "stats/n_occ.csv": "29528a25d81fd6df4c41ab88ee977978",
    "stats/omnibus.csv": "33723165ed168c213bda85bfcc8ae546",
    "stats/swarm_map_precision.csv": "c20b3a21add12668bc9e4c41027b71b2",
    "tables/numBehaviours.csv": "4beed2348dabea6bcdcc0195fc9b8e46",
    "tables/numBehaviours.html": "68438191c6a7744e7573a4884a172bb9",
    "tables/numBehaviours.tex": "07b2035b11edfd7b8eb819acca003808",
    "tables/pairwise_tests.html": "a33a13314f1b80e53a297d76fbf4424a",
    "tables/paper_comparison.csv": "95b19228c74740288fac8df22aa0b8a8",
    "tables/paper_comparison.html": "23ab8351f20da80eb49575cb0c221c77",
    "tables/paper_comparison.tex": "2d2473417402bc1b611399af34880c45",
    "tables/paper_z.csv": "e0035667c8e946326e455b3a189990c2",
    "tables/paper_z.html": "c044a080ea5d023dcec45fe6d96168a0",
    "tables/paper_z.tex": "90e4b9be52a68c81b60c441f43088f1b",
    "tables/precisionLM.csv": "e8e0f2f42de6b9ac04928bd4d3a07371",
    "tables/precisionLM.html": "3ab2ce1867dc7cfabc64c3d6a47b7148",
    "tables/precisionLM.tex": "4e624eb24ee3d9aa21042ea65212bd5e",
    "tables/swarmP.csv": "53dfe8c7eb39e26e51cdb0bb0aa57935",
    "tables/swarmP.html": "db168da971c11b717d9598c5ddd54850",
    "tables/swarmP.tex": "b97aa8ab06c39fbde99e5bc4d062d850",
    "tables/uniqB.csv": "a3ad722b0c04db8bab4c8339aeff499d",
    "tables/uniqB.html": "f51a6637ea4d81bc7be1256b1b667a1d",
    "tables/uniqB.tex": "d2236c38647d80130d7632488c6385ba",
}
"""The smoke preset's metrics, statistics and tables (ours, N = 2: today's paths) as they were before the views of
issue 33 (measurement definitions, N = 30 and 31) were added beside them: those views must leave these bytes."""


@pytest.mark.workflow
def test_todays_metrics_stats_and_tables_are_the_bytes_they_were_before_the_views(smoke):
    import hashlib

    got = {rel: hashlib.md5((smoke / "results" / rel).read_bytes()).hexdigest() for rel in SMOKE_ANALYSIS_MD5}
    assert got == SMOKE_ANALYSIS_MD5
    assert sorted(p.relative_to(smoke / "results").as_posix() for d in ("metrics", "stats", "tables")
                  for p in (smoke / "results" / d).iterdir()) == sorted(
        [*(r for r in SMOKE_ANALYSIS_MD5 if r.split("/")[0] in ("metrics", "stats", "tables")),
         "tables/definitions.html"])


@pytest.mark.workflow
def test_the_authors_view_runs_the_same_tables_on_the_authors_measurements(smoke):
    """results/authors/: runs.csv with today's columns, its n_occ the eog n_occ each run logged; its tables and
    the page of both views side by side."""
    import pandas as pd

    from edqd.authors_record import read_authors

    ours = pd.read_csv(smoke / "results/metrics/runs.csv")
    theirs = pd.read_csv(smoke / "results/authors/metrics/runs.csv")
    assert list(theirs.columns) == list(ours.columns)
    assert list(zip(theirs["treatment"], theirs["seed"], strict=True)) == list(
        zip(ours["treatment"], ours["seed"], strict=True))
    for t, seed, n in theirs[["treatment", "seed", "n_occ"]].itertuples(index=False):
        assert n == read_authors(smoke / f"results/runs/{t}/{seed}").n_occ_eog[-1], (t, seed)
    edqd = theirs.loc[theirs["treatment"] != "mEDEA-fps", "swarm_map_precision"]
    assert ((edqd > 0) & (edqd <= 1)).all()
    page = (smoke / "results/tables/definitions.html").read_text()
    for text in ("ours, N = 2", "authors, N = 2", "Table 2 (uniqB)", "Table 5 (swarmP)"):
        assert text in page, text
    assert "Tables 2-5: each definition" in (smoke / "reports/report.html").read_text()


@pytest.mark.workflow
def test_smoke_produces_every_table_figure_and_the_report(smoke):
    for rel in OUTPUTS:
        assert (smoke / rel).stat().st_size > 0, rel
    assert (smoke / "results/figures/n_occ_violin.png").read_bytes().startswith(b"\x89PNG")
    report = (smoke / "reports/report.html").read_text()
    for name in [*FIGURES, *TABLES, "pairwise_tests", "config.html", "summary.html", "vanish-green.png",
                 "vanish-red.png", "EDQD-M3.svg", "mEDEA-fps.svg"]:
        assert name in report, name
    summary = (smoke / "results/battery/default_target/summary.html").read_text()
    for text in ("Verdict", "vanish-green", "vanish-red"):
        assert text in summary, text
    assert "poison-green" not in summary  # the default target's changes only
    assert b"data:image/gif;base64," in (smoke / "results/animations/EDQD-M3.svg").read_bytes()
    assert (smoke / "results/animations/EDQD-M3.gif").read_bytes().startswith(b"GIF8")
    for text in ("Swarm diversity", "Paper comparison", "Configuration", "Battery (default target)", "Animations",
                 "These results:",
                 "preset <tt class=\\\"docutils literal\\\">smoke</tt>"):
        assert text in report, text


@pytest.mark.workflow
def test_the_report_labels_the_results_it_shows_not_the_command_line(smoke):
    """The smoke report is made without --config (conftest): its home page and captions are the smoke run's."""
    report = (smoke / "reports/report.html").read_text()
    for text in ("20 robots, 8\\ngenerations of 200 iterations", "(generation 7, the last of 0 to 7 in history.csv)",
                 "(2 runs per treatment)",
                 "This run used\\n2 seeds and 8 generations"):
        assert text in report, text
    for text in ("generation 999,", "(generation 8)", "30 runs per treatment"):
        assert text not in report, text
    assert (smoke / "results/provenance.json").exists()


@pytest.mark.workflow
def test_a_report_whose_config_disagrees_with_the_results_stops_naming_both(smoke):
    r = snakemake(smoke, "--report", "reports/other.html", "--config", "preset=quick")
    assert r.returncode != 0
    assert "preset 'quick' here, 'smoke' in results/config.yaml" in r.stdout, r.stdout[-3000:]
    assert not (smoke / "reports/other.html").exists()


@pytest.mark.workflow
def test_the_paper_comes_first_and_each_job_is_one_short_line(smoke):
    """Simulations before the battery jobs they make ready, then the paper's analysis before the rest."""
    out = (smoke / "snakemake-run.txt").read_text()
    started = re.findall(r"^Job \d+: (\w+): (.*)$", out, re.M)
    assert len(started) == sum(jobs(10).values()), out[-3000:]  # every job, the target `all` by its message
    order = [rule for rule, _ in started]
    last = {rule: max(i for i, r in enumerate(order) if r == rule) for rule in order}
    first = {rule: min(i for i, r in enumerate(order) if r == rule) for rule in order}
    assert last["simulate"] < first["battery_run"]
    for paper in ("optimum", "metrics", "stats", "tables", "figures", "paper_comparison"):
        assert first[paper] < last["battery_run"], paper
    assert "(progress: logs/simulate/EDQD-M3/0.log)" in out
    assert '{"evo"' not in out  # no settings JSON on the terminal
    assert "Shell command" not in out  # nor the commands, by default
    assert len(out) / len(started) < 400, f"{len(out) / len(started):.0f} characters of terminal output per job"


def _dry(wd: Path, *extra: str) -> dict[str, int]:
    r = snakemake(wd, "-n", *extra, "--config", "preset=smoke")  # a target before --config, which takes the rest
    assert r.returncode == 0, r.stdout[-3000:]
    return job_counts(r.stdout)


# An edit of a file's code (a comment or a docstring is no edit of it: edqd.stages hashes the code's meaning).
AN_EDIT = "\n_AN_EDIT = 1\n"


def _edited(wd: Path, rel: str):
    """Context: append a line of code to the copy's src/edqd/REL, restore it on exit."""
    @contextlib.contextmanager
    def cm():
        path = wd / "src" / "edqd" / rel
        text = path.read_text()
        path.write_text(text + AN_EDIT)
        try:
            yield
        finally:
            path.write_text(text)

    return cm()


@pytest.mark.workflow
def test_nothing_reruns_after_a_touch_a_docstring_a_comment_or_a_help_text(smoke):
    """Issue 36: the stages' hashes are of the code's meaning, and cli.py (the parser, its help) is no step's."""
    assert _dry(smoke) == {}
    src = smoke / "src/edqd"
    for f in src.rglob("*.py"):
        f.touch()
    kernels, cli = src / "sim/_loop.py", src / "cli.py"
    texts = {f: f.read_text() for f in (kernels, cli)}
    doc = ast.get_docstring(ast.parse(texts[kernels]), clean=False)
    help_text = "one run: run.npz, history.csv, final_state.npz"
    edited = texts[kernels].replace(doc, doc + " Said otherwise.", 1) + "\n# a comment\n"
    assert ast.get_docstring(ast.parse(edited), clean=False) == doc + " Said otherwise."
    assert help_text in texts[cli]
    try:
        kernels.write_text(edited)
        cli.write_text(texts[cli].replace(help_text, "one run, said otherwise"))
        assert _dry(smoke) == {}
    finally:
        for f, text in texts.items():
            f.write_text(text)


def dry_runs(wd: Path, runs: dict[str, tuple[str | None, list[str]]]) -> dict[str, dict[str, int]]:
    """Job counts of the smoke dry runs ``{label: (file of src/edqd to edit for it or None, extra arguments)}``."""
    out = snakemake_runs(wd, {k: (rel, ["-n", *extra, "--config", "preset=smoke"]) for k, (rel, extra) in runs.items()})
    for label, (ok, text) in out.items():
        assert ok, f"{label}: {text[-3000:]}"
    return {label: job_counts(text) for label, (ok, text) in out.items()}


def rule_commands(wd: Path) -> dict[str, str]:
    """{rule: the subcommand of its `edqd SUBCOMMAND` shell command}, from the workflow's rule files.

    A rule made in the battery's loop over its analyses (``name: f"battery_analyse{_suffix}"``) is both the target
    `battery`'s and the default target's (suffix ``_default_target``).
    """
    out = {}
    for f in sorted((wd / "workflow/rules").glob("*.smk")):
        for m in re.finditer(r"^( *)rule( \w+)?:\n(.*?)(?=^ *rule[ :]|\Z)", f.read_text(), re.M | re.S):
            named = re.search(r'name:\s*\n\s*f"(\w+)(\{_suffix\})?"', m.group(3))
            names = ([m.group(2).strip()] if m.group(2) else
                     [named.group(1), *([named.group(1) + "_default_target"] if named.group(2) else [])])
            cmd = re.search(r'shell:\s*\n\s*"edqd ([\w-]+)', m.group(3))
            assert cmd, names
            out |= dict.fromkeys(names, cmd.group(1))
    return out


@pytest.mark.workflow
def test_an_edit_of_any_source_file_reruns_exactly_the_steps_that_import_it(smoke_copy):
    """Issue 11: every source file of the package edited in turn; a dry run on the finished smoke run must rerun
    the rules whose `edqd` subcommand can import the file (edqd.stages), and what follows them, and nothing else:
    the same jobs as a dry run that forces exactly those rules (on a copy of the run, so that the edits cannot
    reach the tests that read it)."""
    smoke = smoke_copy
    from edqd.stages import stage_modules

    src = smoke / "src" / "edqd"
    rules = rule_commands(smoke)
    assert set(rules) == set(ANALYSIS) - {"all"} | {"simulate", "ablation_compare"} | BATTERY_RULES | AUTHORS_RULES
    modules = {sub: {m.removeprefix("edqd").replace(".", "/").strip("/") for m in stage_modules(sub, src)}
               for sub in set(rules.values())}

    def rel_module(rel: str) -> str:
        return rel.removesuffix(".py").removesuffix("__init__").rstrip("/")

    files = sorted(p.relative_to(src).as_posix() for p in src.rglob("*.py") if "__pycache__" not in p.parts)
    # ablation_compare and the target `battery`'s analysis are not part of the default target (forcing them would
    # add their jobs); battery_run is (the default target's changes)
    importers = {rel: sorted(r for r, sub in rules.items() if rel_module(rel) in modules[sub]
                             and r not in ("ablation_compare", "battery_analyse", "battery_figures")
                             and r not in AUTHORS_RULES) for rel in files}
    forced = {tuple(rs) for rs in importers.values() if rs}
    runs = {f"edit {rel}": (rel, []) for rel in files}
    runs |= {f"force {' '.join(rs)}": (None, ["--forcerun", *rs]) for rs in forced}
    counts = dry_runs(smoke, runs)
    for rel in files:
        expected = counts[f"force {' '.join(importers[rel])}"] if importers[rel] else {}
        assert counts[f"edit {rel}"] == expected, rel
    # what the review found (the hand-kept lists had these wrong), said here without edqd.stages
    assert counts["edit viz/animation.py"] == {"animate": 2, "all": 1}
    for rel in ("_validate.py", "__init__.py", "steps/_common.py"):
        assert counts[f"edit {rel}"] == jobs(10), rel
    assert counts["edit steps/run.py"] == {k: n for k, n in jobs(10).items() if k != "config_report"}
    for rel in ("cli.py", "progress.py", "steps/progress.py", "stages.py"):  # the parser is no step's (issue 36)
        assert counts[f"edit {rel}"] == {}, rel
    assert counts["edit analysis/_ablation.py"] == {}  # the ablation's comparison is not part of the default target
    # the default target's changed world is the battery's vanish: its jobs and analysis, nothing of the other changes
    for rel in ("battery.py", "changes.py"):
        assert counts[f"edit {rel}"] == {"battery_run": 20, **DEFAULT_BATTERY_ANALYSIS}, rel
    assert counts["edit analysis/_battery.py"] == DEFAULT_BATTERY_ANALYSIS
    assert _dry(smoke) == {}  # every file restored: nothing is left to do


@pytest.mark.workflow
def test_a_figure_setting_reruns_only_the_figures(smoke, tmp_path):
    (tmp_path / "dpi.yaml").write_text("analysis:\n  dpi: 100\n")
    assert _dry(smoke, "--configfile", str(tmp_path / "dpi.yaml")) == {"figures": 1,
                                                                         "battery_figures_default_target": 1,
                                                                         "config_report": 1, "all": 1}


@pytest.mark.workflow
def test_battery_settings_rerun_only_the_default_targets_battery_steps(smoke, tmp_path):
    """The battery's section is not in results/config.yaml (config_report does not rerun); its analysis settings
    rerun the analysis, its K every job of the default target's changes."""
    (tmp_path / "r.yaml").write_text("battery:\n  recovery_fraction: 0.5\n")
    (tmp_path / "k.yaml").write_text("battery:\n  generations: 2\n")
    counts = dry_runs(smoke, {f: (None, ["--configfile", str(tmp_path / f)]) for f in ("r.yaml", "k.yaml")})
    assert counts["r.yaml"] == DEFAULT_BATTERY_ANALYSIS
    assert counts["k.yaml"] == {"battery_run": 20, **DEFAULT_BATTERY_ANALYSIS}


@pytest.mark.workflow
def test_the_battery_under_smoke_and_what_its_edits_and_settings_rerun(smoke_copy, tmp_path):
    """The target `battery` on a copy of the finished smoke run: its outputs; a (run, change)'s files the same
    whichever target made them; then the default target has nothing to do, a battery setting reruns only the
    battery's steps, and an edit of the battery's code only the steps importing it."""
    smoke = smoke_copy
    import shutil

    # the vanish jobs as the default target made them alone; removed, the target `battery` makes them again with
    # every other change, and their bytes must not depend on which target asked for them
    vanish = sorted(p.relative_to(smoke) for c in ("vanish-green", "vanish-red")
                    for p in (smoke / "results/battery" / c).rglob("*") if p.is_file())
    assert len(vanish) == 2 * 10 * 4  # adaptation, library, deployed, experiment per run
    by_all = {p: (smoke / p).read_bytes() for p in vanish}
    for c in ("vanish-green", "vanish-red"):
        shutil.rmtree(smoke / "results/battery" / c)
    r = snakemake(smoke, "--cores", "2", "battery", "--config", "preset=smoke", timeout=1800)
    assert r.returncode == 0, r.stdout[-5000:]
    assert job_counts(r.stdout) == {"battery_run": 10 * len(BATTERY_CHANGES), "battery_analyse": 1,
                                    "battery_figures": 1, "battery": 1}
    assert {p: (smoke / p).read_bytes() for p in vanish} == by_all
    # newer inputs with the same bytes: Snakemake compares their checksums, so the default target has nothing to do
    r = snakemake(smoke, "--cores", "2", "--config", "preset=smoke")
    assert job_counts(r.stdout) == {}, r.stdout[-3000:]
    for rel in ("summary.html", "tests.html", "metrics.csv", "references.csv", "deploy.csv", "cells.csv",
                *(f"figures/{c}.{x}" for c in BATTERY_CHANGES for x in ("png", "pdf"))):
        assert (smoke / "results/battery" / rel).stat().st_size > 0, rel
    for c in BATTERY_CHANGES:
        for f in ("adaptation.csv", "deployed.csv", "library.csv", "experiment.json"):
            assert (smoke / "results/battery" / c / "EDQD-M3/1" / f).is_file(), (c, f)
    summary = (smoke / "results/battery/summary.html").read_text()
    assert "Primary metric of every change, fixed before" in summary
    _check_record_script(smoke, summary)
    (tmp_path / "b.yaml").write_text("battery:\n  reference_window: 3\n")  # read by both analyses
    (tmp_path / "d.yaml").write_text("battery:\n  deploy_maps: keep\n")  # read by every battery job
    b, d = ["--configfile", str(tmp_path / "b.yaml")], ["--configfile", str(tmp_path / "d.yaml")]
    counts = dry_runs(smoke, {"default": (None, []), "b": (None, b), "battery b": (None, ["battery", *b]),
                              "d": (None, d), "battery d": (None, ["battery", *d]),
                              "battery.py": ("battery.py", ["battery"]),
                              "_battery.py": ("analysis/_battery.py", ["battery"])})
    assert counts["default"] == {}  # the default target is untouched
    assert counts["b"] == DEFAULT_BATTERY_ANALYSIS
    assert counts["battery b"] == {"battery_analyse": 1, "battery_figures": 1, "battery": 1}
    assert counts["d"] == {"battery_run": 20, **DEFAULT_BATTERY_ANALYSIS}
    assert counts["battery d"] == {"battery_run": 10 * len(BATTERY_CHANGES), "battery_analyse": 1,
                                   "battery_figures": 1, "battery": 1}
    assert counts["battery.py"] == {"battery_run": 10 * len(BATTERY_CHANGES), "battery_analyse": 1,
                                    "battery_figures": 1, "battery": 1}
    assert counts["_battery.py"] == {"battery_analyse": 1, "battery_figures": 1, "battery": 1}


def _check_record_script(wd: Path, battery_summary: str) -> None:
    """scripts/reproduction_record.py on a finished run with its battery: every part, the battery's verdicts as
    its summary states them, and CPU beside wall time per rule (docs/reproduction.md is made from this)."""
    r = subprocess.run([sys.executable, str(ROOT / "scripts/reproduction_record.py"), "--root", str(wd),
                        "--figures", str(wd / "record-figures")], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
    heads = re.findall(r"^## (.+)$", r.stdout, re.M)
    assert heads == ["Table 3 (numBehaviours): n_occ", "The pairwise conclusions (Tables 2, 4, 5)", "The battery",
                     "Job times (benchmarks/)"]
    battery = r.stdout.split("## The battery")[1].split("## Job times")[0]
    rows = [line.split(" | ") for line in battery.splitlines() if line.startswith("| ") and " | mEDEA-fps | " in line
            and line.count("|") == 13]
    verdict = {row[0].lstrip("| "): row[2] for row in rows}
    assert sorted(verdict) == sorted(BATTERY_CHANGES)
    family = [line.split(" | ") for line in battery.splitlines() if re.match(r"^\| \S+ \| [a-z ]+ \| EDQD-", line)]
    assert len(family) == 4 * len(BATTERY_CHANGES)  # every EDQD variant against mEDEA-fps under every change
    for row in family:  # the family's verdict is the medians table's; A12 with its interval
        assert row[1] == verdict[row[0].lstrip("| ")], row
        assert re.fullmatch(r"[0-9.]+ \[([0-9.]+|nan), ([0-9.]+|nan)\]", row[5]), row
    text = re.sub(r"<[^>]+>", " ", battery_summary)
    for change, v in verdict.items():  # the summary's paragraph ends each change with its verdict
        stated = re.search(re.escape(change) + r": over the K lifetimes .*?of the battery: ([a-z ]+)\.", text)
        assert stated, change
        assert stated.group(1) == v, (change, v)
    times = r.stdout.split("## Job times")[1]
    assert ("| rule | jobs | resumed | total_s | median_s | max_s | cpu_total_s | median_cpu_s | max_rss_mb | "
            "mean_load |") in times
    for rule, n in (("simulate", 10), ("battery", 10 * len(BATTERY_CHANGES))):  # battery: a job per change
        assert re.search(rf"^\| {rule} \| {n} \| 0 \|", times, re.M), rule  # nothing was stopped
    names = {f.name for f in (wd / "record-figures").iterdir()}
    assert {f"full_battery_{c}.png" for c in BATTERY_CHANGES} <= names
    assert "full_n_occ_violin.png" in names
