"""The fidelity ablation (docs/fidelity.md §3): its target's jobs, the paper-reading config, the comparison logic on
hand-made statistics, and the target end to end with the smoke preset.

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

from edqd.analysis import ABLATION_COLUMNS, ablation_comparison, ablation_summary, write_comparison
from edqd.cli import main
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
    assert job_counts(r.stdout)["simulate"] == 150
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
# the comparison on hand-made statistics
# ---------------------------------------------------------------------------------------------------------


def _stats(name: str, cells: dict[tuple[str, str], tuple[str, float]]) -> pd.DataFrame:
    """A pairwise stats table as `edqd stats` writes it (the columns the comparison reads)."""
    return pd.DataFrame([{"metric": name, "treatment_a": a, "treatment_b": b, "direction": d, "p": p,
                          "significant": p < 0.05, "test": "kruskal"} for (a, b), (d, p) in cells.items()],
                        columns=["metric", "treatment_a", "treatment_b", "direction", "p", "significant", "test"])


def _metrics(n_occ: dict[str, list[int]]) -> pd.DataFrame:
    return pd.DataFrame([{"treatment": t, "seed": s, "n_occ": v} for t, vs in n_occ.items()
                         for s, v in enumerate(vs)])


@pytest.fixture
def hand_made():
    """Two readings of EDQD-R, EDQD-M1, mEDEA-fps, with each kind of verdict once."""
    r_m1, r_me, m1_me = ("EDQD-R", "EDQD-M1"), ("EDQD-R", "mEDEA-fps"), ("EDQD-M1", "mEDEA-fps")
    stats = {
        "authors": {
            # paper: R < M1 (sig.), R > mEDEA (sig.), M1 > mEDEA (sig.)
            "n_occ": _stats("n_occ", {r_m1: ("<", 0.001), r_me: (">", 0.01), m1_me: ("<", 0.02)}),
            "localmap_precision": _stats("localmap_precision", {r_m1: ("<", 0.001)}),
            "swarm_map_precision": _stats("swarm_map_precision", {r_m1: ("=", 0.5)}),
        },
        "paper": {
            "n_occ": _stats("n_occ", {r_m1: ("=", 0.2), r_me: (">", 0.001), m1_me: ("=", 0.3)}),
            "localmap_precision": _stats("localmap_precision", {}),  # too few values: no pairs
            "swarm_map_precision": _stats("swarm_map_precision", {r_m1: ("<", 0.01)}),
        },
    }
    metrics = {"authors": _metrics({"EDQD-R": [10, 12, 14], "EDQD-M1": [20, 21, 22], "mEDEA-fps": [5, 6, 7]}),
               "paper": _metrics({"EDQD-R": [11, 13], "EDQD-M1": [30, 31], "mEDEA-fps": [8, 8]})}
    return metrics, stats, ["EDQD-R", "EDQD-M1", "mEDEA-fps"]


def test_comparison_verdicts(hand_made):
    table = ablation_comparison(*hand_made)
    assert list(table.columns) == list(ABLATION_COLUMNS)
    pairs = table.loc[table["kind"] == "pair"].set_index(["table", "treatment_a", "treatment_b"])
    t2, t4, t5 = "Table 2 (tab:uniqB)", "Table 4 (tab:precisionLM)", "Table 5 (tab:swarmP)"
    assert list(pairs.index) == [(t2, "EDQD-R", "EDQD-M1"), (t2, "EDQD-R", "mEDEA-fps"),
                                 (t2, "EDQD-M1", "mEDEA-fps"), (t4, "EDQD-R", "EDQD-M1"), (t5, "EDQD-R", "EDQD-M1")]
    verdicts = pairs[["holds_authors", "holds_paper", "readings_differ", "conclusion_changes"]]
    # R < M1: holds under the authors' reading, not under the paper's (=): the conclusion changes
    assert tuple(verdicts.loc[(t2, "EDQD-R", "EDQD-M1")]) == (True, False, True, True)
    # R > mEDEA: holds under both
    assert tuple(verdicts.loc[(t2, "EDQD-R", "mEDEA-fps")]) == (True, True, False, False)
    # M1 > mEDEA in the paper; "<" under the authors' reading, "=" under the paper's: neither holds, they differ
    assert tuple(verdicts.loc[(t2, "EDQD-M1", "mEDEA-fps")]) == (False, False, True, False)
    # tested under the authors' reading only: no verdict for the paper's, no change
    row = pairs.loc[(t4, "EDQD-R", "EDQD-M1")]
    assert row["holds_authors"] is True
    assert row["holds_paper"] is None
    assert row["conclusion_changes"] is None
    assert pd.isna(row["paper_direction"])
    # the paper: R = M1 (n.s.); "=" then "<" (sig.): holds under the authors' reading only
    assert tuple(verdicts.loc[(t5, "EDQD-R", "EDQD-M1")]) == (True, False, True, True)
    assert pairs.loc[(t2, "EDQD-R", "EDQD-M1"), "published_p"] == pytest.approx(9.21e-06)
    assert pairs.loc[(t2, "EDQD-R", "EDQD-M1"), "paper_p"] == pytest.approx(0.2)

    med = table.loc[table["kind"] == "median_n_occ"].set_index("treatment_a")
    assert list(med.index) == ["EDQD-R", "EDQD-M1", "mEDEA-fps"]
    assert med.loc["EDQD-M1", ["published_median", "authors_median", "paper_median"]].tolist() == [94.0, 21.0, 30.5]
    assert med.loc["mEDEA-fps", ["authors_runs", "paper_runs"]].tolist() == [3, 2]

    summary = ablation_summary(table)
    assert summary.startswith("Of the paper's 5 pairwise conclusions (Tables 2, 4 and 5), 4 hold under the "
                              "authors' reading and 1 under the paper's reading. 2 change between the readings: ")
    assert "Table 2 EDQD-R vs EDQD-M1 (holds under the authors' reading only" in summary
    assert summary.endswith("The two readings differ in direction or significance in 3 of 5 pairs.")


def test_comparison_needs_both_readings(hand_made):
    metrics, stats, treatments = hand_made
    with pytest.raises(ValueError, match=r"stats: missing reading\(s\) \['paper'\]"):
        ablation_comparison(metrics, {"authors": stats["authors"]}, treatments)


def test_comparison_files_and_cli(hand_made, tmp_path, capsys):
    metrics, stats, treatments = hand_made
    args = {}
    for reading in ("authors", "paper"):
        d = tmp_path / reading
        (d / "stats").mkdir(parents=True)
        metrics[reading].to_csv(d / "runs.csv", index=False)
        paths = [d / "runs.csv"]
        for name, df in stats[reading].items():
            df.to_csv(d / "stats" / f"{name}.csv", index=False)
            paths.append(d / "stats" / f"{name}.csv")
        args[reading] = [str(p) for p in paths]
    settings = json.dumps({"treatments": treatments, "alpha": 0.05, "preset": "smoke", "seeds": 3, "generations": 8,
                           "paper_reading": {"evo": {"tie_break": "cell_centre"}},
                           "authors_reading": {"evo": {"tie_break": "misscaled"}}})
    out = [tmp_path / "out" / f"comparison.{x}" for x in ("csv", "html", "tex")]
    assert main(["ablation-compare", "--authors", *args["authors"], "--paper", *args["paper"], "--config-json",
                 settings, "--out", *map(str, out)]) == 0
    got = pd.read_csv(out[0])
    assert list(got.columns) == list(ABLATION_COLUMNS)
    changes = [None if pd.isna(v) else str(v) for v in got["conclusion_changes"]]
    assert changes == ["True", "False", "False", None, "True", None, None, None]
    html = out[1].read_text()
    assert "2 change between the readings" in html
    assert "<tt>evo.tie_break</tt>" in html
    assert html.count("<tr class=\"no\">") == 2
    assert "preset smoke, 3 seeds per treatment, 8 generations" in html
    tex = out[2].read_text()
    assert "\\label{tab:ablation}" in tex
    assert "EDQD-R vs EDQD-M1 $\\ast$" in tex
    # the same table from the function
    write_comparison(tmp_path / "again.csv", ablation_comparison(metrics, stats, treatments), {})
    assert (tmp_path / "again.csv").read_text() == out[0].read_text()
    # a missing input is an error naming it
    capsys.readouterr()
    assert main(["ablation-compare", "--authors", *args["authors"][:-1], "--paper", *args["paper"],
                 "--out", str(out[0])]) == 2
    assert "--authors: missing ['swarm_map_precision.csv']" in capsys.readouterr().err
    assert main(["ablation-compare", "--authors", *args["authors"], "--paper", *args["paper"],
                 "--out", str(tmp_path / "table.csv")]) == 2
    assert "table.csv: not a file this step writes" in capsys.readouterr().err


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
