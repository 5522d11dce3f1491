"""The paper's tables from our statistics, as CSV, LaTeX and HTML, and the comparison with the paper.

Laid out like the paper (Results section): the pairwise tables (Tables 2, 4, 5: tab:uniqB, tab:precisionLM,
tab:swarmP) are upper triangles, row treatment against column treatment, each cell "direction p-value",
bold (LaTeX, HTML) or starred (CSV) where significant at alpha. Table 3 (tab:numBehaviours) lists n_occ of
the single drawn run and the median over all runs. The workflow's ``tables`` rule writes them through
``edqd tables``; a file's name says what it holds (see :data:`TABLES`).

    TABLES                 file stem -> what it holds
    format_p               a p-value as in the paper ("9.21e-06", "1.4e-01")
    pairwise_layout        the upper-triangle layout of one pairwise table
    num_behaviours         Table 3 from the per-run metrics
    paper_comparison       the paper's published numbers beside ours
    paper_z                the paper's p-values and ours on one z scale, the floors, A12 with its interval
    write_table            one file of one table, by its name
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from edqd._io import atomic_write_bytes
from edqd.analysis._compare import PAPER_RUNS, z_comparison
from edqd.analysis._paper import NUM_BEHAVIOURS, PAIRWISE_TABLES, PAPER
from edqd.viz.pages import page

TABLES: dict[str, str] = {
    "uniqB": "n_occ, pairwise (paper Table 2, tab:uniqB)",
    "numBehaviours": "n_occ of the drawn run and median over runs (paper Table 3, tab:numBehaviours)",
    "precisionLM": "median LocalMap precision, pairwise (paper Table 4, tab:precisionLM)",
    "swarmP": "swarm-map precision, pairwise (paper Table 5, tab:swarmP)",
    "paper_comparison": "the paper's published numbers beside ours",
    "paper_z": "the paper's p-values and ours on one z scale: their difference, the test floors, A12 with its "
    "95% interval",
    "pairwise_tests": "every pairwise test in full: tests, Holm, effect sizes, omnibus Kruskal-Wallis (HTML only)",
}
"""Table file stems (each written as .csv, .tex and .html, except pairwise_tests: .html)."""

PAIRWISE_STEMS: dict[str, str] = {
    "uniqB": "n_occ",
    "precisionLM": "localmap_precision",
    "swarmP": "swarm_map_precision",
}
"""Pairwise table stem -> the comparison (edqd.analysis._aggregate.PAIRWISE) it shows."""

_CAPTIONS = {
    "uniqB": "p-value and direction of the pairwise comparison of the number of unique behaviours (n_occ) "
    "exhibited by the active swarm at the final generation.",
    "precisionLM": "p-values of the pairwise comparison of the median precision of the swarm's LocalMaps.",
    "swarmP": "p-values of the pairwise comparison of swarm-map precision.",
    "numBehaviours": "Number of unique behaviours expressed by robots in a swarm at the final generation.",
}

TEST_NAMES = {"kruskal": "Kruskal-Wallis", "welch": "Welch", "anova": "ANOVA", "none": "no test"}
"""Display name of each test of the pairwise comparisons (the stats rows' ``test``), for the tables."""


# --------------------------------------------------------------------------------------------------------
# numbers
# --------------------------------------------------------------------------------------------------------


def format_p(p: float) -> str:
    """A p-value with three significant digits in scientific notation, trailing zeros dropped (as the paper).

    >>> format_p(9.2149e-06), format_p(0.14), format_p(1.0)
    ('9.21e-06', '1.4e-01', '1e+00')
    """
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "NA"
    mantissa, exponent = f"{float(p):.2e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{exponent}"


def _fmt(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "NA"
    return f"{x:.{digits}g}"


# --------------------------------------------------------------------------------------------------------
# layouts
# --------------------------------------------------------------------------------------------------------


def _pair_order(stats: pd.DataFrame) -> list[str]:
    names: list[str] = []
    for a, b in zip(stats["treatment_a"], stats["treatment_b"], strict=True):
        for t in (a, b):
            if t not in names:
                names.append(t)
    return names


def pairwise_layout(stats: pd.DataFrame) -> tuple[list[str], list[str], dict[tuple[str, str], dict]]:
    """Rows, columns and cells of the upper-triangle table of one comparison (stats of ``edqd stats``).

    Returns:
        ``(rows, columns, cells)``: rows are the treatments but the last, columns all but the first (the
        paper's layout); ``cells[(a, b)]`` is the stats row of the pair as a dict. Empty for no pairs.
    """
    names = _pair_order(stats)
    cells = {(r["treatment_a"], r["treatment_b"]): r for r in stats.to_dict("records")}
    return names[:-1], names[1:], cells


def significant(cell: dict) -> bool:
    """The ``significant`` flag of a stats row, from a frame or read back from CSV ("True"/"False")."""
    v = cell["significant"]
    return str(v).strip().lower() == "true" if isinstance(v, str) else bool(v)


def pairwise_csv(stats: pd.DataFrame) -> pd.DataFrame:
    """The pairwise table as a frame of strings: "direction p", with " *" where significant."""
    rows, cols, cells = pairwise_layout(stats)
    out = pd.DataFrame("", index=pd.Index(rows, name=""), columns=cols)
    for (a, b), c in cells.items():
        out.loc[a, b] = f"{c['direction']} {format_p(c['p'])}" + (" *" if significant(c) else "")
    return out


def pairwise_latex(stats: pd.DataFrame, stem: str, alpha: float) -> str:
    r"""The pairwise table as the paper typesets it (``$<$ \\textbf{9.21e-06}``), in a ``table`` float."""
    rows, cols, cells = pairwise_layout(stats)
    lines = ["\\begin{table}[ht]", "\\centering", f"\\begin{{tabular}}{{l{'l' * len(cols)}}}", "  \\hline",
             " & " + " & ".join(cols) + " \\\\ ", "  \\hline"]
    for a in rows:
        entries = []
        for b in cols:
            c = cells.get((a, b))
            if c is None:
                entries.append("")
                continue
            p = format_p(c["p"])
            entries.append(f"${c['direction']}$ " + (f"\\textbf{{{p}}}" if significant(c) else p))
        lines.append(f"{a} & " + " & ".join(entries) + " \\\\ ")
    lines += ["   \\hline", "\\end{tabular}",
              f"\\caption{{\\label{{tab:{stem}}} {_CAPTIONS[stem]} Bold indicates significance at the "
              f"{_fmt(100 * alpha)}\\% level.}}", "\\end{table}", ""]
    return "\n".join(lines)


def pairwise_html(stats: pd.DataFrame, stem: str, alpha: float) -> str:
    """The pairwise table in HTML; each cell also shows the test used, the Holm-adjusted p and A12."""
    return page(TABLES[stem], pairwise_table_html(stats, _CAPTIONS[stem], alpha))


def pairwise_table_html(stats: pd.DataFrame, caption: str, alpha: float) -> str:
    """The ``<table>`` of :func:`pairwise_html` under any caption (also the battery's)."""
    rows, cols, cells = pairwise_layout(stats)
    head = "<tr><th></th>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"
    body = []
    for a in rows:
        tds = [f"<th>{html.escape(a)}</th>"]
        for b in cols:
            c = cells.get((a, b))
            if c is None:
                tds.append("<td></td>")
                continue
            p = format_p(c["p"])
            main = f"{html.escape(c['direction'])} " + (f"<span class=\"sig\">{p}</span>" if significant(c) else p)
            ci = (f" [{_fmt(c['a12_low'], 2)}, {_fmt(c['a12_high'], 2)}]" if "a12_low" in c else "")  # issue 34
            detail = (f"{TEST_NAMES.get(c['test'], c['test'])}; Holm {format_p(c['p_holm'])}; "
                      f"A12 {_fmt(c['a12'], 2)}{ci}; n {c['n_a']}/{c['n_b']}")
            tds.append(f"<td>{main}<br><span class=\"detail\">{html.escape(detail)}</span></td>")
        body.append("<tr>" + "".join(tds) + "</tr>")
    caption = (f"{caption} Direction reads row &lt;direction&gt; column; bold: significant at "
               f"{_fmt(alpha)} (unadjusted, as the paper). Below each p: the test of the paper's chain, the "
               "Holm-adjusted p over this table, and Vargha-Delaney A12 (P(row &gt; column)).")
    return (f"<table><caption>{caption}</caption><thead>{head}</thead><tbody>{''.join(body)}</tbody></table>"
            if cols else "<p>No pairs: fewer than two treatments with values.</p>")


def num_behaviours(metrics: pd.DataFrame, treatments: Sequence[str], drawn_seed: int) -> pd.DataFrame:
    """Table 3: n_occ of the drawn run (seed ``drawn_seed``) and the median over runs, per treatment."""
    rows = []
    for k, t in enumerate(treatments, start=1):
        sub = metrics.loc[metrics["treatment"] == t]
        drawn = sub.loc[sub["seed"] == drawn_seed, "n_occ"]
        rows.append({"": k, "Exp. name": t, "Count": int(drawn.iloc[0]) if len(drawn) else pd.NA,
                     "Median Count": float(sub["n_occ"].median()) if len(sub) else np.nan,
                     "runs": len(sub)})
    return pd.DataFrame(rows)


def _median_header(table: pd.DataFrame) -> str:
    n = sorted(set(table["runs"]))
    return f"Median Count (over {n[0] if len(n) == 1 else '/'.join(map(str, n))} runs)"


def _fmt_count(x: object) -> str:
    if x is pd.NA or x is None or (isinstance(x, float) and math.isnan(x)):
        return "NA"
    return f"{x:g}" if isinstance(x, float) else str(x)


def num_behaviours_csv(table: pd.DataFrame) -> pd.DataFrame:
    """Table 3 for CSV: the paper's columns without the row numbers."""
    return table.drop(columns=["", "runs"]).rename(columns={"Median Count": _median_header(table)})


def num_behaviours_latex(table: pd.DataFrame, drawn_seed: int) -> str:
    lines = ["\\begin{table}[ht]", "\\centering", "\\begin{tabular}{rlrr}", "  \\hline",
             f" & Exp. name & Count & {_median_header(table)}\\\\ ", "  \\hline"]
    for r in table.to_dict("records"):
        lines.append(f"  {r['']} & {r['Exp. name']} & {_fmt_count(r['Count'])} & {_fmt_count(r['Median Count'])} \\\\ ")
    lines += ["   \\hline", "\\end{tabular}",
              f"\\caption{{\\label{{tab:numBehaviours}} {_CAPTIONS['numBehaviours']} Count: the single run "
              f"drawn in the figures (seed {drawn_seed}).}}", "\\end{table}", ""]
    return "\n".join(lines)


def num_behaviours_html(table: pd.DataFrame, drawn_seed: int) -> str:
    head = ("<tr><th></th><th>Exp. name</th><th>Count</th>"
            f"<th>{html.escape(_median_header(table))}</th></tr>")
    body = "".join(
        f"<tr><td class=\"num\">{r['']}</td><td>{html.escape(r['Exp. name'])}</td>"
        f"<td class=\"num\">{_fmt_count(r['Count'])}</td><td class=\"num\">{_fmt_count(r['Median Count'])}</td></tr>"
        for r in table.to_dict("records"))
    caption = (f"{_CAPTIONS['numBehaviours']} Count: the single run drawn in the map figures (seed {drawn_seed}); "
               "median over all runs of each treatment.")
    return page(TABLES["numBehaviours"],
                     f"<table><caption>{caption}</caption><thead>{head}</thead><tbody>{body}</tbody></table>")


# --------------------------------------------------------------------------------------------------------
# the paper beside ours
# --------------------------------------------------------------------------------------------------------


def _verdict(direction: str, significant: bool) -> str:
    return f"{direction} ({'significant' if significant else 'n.s.'})"


def paper_comparison(
    metrics: pd.DataFrame, stats: dict[str, pd.DataFrame], treatments: Sequence[str], drawn_seed: int
) -> pd.DataFrame:
    """The paper's Table 3 numbers and the significance pattern of Tables 2, 4, 5 beside ours.

    Columns: ``table`` (the paper's table), ``item``, ``paper``, ``ours``, ``agree`` ("yes"/"no" for a
    pair: same direction and same significance; "" for counts).

    Args:
        metrics: per-run metrics (``edqd metrics``).
        stats: comparison name (n_occ, localmap_precision, swarm_map_precision) -> its pairwise stats.
        treatments: the configured treatments, in order.
        drawn_seed: the seed of the single run of Table 3's "Count".
    """
    rows = []
    nb = num_behaviours(metrics, treatments, drawn_seed).set_index("Exp. name")
    for t in treatments:
        if t not in NUM_BEHAVIOURS:
            continue
        count, median = NUM_BEHAVIOURS[t]
        rows.append({"table": "Table 3 (tab:numBehaviours)",
                     "item": f"{t}: n_occ, single run (ours: seed {drawn_seed})",
                     "paper": str(count), "ours": _fmt_count(nb.loc[t, "Count"]), "agree": ""})
        rows.append({"table": "Table 3 (tab:numBehaviours)",
                     "item": f"{t}: n_occ, median over runs (paper 30, ours {nb.loc[t, 'runs']})",
                     "paper": str(median), "ours": _fmt_count(nb.loc[t, "Median Count"]), "agree": ""})
    for name, (label, cells) in PAIRWISE_TABLES.items():
        ours = stats.get(name)
        if ours is None:
            continue
        _, _, our_cells = pairwise_layout(ours)
        for (a, b), pp in cells.items():
            c = our_cells.get((a, b))
            if c is None:
                continue
            sig = significant(c)
            same = (c["direction"] == pp.direction) and (sig == pp.significant)
            rows.append({"table": label, "item": f"{a} vs {b}",
                         "paper": f"{_verdict(pp.direction, pp.significant)}, p = {format_p(pp.p)}",
                         "ours": f"{_verdict(c['direction'], sig)}, p = {format_p(c['p'])}",
                         "agree": "yes" if same else "no"})
    return pd.DataFrame(rows, columns=["table", "item", "paper", "ours", "agree"])


def _comparison_summary(table: pd.DataFrame) -> str:
    pairs = table.loc[table["agree"] != ""]
    if pairs.empty:
        return "No pairwise comparison of the paper is in this configuration."
    parts = []
    for label, g in pairs.groupby("table", sort=False):
        parts.append(f"{label}: {int((g['agree'] == 'yes').sum())} of {len(g)} pairs agree")
    return "Significance pattern (direction and significance): " + "; ".join(parts) + "."


def paper_comparison_latex(table: pd.DataFrame) -> str:
    def esc(s: str) -> str:
        return (str(s).replace("\\", "\\textbackslash{}").replace("_", "\\_").replace("%", "\\%")
                .replace("&", "\\&").replace("<", "$<$").replace(">", "$>$"))

    lines = ["\\begin{table}[ht]", "\\centering", "\\begin{tabular}{lllll}", "  \\hline",
             " Table & Item & Paper & Ours & Agree \\\\ ", "  \\hline"]
    for r in table.to_dict("records"):
        lines.append("  " + " & ".join(esc(r[k]) for k in ("table", "item", "paper", "ours", "agree")) + " \\\\ ")
    lines += ["   \\hline", "\\end{tabular}",
              f"\\caption{{\\label{{tab:paperComparison}} {esc(PAPER)} beside this reproduction. "
              f"{esc(_comparison_summary(table))}}}", "\\end{table}", ""]
    return "\n".join(lines)


def paper_comparison_html(table: pd.DataFrame, context: str = "") -> str:
    head = "<tr><th>Paper's table</th><th>Item</th><th>Paper</th><th>Ours</th><th>Agree</th></tr>"
    body = []
    for r in table.to_dict("records"):
        cls = {"yes": "", "no": " class=\"no\""}.get(r["agree"], "")
        body.append(f"<tr><td>{html.escape(r['table'])}</td><td>{html.escape(r['item'])}</td>"
                    f"<td>{html.escape(r['paper'])}</td><td>{html.escape(r['ours'])}</td>"
                    f"<td{cls}>{html.escape(r['agree'])}</td></tr>")
    caption = (f"{html.escape(PAPER)}: the published numbers of Table 3 and the significance pattern of "
               f"Tables 2, 4 and 5, beside ours. {html.escape(context)} "
               "A pair agrees when the direction (&lt;, &gt;, =) and the significance are the same; the p-values "
               "themselves depend on the number of runs. " + html.escape(_comparison_summary(table)))
    return page(TABLES["paper_comparison"],
                     f"<p>{html.escape(_comparison_summary(table))}</p>"
                     f"<table><caption>{caption}</caption><thead>{head}</thead><tbody>{''.join(body)}</tbody></table>")


def _z(x: float) -> str:
    return "NA" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:+.2f}"


def _a12_ci(r: dict) -> str:
    if math.isnan(float(r["a12_low"])):
        return f"{r['a12']:.2f}"
    return f"{r['a12']:.2f} [{r['a12_low']:.2f}, {r['a12_high']:.2f}]"


def _floor_mark(r: dict) -> str:
    """Which p sits at its test's floor: "paper", "ours", "both" or ""."""
    return {(True, True): "both", (True, False): "paper", (False, True): "ours"}.get(
        (bool(r["paper_at_floor"]), bool(r["our_at_floor"])), "")


def paper_z_summary(table: pd.DataFrame, dz: str = "|dz/sqrt2|") -> str:
    """Per paper table: the range of |dz/sqrt2| over the pairs not at a floor, and how many are at one."""
    if table.empty:
        return "No pairwise comparison of the paper is in this configuration."
    parts = []
    for label, g in table.groupby("table", sort=False):
        free = g["dz_sqrt2"].dropna().abs()
        at = len(g) - len(free)
        if len(free):
            part = f"{label}: {dz} {free.min():.1f} to {free.max():.1f} on the {len(free)} pairs not at a floor"
            parts.append(part + (f", {at} at a floor" if at else ""))
        else:
            parts.append(f"{label}: all {at} pairs at a floor")
    return "; ".join(parts) + "."


_DZ_TEX = "$|\\Delta z/\\sqrt{2}|$"
_AMP_TEX = "\\&"


def paper_z_latex(table: pd.DataFrame) -> str:
    r"""The z comparison in a ``table`` float: one block of rows per paper table, ``$\Delta z/\sqrt{2}$``."""
    lines = ["\\begin{table}[ht]", "\\centering", "\\begin{tabular}{llllrrrrl}", "  \\hline",
             " Pair & Paper & Ours & Test & $z_{paper}$ & $z_{ours}$ & $\\Delta z/\\sqrt{2}$ & $p$ & A12 [95\\% CI] "
             "\\\\ ", "  \\hline"]
    for label, g in table.groupby("table", sort=False):
        lines.append(f"  \\multicolumn{{9}}{{l}}{{{label}}} \\\\ ")
        for r in g.to_dict("records"):
            fl = _floor_mark(r)
            paper = f"${r['paper_direction']}$ {format_p(r['paper_p'])}" + ("$^f$" if r["paper_at_floor"] else "")
            ours = f"${r['our_direction']}$ {format_p(r['our_p'])}" + ("$^f$" if r["our_at_floor"] else "")
            dz = "floor" if fl else _z(r["dz_sqrt2"])
            lines.append(f"  {r['treatment_a']} vs {r['treatment_b']} & {paper} & {ours} & "
                         f"{TEST_NAMES.get(r['our_test'], r['our_test'])} & {_z(r['paper_z'])} & {_z(r['our_z'])} & "
                         f"{dz} & {format_p(r['p_dz'])} & {_a12_ci(r)} \\\\ ")
    lines += ["   \\hline", "\\end{tabular}",
              f"\\caption{{\\label{{tab:paperZ}} {PAPER.replace('&', _AMP_TEX)} beside this reproduction on one "
              "scale: $z = "
              "\\Phi^{-1}(1 - p/2)$, signed by the direction; $\\Delta z/\\sqrt{2} = (z_{ours} - z_{paper})/\\sqrt{2}$ "
              "is roughly standard normal if both measure the same effect. $^f$: at the Kruskal-Wallis floor "
              f"(the paper: {PAPER_RUNS} vs {PAPER_RUNS} untied; ours: our samples' ties), where $z$ is a lower "
              "bound and no difference is given. A12: Vargha-Delaney, BCa bootstrap 95\\% interval. "
              f"{paper_z_summary(table, _DZ_TEX)}}}",
              "\\end{table}", ""]
    return "\n".join(lines)


def paper_z_html(table: pd.DataFrame) -> str:
    """The z comparison in HTML: one table per paper table, the floors and the A12 interval explained."""
    if table.empty:
        return page(TABLES["paper_z"], f"<p>{html.escape(paper_z_summary(table))}</p>")
    floor = f"{float(table['paper_floor'].iloc[0]):.4g}"
    head = ("<tr><th>Pair</th><th>Paper</th><th>Ours</th><th>Our test</th><th>z paper</th><th>z ours</th>"
            "<th>&Delta;z/&radic;2</th><th>p (&Delta;z)</th><th>at floor</th><th>A12 [95% CI]</th><th>n</th></tr>")
    parts = [
        f"<p>{html.escape(paper_z_summary(table))}</p>",
        "<p>Each two-sided p becomes z = &Phi;<sup>-1</sup>(1 - p/2), signed by the direction (&lt; negative). "
        "The paper gives no side for a pair it finds not significant (=): such a pair (*) takes ours, which makes "
        "the difference the smallest it can be. If both studies measure the same effect with the same number "
        "of runs, &Delta;z/&radic;2 = (z ours - z paper)/&radic;2 is roughly standard normal, and its two-sided "
        "p says whether they differ by more than chance (a negative value on a &lt; pair: ours is the more "
        "significant). A p at its test's floor (the smallest Kruskal-Wallis p "
        "of n vs n: every value of one sample below every value of the other) gives only a lower bound on z, "
        f"so no difference is given. The paper's floor: {PAPER_RUNS} vs {PAPER_RUNS} untied, {floor} (ties only "
        "lower it); ours: the floor given our samples' own ties, after Kruskal-Wallis only (Welch and ANOVA "
        "have no floor). A12: Vargha-Delaney P(row &gt; column) + P(equal)/2 of our runs, with a BCa bootstrap "
        "95% interval (each treatment's runs resampled on their own, 9999 resamples, a seeded stream per "
        "pair); where the runs are completely separated every resample gives the same A12, and the interval "
        "is that point. Ours: the workflow's definitions of n_occ, LocalMap and swarm-map precision "
        "(docs/metrics.md).</p>",
    ]
    for label, g in table.groupby("table", sort=False):
        body = []
        for r in g.to_dict("records"):
            star = "" if r["paper_sign"] == "given" else "*"
            body.append(
                f"<tr><td>{html.escape(r['treatment_a'])} vs {html.escape(r['treatment_b'])}</td>"
                f"<td>{html.escape(r['paper_direction'])} {format_p(r['paper_p'])}</td>"
                f"<td>{html.escape(r['our_direction'])} {format_p(r['our_p'])}</td>"
                f"<td>{TEST_NAMES.get(r['our_test'], r['our_test'])}</td>"
                f"<td class=\"num\">{_z(r['paper_z'])}{star}</td><td class=\"num\">{_z(r['our_z'])}</td>"
                f"<td class=\"num\">{_z(r['dz_sqrt2'])}</td><td class=\"num\">{format_p(r['p_dz'])}</td>"
                f"<td>{_floor_mark(r)}</td><td class=\"num\">{_a12_ci(r)}</td>"
                f"<td class=\"num\">{r['n_a']}/{r['n_b']}</td></tr>")
        parts.append(f"<h4>{html.escape(label)}</h4>"
                     f"<table><thead>{head}</thead><tbody>{''.join(body)}</tbody></table>")
    return page(TABLES["paper_z"], "\n".join(parts))


def pairwise_tests_html(stats: dict[str, pd.DataFrame], omnibus: pd.DataFrame, alpha: float) -> str:
    """Every pairwise test in full, one section per comparison, then the omnibus Kruskal-Wallis."""
    cols = [("treatment_a", "a"), ("treatment_b", "b"), ("n_a", "n a"), ("n_b", "n b"), ("median_a", "median a"),
            ("median_b", "median b"), ("mean_a", "mean a"), ("mean_b", "mean b"), ("p_shapiro_a", "Shapiro p a"),
            ("p_shapiro_b", "Shapiro p b"), ("p_levene", "Levene p"), ("test", "test"), ("statistic", "statistic"),
            ("p", "p"), ("direction", "dir."), ("significant", "sig."), ("p_kruskal", "KW p"),
            ("p_holm", "Holm p"), ("significant_holm", "sig. (Holm)"), ("a12", "A12"),
            ("cliffs_delta", "Cliff's d"), ("hedges_g", "Hedges g"), ("note", "note")]
    pcols = {"p_shapiro_a", "p_shapiro_b", "p_levene", "p", "p_kruskal", "p_holm"}
    parts = [f"<p>Significance level {_fmt(alpha)}. The chain (paper §4): Shapiro-Wilk on both samples; if either "
             "is not normal, Kruskal-Wallis; otherwise Levene, then Welch (unequal variances) or one-way ANOVA. "
             "KW p: Kruskal-Wallis whatever the chain chose. Holm: over the pairs of one table. "
             "Definitions and degenerate cases: docs/metrics.md.</p>"]
    for name, df in stats.items():
        label = PAIRWISE_TABLES[name][0] if name in PAIRWISE_TABLES else name
        parts.append(f"<h4>{html.escape(name)} (paper {html.escape(label)})</h4>")
        if df.empty:
            parts.append("<p>No pairs.</p>")
            continue
        head = "".join(f"<th>{html.escape(h)}</th>" for _, h in cols)
        body = []
        for r in df.to_dict("records"):
            tds = []
            for k, _ in cols:
                v = r.get(k)
                if k in pcols:
                    tds.append(f"<td class=\"num\">{format_p(v)}</td>")
                elif isinstance(v, float):
                    tds.append(f"<td class=\"num\">{_fmt(v, 4)}</td>")
                else:
                    tds.append(f"<td>{html.escape('' if v is None or v is pd.NA else str(v))}</td>")
            body.append("<tr>" + "".join(tds) + "</tr>")
        parts.append(f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")
    parts.append("<h4>Kruskal-Wallis over all treatments of each comparison</h4>")
    if omnibus.empty:
        parts.append("<p>None.</p>")
    else:
        rows = "".join(
            f"<tr><td>{html.escape(r['metric'])}</td><td>{html.escape(r['treatments'])}</td>"
            f"<td class=\"num\">{r['n']}</td><td class=\"num\">{_fmt(r['statistic'], 4)}</td>"
            f"<td class=\"num\">{format_p(r['p'])}</td><td>{r['significant']}</td></tr>"
            for r in omnibus.to_dict("records"))
        parts.append("<table><thead><tr><th>metric</th><th>treatments</th><th>n</th><th>H</th><th>p</th>"
                     f"<th>sig.</th></tr></thead><tbody>{rows}</tbody></table>")
    return page(TABLES["pairwise_tests"], "\n".join(parts))


# --------------------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------------------


def table_name(path: Path | str) -> tuple[str, str]:
    """``(stem, suffix)`` of a table file, checked against :data:`TABLES`.

    Raises:
        ValueError: the stem is not a table of :data:`TABLES` or the suffix is not .csv, .tex or .html.
    """
    p = Path(path)
    stem, suffix = p.stem, p.suffix.lower()
    if stem not in TABLES:
        raise ValueError(f"--out: {p.name}: unknown table {stem!r}; allowed: {sorted(TABLES)}")
    allowed = (".html",) if stem == "pairwise_tests" else (".csv", ".tex", ".html")
    if suffix not in allowed:
        raise ValueError(f"--out: {p.name}: suffix {suffix!r} not allowed for {stem}; allowed: {list(allowed)}")
    return stem, suffix


def write_table(
    path: Path | str,
    metrics: pd.DataFrame,
    stats: dict[str, pd.DataFrame],
    omnibus: pd.DataFrame,
    treatments: Sequence[str],
    drawn_seed: int,
    alpha: float,
) -> None:
    """Write the table that ``path``'s name asks for (see :func:`table_name`), atomically."""
    stem, suffix = table_name(path)
    if stem in PAIRWISE_STEMS:
        st = stats[PAIRWISE_STEMS[stem]]
        if suffix == ".csv":
            text = pairwise_csv(st).to_csv()
        elif suffix == ".tex":
            text = pairwise_latex(st, stem, alpha)
        else:
            text = pairwise_html(st, stem, alpha)
    elif stem == "numBehaviours":
        nb = num_behaviours(metrics, treatments, drawn_seed)
        if suffix == ".csv":
            text = num_behaviours_csv(nb).to_csv(index=False)
        elif suffix == ".tex":
            text = num_behaviours_latex(nb, drawn_seed)
        else:
            text = num_behaviours_html(nb, drawn_seed)
    elif stem == "paper_z":
        zt = z_comparison(metrics, stats, treatments)
        if suffix == ".csv":
            text = zt.to_csv(index=False, float_format="%.6g")
        elif suffix == ".tex":
            text = paper_z_latex(zt)
        else:
            text = paper_z_html(zt)
    elif stem == "paper_comparison":
        pc = paper_comparison(metrics, stats, treatments, drawn_seed)
        if suffix == ".csv":
            text = pc.to_csv(index=False)
        elif suffix == ".tex":
            text = paper_comparison_latex(pc)
        else:
            runs = metrics.groupby("treatment").size()
            gens = sorted(set(metrics["generations"]))
            robots = sorted(set(metrics["n_robots"]))
            context = (f"Ours: {runs.min()}-{runs.max()} runs per treatment" if runs.min() != runs.max()
                       else f"Ours: {runs.min()} runs per treatment")
            context += (f", {'/'.join(map(str, gens))} generations, {'/'.join(map(str, robots))} robots "
                        "(the paper: 30 runs, 1000 generations, 200 robots).")
            text = paper_comparison_html(pc, context)
    else:
        text = pairwise_tests_html(stats, omnibus, alpha)
    atomic_write_bytes(path, text.encode())
