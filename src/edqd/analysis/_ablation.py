"""The fidelity ablation: the paper's conclusions under the authors' reading of the quirks and under the paper's.

The workflow's ``ablation`` target runs one preset twice (docs/fidelity.md §3): as the authors' code behaves (the
defaults) and with the quirk switches set to the paper's reading (config.yaml, ``ablation.paper_reading``), each
through the same optimum -> metrics -> stats steps as the main workflow. This module sets the two readings'
pairwise statistics side by side for every pair of the paper's Tables 2, 4 and 5 and says, per pair, whether the
paper's conclusion (its direction and significance, :mod:`edqd.analysis._paper`) holds under each reading and
whether that changes between them; it adds the median n_occ per treatment beside the paper's Table 3.
``edqd ablation-compare`` writes the result as CSV, HTML and LaTeX.

    READINGS              the two readings, in column order: "authors", "paper"
    COLUMNS               columns of comparison.csv
    ablation_comparison   the comparison table from both readings' metrics and pairwise statistics
    ablation_summary      which of the paper's conclusions hold under each reading, and which change
    write_comparison      comparison.csv, .html or .tex, by the file's suffix
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from edqd._io import atomic_write_bytes
from edqd.analysis._paper import NUM_BEHAVIOURS, PAIRWISE_TABLES, PAPER, PaperPair
from edqd.analysis._tables import TEST_NAMES, format_p, pairwise_layout, significant
from edqd.viz.pages import page

READINGS: tuple[str, ...] = ("authors", "paper")
"""The two readings of the quirks: the authors' code (the defaults) and the paper's text."""

_PER_READING = ("direction", "significant", "p", "test", "median", "runs")

COLUMNS: tuple[str, ...] = (
    "kind",
    "table",
    "treatment_a",
    "treatment_b",
    "published_direction",
    "published_significant",
    "published_p",
    "published_median",
    *(f"{r}_{f}" for r in READINGS for f in _PER_READING),
    "holds_authors",
    "holds_paper",
    "readings_differ",
    "conclusion_changes",
)
"""Columns of comparison.csv. ``kind`` is "pair" (one pair of a pairwise table; ``treatment_a`` is the row,
``treatment_b`` the column, as in the paper) or "median_n_occ" (one treatment, ``treatment_a``). ``published_*``
are the paper's numbers; ``authors_*`` and ``paper_*`` our runs under each reading: the direction ("<", ">", "="),
significance, p-value and test of the paper's chain for a pair, the median n_occ and number of runs for a
treatment. ``holds_R``: the pair's direction and significance under reading R are the paper's. ``readings_differ``:
the two readings disagree in direction or significance. ``conclusion_changes``: the paper's conclusion holds under
one reading and not under the other. Fields that do not apply to a row are empty."""

def _holds(direction: str, significant: bool, published: PaperPair) -> bool:
    return direction == published.direction and significant == published.significant


def ablation_comparison(
    metrics: Mapping[str, pd.DataFrame],
    stats: Mapping[str, Mapping[str, pd.DataFrame]],
    treatments: Sequence[str],
) -> pd.DataFrame:
    """The paper's pairwise conclusions and Table 3 medians under both readings, one row each (:data:`COLUMNS`).

    Args:
        metrics: reading -> its per-run metrics (``edqd metrics``, runs.csv); only ``treatment`` and ``n_occ``
            are read.
        stats: reading -> comparison name (n_occ, localmap_precision, swarm_map_precision) -> its pairwise
            statistics (``edqd stats``).
        treatments: the configured treatments, in table order; pairs of others are left out.

    Returns:
        The pair rows in the order of the paper's tables, then one median row per treatment. A pair that neither
        reading tested (e.g. too few values) is left out; one that only one reading tested has empty fields for
        the other and no ``holds``/``differ`` verdict there.

    Raises:
        ValueError: a reading of :data:`READINGS` is missing from ``metrics`` or ``stats``.
    """
    for what, d in (("metrics", metrics), ("stats", stats)):
        missing = [r for r in READINGS if r not in d]
        if missing:
            raise ValueError(f"{what}: missing reading(s) {missing}; need {list(READINGS)}")
    names = list(treatments)
    rows: list[dict[str, object]] = []
    for name, (label, cells) in PAIRWISE_TABLES.items():
        ours = {r: pairwise_layout(stats[r][name])[2] if len(stats[r].get(name, ())) else {} for r in READINGS}
        for (a, b), pp in cells.items():
            if a not in names or b not in names:
                continue
            got = {r: ours[r].get((a, b)) for r in READINGS}
            if all(c is None for c in got.values()):
                continue
            row: dict[str, object] = {k: None for k in COLUMNS}
            row.update(kind="pair", table=label, treatment_a=a, treatment_b=b, published_direction=pp.direction,
                       published_significant=pp.significant, published_p=pp.p)
            verdicts = {}
            for r, c in got.items():
                if c is None:
                    continue
                sig = significant(c)
                row.update({f"{r}_direction": c["direction"], f"{r}_significant": sig, f"{r}_p": float(c["p"]),
                            f"{r}_test": c["test"]})
                row[f"holds_{r}"] = _holds(c["direction"], sig, pp)
                verdicts[r] = (c["direction"], sig)
            if len(verdicts) == len(READINGS):
                row["readings_differ"] = len(set(verdicts.values())) > 1
                row["conclusion_changes"] = len({row[f"holds_{r}"] for r in READINGS}) > 1
            rows.append(row)
    for t in names:
        row = {k: None for k in COLUMNS}
        row.update(kind="median_n_occ", table="Table 3 (tab:numBehaviours)", treatment_a=t,
                   published_median=float(NUM_BEHAVIOURS[t][1]) if t in NUM_BEHAVIOURS else None)
        for r in READINGS:
            n_occ = metrics[r].loc[metrics[r]["treatment"] == t, "n_occ"]
            row[f"{r}_median"] = float(n_occ.median()) if len(n_occ) else None
            row[f"{r}_runs"] = len(n_occ)
        rows.append(row)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def _pairs(table: pd.DataFrame) -> pd.DataFrame:
    return table.loc[table["kind"] == "pair"]


def _is_true(v: object) -> bool:
    return str(v).strip().lower() == "true" if isinstance(v, str) else bool(v) and not _missing(v)


def _missing(v: object) -> bool:
    return v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v))


def _verdict(direction: object, significant: object) -> str:
    if _missing(direction):
        return "not tested"
    return f"{direction} ({'significant' if _is_true(significant) else 'n.s.'})"


def ablation_summary(table: pd.DataFrame) -> str:
    """One paragraph: how many of the paper's pairwise conclusions hold under each reading, and which change."""
    pairs = _pairs(table)
    if pairs.empty:
        return "No pair of the paper's tables is in this configuration."
    n = len(pairs)
    held = {r: int(sum(_is_true(v) for v in pairs[f"holds_{r}"])) for r in READINGS}
    text = (f"Of the paper's {n} pairwise conclusions (Tables 2, 4 and 5), {held['authors']} hold under the authors' "
            f"reading and {held['paper']} under the paper's reading.")
    changed = pairs.loc[[_is_true(v) for v in pairs["conclusion_changes"]]]
    if changed.empty:
        text += " No conclusion changes between the readings."
    else:
        items = []
        for r in changed.to_dict("records"):
            state = "holds under the authors' reading only" if _is_true(r["holds_authors"]) else \
                "holds under the paper's reading only"
            items.append(f"{r['table'].split(' (')[0]} {r['treatment_a']} vs {r['treatment_b']} ({state}: "
                         f"{_verdict(r['authors_direction'], r['authors_significant'])} vs "
                         f"{_verdict(r['paper_direction'], r['paper_significant'])}; paper "
                         f"{_verdict(r['published_direction'], r['published_significant'])})")
        text += f" {len(changed)} change between the readings: " + "; ".join(items) + "."
    differ = int(sum(_is_true(v) for v in pairs["readings_differ"]))
    text += f" The two readings differ in direction or significance in {differ} of {n} pairs."
    return text


# --------------------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------------------


def _yes_no(v: object) -> str:
    return "" if _missing(v) else ("yes" if _is_true(v) else "no")


def _fmt_median(v: object) -> str:
    return "NA" if _missing(v) else f"{float(v):g}"


def _switches(settings: Mapping[str, object]) -> list[tuple[str, object, object]]:
    """(name, the authors' value, the paper's value) of each switch of the paper's reading."""
    paper = settings.get("paper_reading") or {}
    authors = settings.get("authors_reading") or {}
    out = []
    for section, values in paper.items():
        for k, v in values.items():
            out.append((f"{section}.{k}", (authors.get(section) or {}).get(k, "default"), v))
    return out


def _context(settings: Mapping[str, object]) -> str:
    parts = []
    if "preset" in settings:
        parts.append(f"preset {settings['preset']}")
    if "seeds" in settings:
        parts.append(f"{settings['seeds']} seeds per treatment")
    if "generations" in settings:
        parts.append(f"{settings['generations']} generations")
    parts.append(f"significance level {settings.get('alpha', 0.05):g}")
    return "Both readings: " + ", ".join(parts) + " (the paper: 30 runs, 1000 generations, 5%)."


def _cell_html(direction: object, significant: object, p: object, test: object = None) -> str:
    if _missing(direction):
        return "not tested"
    ps = format_p(float(p))
    main = f"{html.escape(str(direction))} " + (f"<span class=\"sig\">{ps}</span>" if _is_true(significant) else ps)
    if not _missing(test):
        main += f"<br><span class=\"detail\">{html.escape(TEST_NAMES.get(str(test), str(test)))}</span>"
    return main


def comparison_html(table: pd.DataFrame, settings: Mapping[str, object]) -> str:
    """The comparison as a standalone HTML page (also the report's "Fidelity ablation" entry)."""
    summary = ablation_summary(table)
    parts = [f"<p><b>{html.escape(summary)}</b></p>", f"<p>{html.escape(_context(settings))} A conclusion of "
             f"{html.escape(PAPER)} holds when our direction (&lt;, &gt;, =, row against column) and significance "
             "are the paper's; p-values are unadjusted, as in the paper. Each reading's precision is relative to its "
             "own optimum. Rows in red: the conclusion holds under one reading and not under the other.</p>"]
    sw = _switches(settings)
    if sw:
        rows = "".join(f"<tr><td><tt>{html.escape(n)}</tt></td><td>{html.escape(str(a))}</td>"
                       f"<td>{html.escape(str(p))}</td></tr>" for n, a, p in sw)
        parts.append("<h4>The switches (docs/fidelity.md §2)</h4><table><thead><tr><th>switch</th>"
                     f"<th>authors' code</th><th>paper's text</th></tr></thead><tbody>{rows}</tbody></table>")
    pairs = _pairs(table)
    head = ("<tr><th>pair</th><th>paper</th><th>authors' reading</th><th>holds</th><th>paper's reading</th>"
            "<th>holds</th><th>readings differ</th></tr>")
    for label, g in pairs.groupby("table", sort=False):
        body = []
        for r in g.to_dict("records"):
            cls = " class=\"no\"" if _is_true(r["conclusion_changes"]) else ""
            body.append(
                f"<tr{cls}><th>{html.escape(r['treatment_a'])} vs {html.escape(r['treatment_b'])}</th>"
                f"<td>{_cell_html(r['published_direction'], r['published_significant'], r['published_p'])}</td>"
                f"<td>{_cell_html(r['authors_direction'], r['authors_significant'], r['authors_p'], r['authors_test'])}"
                f"</td><td>{_yes_no(r['holds_authors'])}</td>"
                f"<td>{_cell_html(r['paper_direction'], r['paper_significant'], r['paper_p'], r['paper_test'])}</td>"
                f"<td>{_yes_no(r['holds_paper'])}</td><td>{_yes_no(r['readings_differ'])}</td></tr>")
        parts.append(f"<h4>{html.escape(label)}</h4><table><thead>{head}</thead><tbody>{''.join(body)}</tbody></table>")
    med = table.loc[table["kind"] == "median_n_occ"]
    if not med.empty:
        body = "".join(
            f"<tr><th>{html.escape(r['treatment_a'])}</th><td class=\"num\">{_fmt_median(r['published_median'])}</td>"
            f"<td class=\"num\">{_fmt_median(r['authors_median'])} ({r['authors_runs']} runs)</td>"
            f"<td class=\"num\">{_fmt_median(r['paper_median'])} ({r['paper_runs']} runs)</td></tr>"
            for r in med.to_dict("records"))
        parts.append("<h4>Median n_occ at the final generation (Table 3, tab:numBehaviours)</h4><table><thead><tr>"
                     "<th>treatment</th><th>paper (30 runs)</th><th>authors' reading</th><th>paper's reading</th>"
                     f"</tr></thead><tbody>{body}</tbody></table>")
    return page("Fidelity ablation: the paper's conclusions under the authors' code and the paper's text",
                     "\n".join(parts))


def _esc(s: object) -> str:
    return (str(s).replace("\\", "\\textbackslash{}").replace("_", "\\_").replace("%", "\\%").replace("&", "\\&")
            .replace("<", "$<$").replace(">", "$>$"))


def _cell_latex(direction: object, significant: object, p: object) -> str:
    if _missing(direction):
        return "--"
    ps = format_p(float(p))
    return f"${direction}$ " + (f"\\textbf{{{ps}}}" if _is_true(significant) else ps)


def comparison_latex(table: pd.DataFrame, settings: Mapping[str, object]) -> str:
    """The comparison as two LaTeX tables: the pairs, then the median n_occ."""
    lines = ["\\begin{table}[ht]", "\\centering", "\\begin{tabular}{lllllll}", "  \\hline",
             " Table & Pair & Paper & Authors' reading & Holds & Paper's reading & Holds \\\\ ", "  \\hline"]
    for r in _pairs(table).to_dict("records"):
        mark = " $\\ast$" if _is_true(r["conclusion_changes"]) else ""
        lines.append(
            f"  {_esc(r['table'].split(' (')[0])} & {_esc(r['treatment_a'])} vs {_esc(r['treatment_b'])}{mark} & "
            f"{_cell_latex(r['published_direction'], r['published_significant'], r['published_p'])} & "
            f"{_cell_latex(r['authors_direction'], r['authors_significant'], r['authors_p'])} & "
            f"{_yes_no(r['holds_authors'])} & "
            f"{_cell_latex(r['paper_direction'], r['paper_significant'], r['paper_p'])} & "
            f"{_yes_no(r['holds_paper'])} \\\\ ")
    lines += ["   \\hline", "\\end{tabular}",
              f"\\caption{{\\label{{tab:ablation}} The paper's pairwise conclusions under the authors' code and under "
              f"the paper's text. Bold: significant; $\\ast$: the conclusion holds under one reading only. "
              f"{_esc(_context(settings))} {_esc(ablation_summary(table))}}}", "\\end{table}", ""]
    med = table.loc[table["kind"] == "median_n_occ"]
    if not med.empty:
        lines += ["\\begin{table}[ht]", "\\centering", "\\begin{tabular}{lrrr}", "  \\hline",
                  " Treatment & Paper & Authors' reading & Paper's reading \\\\ ", "  \\hline"]
        for r in med.to_dict("records"):
            lines.append(f"  {_esc(r['treatment_a'])} & {_fmt_median(r['published_median'])} & "
                         f"{_fmt_median(r['authors_median'])} & {_fmt_median(r['paper_median'])} \\\\ ")
        lines += ["   \\hline", "\\end{tabular}",
                  "\\caption{\\label{tab:ablationNumBehaviours} Median n\\_occ at the final generation under both "
                  "readings, beside the paper's Table 3 (30 runs).}", "\\end{table}", ""]
    return "\n".join(lines)


def write_comparison(path: Path | str, table: pd.DataFrame, settings: Mapping[str, object]) -> None:
    """Write comparison.csv, .html or .tex (by ``path``'s suffix), atomically.

    Raises:
        ValueError: the suffix is not .csv, .html or .tex.
    """
    p = Path(path)
    if p.suffix == ".csv":
        text = table.to_csv(index=False, float_format="%.6g")
    elif p.suffix == ".html":
        text = comparison_html(table, settings)
    elif p.suffix == ".tex":
        text = comparison_latex(table, settings)
    else:
        raise ValueError(f"--out: {p.name}: suffix {p.suffix!r} not allowed; allowed: ['.csv', '.html', '.tex']")
    atomic_write_bytes(p, text.encode())
