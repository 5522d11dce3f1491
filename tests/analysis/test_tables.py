"""The paper's tables from our statistics: layout, number format, the three formats, the paper comparison."""

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import (
    NUM_BEHAVIOURS,
    TABLES,
    UNIQ_B,
    Z_COLUMNS,
    format_p,
    num_behaviours,
    pairwise_csv,
    pairwise_html,
    pairwise_latex,
    pairwise_layout,
    pairwise_stats,
    paper_comparison,
    paper_z_summary,
    table_name,
    write_table,
)

T3 = ["EDQD-R", "EDQD-M1", "mEDEA-fps"]


def stats_rows(rows):
    """A stats table (as ``edqd stats`` writes it) from (a, b, direction, p, significant, test) tuples."""
    return pd.DataFrame([
        {"metric": "n_occ", "treatment_a": a, "treatment_b": b, "direction": d, "p": p, "significant": s,
         "test": t, "p_holm": min(1.0, 3 * p), "a12": 0.9 if d == ">" else 0.2 if d == "<" else 0.5,
         "n_a": 30, "n_b": 30, "mean_a": 1.0 if d == ">" else 0.0, "mean_b": 1.0 if d == "<" else 0.0}
        for a, b, d, p, s, t in rows])


@pytest.fixture
def stats3():
    return stats_rows([("EDQD-R", "EDQD-M1", "<", 9.2149e-06, True, "kruskal"),
                       ("EDQD-R", "mEDEA-fps", ">", 1.28e-11, True, "welch"),
                       ("EDQD-M1", "mEDEA-fps", "=", 0.14, False, "anova")])


@pytest.fixture
def metrics3():
    rows = []
    for t, values in (("EDQD-R", [86, 88, 87]), ("EDQD-M1", [94, 95, 93]), ("mEDEA-fps", [71, 69, 68])):
        rows += [{"treatment": t, "seed": s, "n_occ": v, "generations": 1000, "n_robots": 200}
                 for s, v in enumerate(values)]
    return pd.DataFrame(rows)


@pytest.mark.parametrize(("p", "text"), [(9.2149e-06, "9.21e-06"), (0.14, "1.4e-01"), (0.105, "1.05e-01"),
                                         (1.0, "1e+00"), (1.28e-11, "1.28e-11"), (float("nan"), "NA")])
def test_format_p_as_the_paper(p, text):
    assert format_p(p) == text


def test_pairwise_layout_is_the_upper_triangle(stats3):
    rows, cols, cells = pairwise_layout(stats3)
    assert rows == ["EDQD-R", "EDQD-M1"]
    assert cols == ["EDQD-M1", "mEDEA-fps"]
    assert set(cells) == {("EDQD-R", "EDQD-M1"), ("EDQD-R", "mEDEA-fps"), ("EDQD-M1", "mEDEA-fps")}


def test_pairwise_csv(stats3):
    t = pairwise_csv(stats3)
    assert t.loc["EDQD-R", "EDQD-M1"] == "< 9.21e-06 *"
    assert t.loc["EDQD-R", "mEDEA-fps"] == "> 1.28e-11 *"
    assert t.loc["EDQD-M1", "mEDEA-fps"] == "= 1.4e-01"
    assert t.loc["EDQD-M1", "EDQD-M1"] == ""  # below the diagonal


def test_pairwise_latex_bolds_significant_cells_as_the_paper(stats3):
    tex = pairwise_latex(stats3, "uniqB", 0.05)
    assert "\\begin{tabular}{lll}" in tex
    assert " & EDQD-M1 & mEDEA-fps \\\\ " in tex
    assert "EDQD-R & $<$ \\textbf{9.21e-06} & $>$ \\textbf{1.28e-11} \\\\ " in tex
    assert "EDQD-M1 &  & $=$ 1.4e-01 \\\\ " in tex
    assert "\\label{tab:uniqB}" in tex
    assert "5\\% level" in tex


def test_pairwise_html_shows_the_test_holm_and_a12(stats3):
    html = pairwise_html(stats3, "uniqB", 0.05)
    assert "&lt; <span class=\"sig\">9.21e-06</span>" in html
    assert "Kruskal-Wallis; Holm 2.76e-05; A12 0.2; n 30/30" in html
    assert "Welch" in html
    assert "ANOVA" in html
    assert "= 1.4e-01<br>" in html  # not bold


def test_significance_read_back_from_csv(stats3, tmp_path):
    stats3.to_csv(tmp_path / "s.csv", index=False)
    back = pd.read_csv(tmp_path / "s.csv")
    assert pairwise_csv(back).equals(pairwise_csv(stats3))


def test_empty_pairwise_table():
    empty = stats_rows([]).reindex(columns=["treatment_a", "treatment_b", "direction", "p", "significant"])
    assert pairwise_csv(empty).empty
    assert "No pairs" in pairwise_html(empty, "precisionLM", 0.05)


def test_num_behaviours(metrics3):
    t = num_behaviours(metrics3, T3, drawn_seed=1)
    assert list(t["Exp. name"]) == T3
    assert list(t["Count"]) == [88, 95, 69]
    assert list(t["Median Count"]) == [87, 94, 69]
    missing = num_behaviours(metrics3, T3, drawn_seed=7)
    assert missing["Count"].isna().all()


def test_paper_comparison_agrees_on_direction_and_significance(metrics3, stats3):
    pc = paper_comparison(metrics3, {"n_occ": stats3}, T3, drawn_seed=0)
    t3 = pc[pc["table"] == "Table 3 (tab:numBehaviours)"]
    assert len(t3) == 2 * 3
    first = t3.iloc[0]
    assert first["paper"] == str(NUM_BEHAVIOURS["EDQD-R"][0])
    assert first["ours"] == "86"
    pairs = pc[pc["table"] == "Table 2 (tab:uniqB)"].set_index("item")
    assert UNIQ_B[("EDQD-R", "EDQD-M1")].direction == "<"
    assert pairs.loc["EDQD-R vs EDQD-M1", "agree"] == "yes"  # <, significant in both
    assert pairs.loc["EDQD-R vs mEDEA-fps", "agree"] == "yes"  # >, significant in both
    assert pairs.loc["EDQD-M1 vs mEDEA-fps", "agree"] == "no"  # the paper: >, significant; ours: =
    assert pairs.loc["EDQD-M1 vs mEDEA-fps", "paper"] == "> (significant), p = 1.28e-11"
    assert pairs.loc["EDQD-M1 vs mEDEA-fps", "ours"] == "= (n.s.), p = 1.4e-01"


@pytest.mark.parametrize(("name", "message"), [("uniqB.xlsx", "suffix '.xlsx' not allowed"),
                                                ("tableX.csv", "unknown table 'tableX'"),
                                                ("pairwise_tests.csv", "suffix '.csv' not allowed")])
def test_table_name_errors(name, message):
    with pytest.raises(ValueError, match=message):
        table_name(name)


def test_write_table_writes_every_table_in_every_format(tmp_path, metrics3, stats3):
    stats = {"n_occ": stats3, "localmap_precision": stats3.iloc[:1], "swarm_map_precision": stats3.iloc[:0]}
    omnibus = pd.DataFrame([{"metric": "n_occ", "treatments": ", ".join(T3), "n": 9, "statistic": 7.2,
                             "p": 0.027, "significant": True}])
    metrics = metrics3.assign(localmap_precision=np.linspace(0.2, 0.4, 9), swarm_map_precision=0.5)
    for stem in TABLES:
        for suffix in ((".html",) if stem == "pairwise_tests" else (".csv", ".tex", ".html")):
            path = tmp_path / f"{stem}{suffix}"
            write_table(path, metrics, stats, omnibus, T3, 0, 0.05)
            text = path.read_text()
            assert text.strip(), path.name
            if suffix == ".html":
                assert text.startswith("<!DOCTYPE html>")
            if suffix == ".tex":
                assert text.count("\\begin{tabular}") == 1
    nb = pd.read_csv(tmp_path / "numBehaviours.csv")
    assert list(nb.columns) == ["Exp. name", "Count", "Median Count (over 3 runs)"]
    assert np.array_equal(nb["Count"], [86, 94, 71])


def test_paper_z_in_three_formats(tmp_path):
    rng = np.random.default_rng(0)
    means = {"EDQD-R": 86, "EDQD-M1": 92, "mEDEA-fps": 40}  # mEDEA-fps below every EDQD run
    metrics = pd.DataFrame([{"treatment": t, "seed": s, "n_occ": float(round(rng.normal(m, 3))),
                             "localmap_precision": rng.normal(m / 400, 0.01)}
                            for t, m in means.items() for s in range(30)])
    stats = {name: pairwise_stats(metrics, name, T3, 0.05) for name in ("n_occ", "localmap_precision")}
    for suffix in (".csv", ".tex", ".html"):
        write_table(tmp_path / f"paper_z{suffix}", metrics, stats, pd.DataFrame(), T3, 0, 0.05)
    zt = pd.read_csv(tmp_path / "paper_z.csv")
    assert list(zt.columns) == list(Z_COLUMNS)
    assert list(zt["table"]) == ["Table 2 (tab:uniqB)"] * 3 + ["Table 4 (tab:precisionLM)"]
    assert list(zt["treatment_b"]) == ["EDQD-M1", "mEDEA-fps", "mEDEA-fps", "EDQD-M1"]
    assert list(zt["paper_at_floor"]) == [False, True, True, False]  # the paper's 1.28e-11 twice
    assert zt["dz_sqrt2"].notna().tolist() == [True, False, False, True]
    tex = (tmp_path / "paper_z.tex").read_text()
    assert tex.count("\\begin{tabular}") == 1
    assert tex.count("\\multicolumn{9}") == 2
    assert "Hart, Steyven \\& Paechter" in tex
    assert tex.count(" & floor & ") == 2
    page = (tmp_path / "paper_z.html").read_text()
    assert page.count("<h4>") == 2
    assert "31 vs 31 untied, 1.335e-11" in page  # the paper's floor
    assert "Table 2 (tab:uniqB): |dz/sqrt2|" in page
    assert "on the 1 pairs not at a floor, 2 at a floor" in page


def test_paper_z_summary_reads_the_differences():
    zt = pd.DataFrame({"table": ["T2", "T2", "T2", "T5"], "dz_sqrt2": [0.3, -0.6, np.nan, 4.8]})
    assert paper_z_summary(zt) == ("T2: |dz/sqrt2| 0.3 to 0.6 on the 2 pairs not at a floor, 1 at a floor; "
                                   "T5: |dz/sqrt2| 4.8 to 4.8 on the 1 pairs not at a floor.")
    assert paper_z_summary(zt.assign(dz_sqrt2=np.nan)) == "T2: all 3 pairs at a floor; T5: all 1 pairs at a floor."
