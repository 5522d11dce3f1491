"""The fidelity ablation (docs/fidelity.md §3): its target's jobs, the paper-reading config, and the target end to
end with the smoke preset. The comparison logic on hand-made statistics: tests/analysis/test_ablation.py.

The workflow runs in a copy made by test_workflow.copy_workflow, as the other workflow tests do.
"""

from __future__ import annotations

import json
import re
import shlex
from dataclasses import fields
from pathlib import Path

import pandas as pd
import pytest
import yaml

from edqd.config import RunConfig, load_config

from .test_workflow import ROOT, copy_workflow, job_counts, snakemake

TREATMENTS = ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps"]
ABLATION_JOBS = {"optimum": 2, "metrics": 2, "stats": 2, "ablation_compare": 1, "ablation": 1}


def _config() -> dict:
    return yaml.safe_load((ROOT / "config.yaml").read_text())


@pytest.fixture(scope="module")
def ablation_copy(tmp_path_factory) -> Path:
    wd = copy_workflow(tmp_path_factory.mktemp("ablation"))
    (wd / "ablation_smoke.yaml").write_text("ablation:\n  preset: smoke\n")
    return wd


def _simulate_commands(output: str) -> list[list[str]]:
    """The `edqd run` command of every simulate job of a dry run with -p, split into arguments."""
    return [shlex.split(line[line.index("edqd run"):].split(" > ")[0])
            for line in output.splitlines() if "edqd run --treatment" in line]


def _arg(cmd: list[str], name: str) -> str:
    return cmd[cmd.index(name) + 1]


# ---------------------------------------------------------------------------------------------------------
# the target's jobs and the config of each reading (dry runs)
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("configfile", "n_sim"), [("ablation_smoke.yaml", 2 * 5 * 2), (None, 2 * 5 * 5)],
                         ids=["smoke", "quick"])
def test_dry_run_lists_the_ablation_jobs_only(ablation_copy, configfile, n_sim):
    extra = ("--configfile", configfile) if configfile else ()
    r = snakemake(ablation_copy, "-n", "-p", "ablation", *extra)
    assert r.returncode == 0, r.stdout[-3000:]
    assert job_counts(r.stdout) == {"simulate": n_sim, **ABLATION_JOBS}  # nothing of the main target
    outs = [_arg(c, "--out") for c in _simulate_commands(r.stdout)]
    assert len(outs) == n_sim
    for reading in ("authors", "paper"):
        assert sum(o.startswith(f"results/ablation/{reading}/runs/") for o in outs) == n_sim // 2


def test_the_main_target_is_unchanged_by_the_ablation_section(ablation_copy):
    r = snakemake(ablation_copy, "-n", "--configfile", "ablation_smoke.yaml")
    assert r.returncode == 0, r.stdout[-3000:]
    assert job_counts(r.stdout)["simulate"] == 155
    assert "results/ablation" not in r.stdout


def test_paper_reading_resolves_to_valid_run_configs_for_every_treatment(ablation_copy):
    """The config-json of every simulate job of the quick ablation: a valid RunConfig; the paper's runs carry
    exactly the switches of ablation.paper_reading, the authors' runs config.yaml's values, and nothing else differs."""
    from edqd.run import Run

    cfg = _config()
    reading = cfg["ablation"]["paper_reading"]
    assert cfg["ablation"]["preset"] == "quick"
    r = snakemake(ablation_copy, "-n", "-p", "ablation")
    assert r.returncode == 0, r.stdout[-3000:]
    by_arm: dict[tuple[str, str], RunConfig] = {}
    for cmd in _simulate_commands(r.stdout):
        arm = _arg(cmd, "--out").split("/")[2]
        settings = _arg(cmd, "--config-json")
        assert settings.startswith("@results/settings/run-"), settings  # a settings file, not inline JSON
        rc = RunConfig.from_dict(json.loads((ablation_copy / settings[1:]).read_text()))
        key = (arm, _arg(cmd, "--treatment"))
        assert by_arm.setdefault(key, rc) == rc  # the same config for every seed
    assert set(by_arm) == {(a, t) for a in ("authors", "paper") for t in TREATMENTS}
    authors = RunConfig.from_dict(load_config(ROOT / "config.yaml", "quick"))
    want = authors.to_dict()
    for section, values in reading.items():
        want[section].update(values)
    paper = RunConfig.from_dict(want)
    assert paper != authors
    for t in TREATMENTS:
        assert by_arm[("authors", t)] == authors
        assert by_arm[("paper", t)] == paper
        Run(paper, t, 0)  # the treatment accepts the paper's reading (builds its swarm and evolution)


def test_paper_reading_names_the_paper_value_of_real_switches():
    """Every key of paper_reading is a quirk switch of docs/fidelity.md §2 (the schema's list is that table's) with a
    value other than the authors' default; Q20 (no paper value) is left out."""
    from edqd.evo import EvoConfig
    from edqd.sim import SimConfig

    text = (ROOT / "docs/fidelity.md").read_text()
    table = text[text.index("## 2."):].split("\n## ")[0]
    switches = {m for row in table.splitlines() if row.startswith("| Q")
                for m in re.findall(r"`((?:sim|evo)\.\w+)`", row.rstrip(" |").split("|")[-1])}
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    props = schema["properties"]["ablation"]["properties"]["paper_reading"]["properties"]
    assert {f"{s}.{k}" for s in ("sim", "evo") for k in props[s]["propertyNames"]["enum"]} == switches
    defaults = {"sim": {f.name: f.default for f in fields(SimConfig)},
                "evo": {f.name: f.default for f in fields(EvoConfig)}}
    reading = _config()["ablation"]["paper_reading"]
    for section, values in reading.items():
        for k, v in values.items():
            assert f"{section}.{k}" in switches, k
            assert v != defaults[section][k], k
    assert "ratio_when_no_tokens" not in reading["evo"]


@pytest.mark.parametrize(("override", "message"), [
    ("ablation:\n  paper_reading:\n    evo:\n      n_bins: 10\n", "ablation.paper_reading.evo: 'n_bins' is not one of"),
    ("ablation:\n  paper_reading:\n    evo:\n      tie_break: centre\n",
     "ablation.paper_reading.evo.tie_break: 'centre' is not one of ['misscaled', 'cell_centre']"),
    ("ablation:\n  preset: quik\n", "ablation.preset: got 'quik', allowed: ['paper', 'quick', 'smoke']"),
], ids=["not-a-switch", "bad-value", "unknown-preset"])
def test_ablation_config_errors_name_the_field(ablation_copy, tmp_path, override, message):
    (tmp_path / "bad.yaml").write_text(override)
    r = snakemake(ablation_copy, "-n", "ablation", "--configfile", str(tmp_path / "bad.yaml"))
    assert r.returncode != 0
    assert message in r.stdout, r.stdout[-2000:]


# ---------------------------------------------------------------------------------------------------------
# the target end to end (smoke preset: 2 readings x 5 treatments x 2 seeds, about 25 s) and its report
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.workflow
def test_ablation_end_to_end_with_the_smoke_preset(tmp_path):
    wd = copy_workflow(tmp_path / "wf")
    (wd / "ablation_smoke.yaml").write_text("ablation:\n  preset: smoke\n")
    r = snakemake(wd, "ablation", "--workflow-profile", "workflow/profiles/default", "--cores", "2",
                  "--configfile", "ablation_smoke.yaml")
    assert r.returncode == 0, r.stdout[-5000:]
    assert job_counts(r.stdout) == {"simulate": 2 * 5 * 2, **ABLATION_JOBS}, r.stdout[-3000:]
    assert not (wd / "results/runs").exists()  # nothing of the main workflow
    assert not (wd / "results/tables").exists()
    # each reading ran its own config: the paper's runs carry every switch of paper_reading
    from edqd._io import load_npz

    reading = _config()["ablation"]["paper_reading"]
    for arm, want in (("authors", "misscaled"), ("paper", "cell_centre")):
        cfg = json.loads(str(load_npz(wd / f"results/ablation/{arm}/runs/EDQD-M3/1/run.npz")["config_json"]))
        assert cfg["evo"]["tie_break"] == want
        assert cfg["sim"]["n_robots"] == 20  # the smoke preset
    paper = json.loads(str(load_npz(wd / "results/ablation/paper/runs/EDQD-R/0/run.npz")["config_json"]))
    for section, values in reading.items():
        for k, v in values.items():
            if (section, k) != ("evo", "dist_norm_radius"):  # the smoke preset's small arena sets its own
                assert paper[section][k] == v, k
    table = pd.read_csv(wd / "results/ablation/comparison.csv")
    assert table["kind"].tolist() == ["pair"] * 22 + ["median_n_occ"] * 5  # every pair of Tables 2, 4 and 5
    assert table.loc[table["kind"] == "median_n_occ", "authors_runs"].tolist() == [2] * 5
    html = (wd / "results/ablation/comparison.html").read_text()
    assert "pairwise conclusions" in html
    assert "preset smoke" in html
    assert (wd / "results/ablation/comparison.tex").stat().st_size > 0
    # the report of the ablation target holds the comparison under its own category
    r = snakemake(wd, "ablation", "--report", "reports/ablation.html", "--configfile", "ablation_smoke.yaml")
    assert r.returncode == 0, r.stdout[-3000:]
    report = (wd / "reports/ablation.html").read_text()
    assert '"Fidelity ablation"' in report
    assert "comparison.html" in report
