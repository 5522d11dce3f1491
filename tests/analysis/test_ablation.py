"""The fidelity ablation's comparison (edqd.analysis.ablation_comparison, ablation_summary, write_comparison and
`edqd ablation-compare`) on hand-made statistics. The ablation target in the workflow: tests/workflow/test_ablation.py.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest

from edqd.analysis import ABLATION_COLUMNS, ablation_comparison, ablation_summary, write_comparison
from edqd.cli import main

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
