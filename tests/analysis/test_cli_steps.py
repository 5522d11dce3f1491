"""The analysis subcommands the workflow's rules call, chained on hand-made runs, and their input errors."""

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from edqd.analysis import EMPTY, FIGURES, METRIC_COLUMNS
from edqd.cli import main

SETTINGS = json.dumps({"treatments": ["EDQD-R", "EDQD-M1", "mEDEA-fps"], "alpha": 0.05, "drawn_seed": 0,
                       "smoothing_span": 0.1, "dpi": 50})
STATS = ["n_occ", "localmap_precision", "swarm_map_precision", "omnibus"]


@pytest.fixture
def chain(experiment, tmp_path):
    """optimum -> metrics -> stats, as the rules run them; returns the output paths."""
    _, runs, histories = experiment
    out = tmp_path / "results"
    opt = out / "optimum.npz"
    assert main(["optimum", "--runs", *map(str, runs), "--out", str(opt)]) == 0
    m = {k: out / "metrics" / k for k in ("runs.csv", "n_occ_history.csv", "maps.npz", "localmaps.csv")}
    assert main(["metrics", "--runs", *map(str, runs), "--histories", *map(str, histories), "--optimum", str(opt),
                 "--out", *map(str, m.values())]) == 0
    s = [out / "stats" / f"{k}.csv" for k in STATS]
    assert main(["stats", "--metrics", str(m["runs.csv"]), "--config-json", SETTINGS, "--out", *map(str, s)]) == 0
    return out, opt, m, s


def test_optimum_metrics_stats(chain):
    _, opt, m, s = chain
    o = np.load(opt)
    assert o["fitness"][0, 0] == 4.0
    assert o["fitness"][1, 1] == 2.0
    assert int((o["fitness"] != EMPTY).sum()) == 3
    assert int(o["n_runs"]) == 6
    metrics = pd.read_csv(m["runs.csv"])
    assert list(metrics.columns) == list(METRIC_COLUMNS)
    assert len(metrics) == 6
    assert metrics.loc[0, "localmap_precision"] == pytest.approx(0.5)
    assert len(pd.read_csv(m["n_occ_history.csv"])) == 18
    assert np.load(m["maps.npz"])["expressed"].shape == (6, 15, 15)
    assert len(pd.read_csv(m["localmaps.csv"])) == 12
    n_occ = pd.read_csv(s[0])
    assert len(n_occ) == 3
    assert set(n_occ["metric"]) == {"n_occ"}
    assert len(pd.read_csv(s[1])) == 1  # EDQD-R vs EDQD-M1 only
    assert list(pd.read_csv(s[3])["metric"]) == ["n_occ", "localmap_precision", "swarm_map_precision"]


def test_tables_and_figures(chain, experiment):
    out, _, m, s = chain
    _, runs, _ = experiment
    tables = [out / "tables" / f"{t}.{x}" for t in ("uniqB", "numBehaviours", "precisionLM", "swarmP",
                                                    "paper_comparison", "paper_z") for x in ("csv", "tex", "html")]
    tables.append(out / "tables" / "pairwise_tests.html")
    assert main(["tables", "--metrics", str(m["runs.csv"]), "--stats", *map(str, s), "--config-json", SETTINGS,
                 "--out", *map(str, tables)]) == 0
    assert all(p.stat().st_size > 0 for p in tables)
    uniq = pd.read_csv(out / "tables" / "uniqB.csv", index_col=0)
    assert list(uniq.columns) == ["EDQD-M1", "mEDEA-fps"]
    figures = [out / "figures" / f"{f}.png" for f in FIGURES]
    assert main(["figures", "--metrics", str(m["runs.csv"]), "--history", str(m["n_occ_history.csv"]),
                 "--maps", str(m["maps.npz"]), "--runs", *map(str, runs), "--config-json", SETTINGS,
                 "--out", *map(str, figures)]) == 0
    assert all(p.stat().st_size > 0 for p in figures)


def test_figures_draw_the_bins_of_the_runs_and_refuse_runs_binned_differently(chain, experiment, make_run,
                                                                               write_run, tmp_path, capsys):
    """The maps' geometry is the runs' (their evo.bin_scale), not a setting of the figures step."""
    out, _, m, _ = chain
    _, runs, _ = experiment
    args = ["figures", "--metrics", str(m["runs.csv"]), "--history", str(m["n_occ_history.csv"]),
            "--maps", str(m["maps.npz"]), "--config-json", SETTINGS]
    drawn = {}
    for scale in (14.5, 15.0):
        paper = [write_run(tmp_path / f"scale{scale}", make_run("EDQD-R", k, bin_scale=scale))[0] for k in (0, 1)]
        fig = tmp_path / f"scale{scale}" / "expressed_map_occupancy.png"
        assert main([*args, "--runs", *map(str, paper), "--out", str(fig)]) == 0
        drawn[scale] = fig.read_bytes()
    assert drawn[14.5] != drawn[15.0]  # the last bin is half as wide with the authors' scale (Q19)
    mixed = [str(runs[0]), str(tmp_path / "scale15.0" / "EDQD-R" / "0" / "run.npz")]
    assert main([*args, "--runs", *mixed, "--out", str(out / "figures" / "n_occ_violin.png")]) == 2
    assert "differ in geometry" in capsys.readouterr().err


def test_config_report(tmp_path):
    cfg = {"preset": "smoke", "sim": {"n_robots": 20, "token_counts": [15, 15]}, "seeds": 2}
    out = [tmp_path / "config.yaml", tmp_path / "config.html"]
    assert main(["config-report", "--config-json", json.dumps(cfg), "--out", *map(str, out)]) == 0
    assert yaml.safe_load(out[0].read_text()) == cfg
    assert "token_counts: [15, 15]" in out[0].read_text()
    assert "<b>smoke</b>" in out[1].read_text()


def test_a_truncated_run_is_named_with_exit_status_2(experiment, tmp_path, capsys):
    _, runs, _ = experiment
    bad = tmp_path / "EDQD-R" / "9" / "run.npz"
    bad.parent.mkdir(parents=True)
    bad.write_bytes(runs[0].read_bytes()[:100])
    assert main(["optimum", "--runs", str(runs[1]), str(bad), "--out", str(tmp_path / "o.npz")]) == 2
    err = capsys.readouterr().err
    assert "edqd optimum: error:" in err
    assert "EDQD-R/9/run.npz: unreadable or truncated" in err
    assert not (tmp_path / "o.npz").exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["stats", "--out", "n_occ.tsv"], "n_occ.tsv: not a file this step writes"),
    (["stats", "--out", "n_occ.csv", "--config-json", '{"alpha": 1.5}'], "alpha: got 1.5, allowed"),
    (["stats", "--out", "n_occ.csv", "--config-json", '{"treatments": "EDQD-R"}'], "treatments: got 'EDQD-R'"),
    (["stats", "--out", "n_occ.csv", "--config-json", "{"], "--config-json: not valid JSON"),
    (["tables", "--stats", "n_occ.csv", "--out", "table9.csv"], "unknown table 'table9'"),
    (["figures", "--history", "h.csv", "--maps", "m.npz", "--runs", "r.npz", "--out", "fig.png"],
     "unknown figure 'fig'"),
    (["figures", "--history", "h.csv", "--maps", "m.npz", "--runs", "r.npz", "--out", "n_occ_violin.png",
      "--config-json", '{"dpi": 10}'], "dpi: got 10"),
])
def test_bad_arguments_name_the_field(argv, message, tmp_path, capsys):
    metrics = tmp_path / "runs.csv"
    pd.DataFrame({"treatment": ["EDQD-R"], "seed": [0], "n_occ": [1]}).to_csv(metrics, index=False)
    argv = [argv[0], "--metrics", str(metrics), *argv[1:]]
    argv = [str(tmp_path / a) if a.endswith((".csv", ".tsv", ".png", ".npz")) else a for a in argv]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_missing_metrics_file_is_named(tmp_path, capsys):
    assert main(["stats", "--metrics", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "n_occ.csv")]) == 2
    assert "nope.csv: missing (metrics)" in capsys.readouterr().err


def test_tables_need_every_stats_file(tmp_path, capsys, chain):
    _, _, m, s = chain
    assert main(["tables", "--metrics", str(m["runs.csv"]), "--stats", str(s[0]),
                 "--out", str(tmp_path / "uniqB.csv")]) == 2
    assert "--stats: missing ['localmap_precision.csv'" in capsys.readouterr().err


def test_metrics_outputs_are_deterministic(chain, experiment, tmp_path):
    _out, opt, m, _ = chain
    _, runs, histories = experiment
    again = [tmp_path / "again" / k for k in ("runs.csv", "n_occ_history.csv", "maps.npz", "localmaps.csv")]
    assert main(["metrics", "--runs", *map(str, runs), "--histories", *map(str, histories), "--optimum", str(opt),
                 "--out", *map(str, again)]) == 0
    for a, b in zip(m.values(), again, strict=True):
        assert a.read_bytes() == b.read_bytes(), b.name
    assert np.isfinite(pd.read_csv(again[0])["n_occ"]).all()
