"""The authors' arm beside ours: the authors' own code through our analysis (issue 33 item 3; docs/authors-arm.md).

Both arms are measured under the authors' definition, the only one the authors' logs allow (n_occ of the eog
cells, the run-global elite map as the swarm-map, each arm's optimum over exactly its own runs), at the same run
count N (our seeds 0..N-1 beside the authors' N runs), so that a difference is the code's and not the
measurement's or N's:

    arm_runs        per treatment and measurement: each arm's median and quartiles; ours against the authors' code
                    (A12 with a BCa 95 % interval, Mann-Whitney p, Holm over exactly the table's rows): does our
                    simulator give the authors' code's distributions?
    arm_pairs       per pair of the paper's Tables 2 and 5: A12 on one scale for the paper (implied by its p at
                    31 vs 31), ours and the authors' code (each with the paper's test chain's direction and p), and
                    ours minus the authors' code's A12 with a BCa 95 % interval: is an effect ours alone?
    implied_a12     A12 as a two-sided p of two samples of n_a and n_b implies it (normal approximation)
    arm_page        both tables as one HTML page
    ARM_MEASURES, ARM_RUNS_COLUMNS, ARM_PAIRS_COLUMNS
"""

from __future__ import annotations

import html
import math

import numpy as np
import pandas as pd
from scipy import stats

from edqd.analysis._compare import PAPER_RUNS, a12_difference_interval, a12_interval, bootstrap_stream, z_of_p

ARM_MEASURES: dict[str, str] = {
    "n_occ_eog": "n_occ (eog cells, start-position normaliser)",
    "n_occ_end": "n_occ (end-position normaliser: runs.csv's; the authors' from log.pipe)",
    "swarm_map_precision_elite": "swarm-map precision (elite map, each arm's own optimum)",
    "expressed_precision_elite": "mEDEA-fps' expressed-map precision (each arm's own optimum)",
    "swarm_map_coverage_elite": "elite map coverage (the fraction of its cells filled)",
    "swarm_map_qd_score_elite": "elite map QD-score (sum of its fitness)",
}
"""Column of ``AUTHORS_METRIC_COLUMNS`` -> what it measures (a treatment without values, e.g. mEDEA-fps for the
elite map, has no row). Coverage and QD-score are absolute; a precision is relative to its arm's optimum, which
the arm's own best runs set."""

PAIRED_TABLES: tuple[tuple[str, str], ...] = (("n_occ", "n_occ_eog"), ("n_occ", "n_occ_end"),
                                              ("swarm_map_precision", "swarm_map_precision_elite"))
"""The paper's pairwise tables the authors' logs can fill, each with a measurement: Table 2 under both
normalisers, Table 5 from the elite map. Table 4 (LocalMap precision) cannot be: the authors log no LocalMap
contents."""

ARM_RUNS_COLUMNS = ("measure", "treatment", "paper_median", "n_ours", "median_ours", "q1_ours", "q3_ours",
                    "n_authors", "median_authors", "q1_authors", "q3_authors", "a12", "a12_low", "a12_high", "p",
                    "p_holm", "significant_holm")
ARM_PAIRS_COLUMNS = ("table", "comparison", "measure", "treatment_a", "treatment_b", "paper_direction", "paper_p",
                     "paper_a12", "paper_a12_distance", "ours_direction", "ours_p", "ours_a12", "ours_a12_low",
                     "ours_a12_high", "authors_direction", "authors_p", "authors_a12", "authors_a12_low",
                     "authors_a12_high", "a12_difference", "difference_low", "difference_high", "n")


def implied_a12(p: float, n_a: int, n_b: int, direction: str) -> tuple[float, float]:
    """A12 of "a <direction> b" as a two-sided rank-test p implies it: (A12, |A12 - 1/2|).

    Mann-Whitney's U (and a two-sample Kruskal-Wallis, H = z^2) has, untied, mean n_a n_b / 2 and variance
    n_a n_b (n_a + n_b + 1) / 12, so |z| = |A12 - 1/2| / sqrt((n_a + n_b + 1) / (12 n_a n_b)); clipped to [0, 1].
    For "=" the side is unknown: A12 is NaN and only the distance is given. An approximation (no ties, no exact
    distribution), for putting the paper on the scale of our effect sizes, not a value of the paper's.
    """
    dist = min(0.5, z_of_p(p) * math.sqrt((n_a + n_b + 1) / (12 * n_a * n_b)))
    side = {"<": -1.0, ">": 1.0}.get(direction)
    return (math.nan if side is None else 0.5 + side * dist), dist


def _groups(df: pd.DataFrame, column: str) -> dict[str, np.ndarray]:
    sub = df.loc[df[column].notna(), ["treatment", column]]
    return {str(t): g.to_numpy(np.float64) for t, g in sub.groupby("treatment")[column]}


def _q(x: np.ndarray, q: float) -> float:
    return float(np.quantile(x, q)) if x.size else math.nan


def _mann_whitney(x: np.ndarray, y: np.ndarray) -> float:
    both = np.concatenate([x, y])
    if np.all(both == both[0]):
        return 1.0
    return float(stats.mannwhitneyu(x, y, alternative="two-sided", method="auto").pvalue)


def _check_arms(ours: pd.DataFrame, authors: pd.DataFrame) -> list[str]:
    for name, df in (("ours", ours), ("authors", authors)):
        missing = [c for c in ("treatment", "seed", *ARM_MEASURES) if c not in df.columns]
        if missing:
            raise ValueError(f"{name}: the table lacks the column(s) {missing}")
    t_ours, t_auth = list(pd.unique(ours["treatment"])), list(pd.unique(authors["treatment"]))
    if sorted(t_ours) != sorted(t_auth):
        raise ValueError(f"the arms hold different treatments: ours {t_ours}, the authors' {t_auth}")
    for t in t_ours:
        n_o, n_a = int((ours["treatment"] == t).sum()), int((authors["treatment"] == t).sum())
        if n_o != n_a:
            raise ValueError(f"{t}: {n_o} runs of ours against {n_a} of the authors' code; compare at the same N")
    return t_ours


def arm_runs(ours: pd.DataFrame, authors: pd.DataFrame, alpha: float = 0.05) -> pd.DataFrame:
    """Per measurement and treatment: both arms' median and quartiles, and ours against the authors' code.

    Args:
        ours: our runs under the authors' definition (``authors_run_metrics`` on seeds 0..N-1).
        authors: the authors' code's runs (``authors_code_runs.csv``), the same treatments and N.
        alpha: the family-wise level of Holm's correction over every row.

    Raises:
        ValueError: a column is missing, or the arms differ in treatments or runs per treatment.
    """
    from statsmodels.stats.multitest import multipletests

    from edqd.analysis._paper import NUM_BEHAVIOURS

    treatments = _check_arms(ours, authors)
    rows = []
    for measure in ARM_MEASURES:
        g_o, g_a = _groups(ours, measure), _groups(authors, measure)
        for t in treatments:
            x, y = g_o.get(t, np.empty(0)), g_a.get(t, np.empty(0))
            if x.size == 0 and y.size == 0:
                continue
            a12, lo, hi = (a12_interval(x, y, bootstrap_stream(f"arm:{measure}", t, "authors"))
                           if x.size >= 2 and y.size >= 2 else (math.nan,) * 3)
            rows.append({
                "measure": measure, "treatment": t,
                "paper_median": float(NUM_BEHAVIOURS[t][1]) if measure == "n_occ_eog" and t in NUM_BEHAVIOURS
                else math.nan,
                "n_ours": int(x.size), "median_ours": _q(x, 0.5), "q1_ours": _q(x, 0.25), "q3_ours": _q(x, 0.75),
                "n_authors": int(y.size), "median_authors": _q(y, 0.5), "q1_authors": _q(y, 0.25),
                "q3_authors": _q(y, 0.75), "a12": a12, "a12_low": lo, "a12_high": hi,
                "p": _mann_whitney(x, y) if x.size and y.size else math.nan})
    table = pd.DataFrame(rows, columns=list(ARM_RUNS_COLUMNS))
    ok = table["p"].notna().to_numpy()
    table["p_holm"] = math.nan
    table["significant_holm"] = False
    if ok.any():
        reject, p_holm, _, _ = multipletests(table.loc[ok, "p"].to_numpy(np.float64), alpha=alpha, method="holm")
        table.loc[ok, "p_holm"] = p_holm
        table.loc[ok, "significant_holm"] = reject
    table["significant_holm"] = table["significant_holm"].astype(bool)
    return table


def arm_pairs(ours: pd.DataFrame, authors: pd.DataFrame, alpha: float = 0.05) -> pd.DataFrame:
    """Per pair of the paper's Tables 2 and 5: the paper's, our and the authors' code's A12, and ours minus theirs.

    Each arm's direction and p are the paper's test chain's (``compare_pair``) on that arm's runs; the paper's
    A12 is :func:`implied_a12` of its p at :data:`PAPER_RUNS` vs :data:`PAPER_RUNS`; the difference's interval
    resamples the four samples (two per arm) independently.

    Raises:
        ValueError: as :func:`arm_runs`.
    """
    from edqd.analysis._paper import PAIRWISE_TABLES
    from edqd.analysis._stats import compare_pair

    treatments = _check_arms(ours, authors)
    rows = []
    for comparison, measure in PAIRED_TABLES:
        label, cells = PAIRWISE_TABLES[comparison]
        g_o, g_a = _groups(ours, measure), _groups(authors, measure)
        for (a, b), pp in cells.items():
            if a not in treatments or b not in treatments or not all(
                    t in g and g[t].size >= 2 for g in (g_o, g_a) for t in (a, b)):
                continue
            c_o, c_a = compare_pair(g_o[a], g_o[b], alpha), compare_pair(g_a[a], g_a[b], alpha)
            po, lo_o, hi_o = a12_interval(g_o[a], g_o[b], bootstrap_stream(f"arm:ours:{measure}", a, b))
            pa, lo_a, hi_a = a12_interval(g_a[a], g_a[b], bootstrap_stream(f"arm:authors:{measure}", a, b))
            d, d_lo, d_hi = a12_difference_interval(g_o[a], g_o[b], g_a[a], g_a[b],
                                                 bootstrap_stream(f"arm:difference:{measure}", a, b))
            paper_a12, paper_dist = implied_a12(pp.p, PAPER_RUNS, PAPER_RUNS, pp.direction)
            rows.append({
                "table": label, "comparison": comparison, "measure": measure, "treatment_a": a, "treatment_b": b,
                "paper_direction": pp.direction, "paper_p": pp.p, "paper_a12": paper_a12,
                "paper_a12_distance": paper_dist,
                "ours_direction": c_o.direction, "ours_p": c_o.p, "ours_a12": po, "ours_a12_low": lo_o,
                "ours_a12_high": hi_o,
                "authors_direction": c_a.direction, "authors_p": c_a.p, "authors_a12": pa,
                "authors_a12_low": lo_a, "authors_a12_high": hi_a,
                "a12_difference": d, "difference_low": d_lo, "difference_high": d_hi,
                "n": int(g_a[a].size)})
    return pd.DataFrame(rows, columns=list(ARM_PAIRS_COLUMNS))


def _f(x: float, spec: str = ".2f") -> str:
    return "NA" if x is None or (isinstance(x, float) and math.isnan(x)) else format(float(x), spec)


def _ci(point: float, lo: float, hi: float) -> str:
    return f"{_f(point)} [{_f(lo)}, {_f(hi)}]"


def arm_page(runs: pd.DataFrame, pairs: pd.DataFrame, commit: str = "") -> str:
    """Both tables as one HTML page (results/authors_code/tables/comparison.html)."""
    from edqd.analysis._tables import format_p
    from edqd.viz.pages import page

    n = int(runs["n_authors"].max()) if len(runs) else 0
    parts = [f"<p>The authors' own code (asteyven/EDQD-GECCO2018{', ' + html.escape(commit) if commit else ''}), "
             f"{n} runs per treatment, only gRandomSeed changed, beside our seeds 0..{n - 1}; both measured under "
             "the authors' definition (n_occ of the eog cells, the run-global elite map, each arm's optimum over "
             "its own runs). A12 is ours against the authors' code (above 0.5: ours higher) with a BCa 95 % "
             "interval (a point interval: the samples are completely separated, where the bootstrap cannot show the "
             "uncertainty); p is Mann-Whitney's, Holm's correction over every row of the table.</p>"]
    body = []
    for r in runs.to_dict("records"):
        sig = "<b>yes</b>" if r["significant_holm"] else "no"
        body.append(
            f"<tr><td>{html.escape(ARM_MEASURES[r['measure']])}</td><td>{html.escape(r['treatment'])}</td>"
            f"<td class=\"num\">{_f(r['paper_median'], 'g')}</td>"
            f"<td class=\"num\">{_f(r['median_ours'], '.4g')} [{_f(r['q1_ours'], '.4g')}, "
            f"{_f(r['q3_ours'], '.4g')}]</td>"
            f"<td class=\"num\">{_f(r['median_authors'], '.4g')} [{_f(r['q1_authors'], '.4g')}, "
            f"{_f(r['q3_authors'], '.4g')}]</td>"
            f"<td class=\"num\">{_ci(r['a12'], r['a12_low'], r['a12_high'])}</td>"
            f"<td class=\"num\">{format_p(r['p'])}</td><td class=\"num\">{format_p(r['p_holm'])}</td>"
            f"<td>{sig}</td></tr>")
    parts.append("<h4>Our simulator against the authors' code, per treatment</h4><table><caption>Median "
                 "[quartiles]; the paper's column is Table 3's median (n_occ only).</caption><thead><tr>"
                 "<th>Measure</th><th>Treatment</th><th>paper</th><th>ours</th><th>authors' code</th>"
                 "<th>A12 [95 %]</th><th>p</th><th>Holm p</th><th>differ</th></tr></thead><tbody>"
                 + "".join(body) + "</tbody></table>")
    body = []
    for r in pairs.to_dict("records"):
        paper = (f"{html.escape(r['paper_direction'])} {format_p(r['paper_p'])}<br><span class=\"detail\">A12 "
                 + (_f(r["paper_a12"]) if not math.isnan(r["paper_a12"]) else
                    f"0.5 &plusmn; {_f(r['paper_a12_distance'])}") + "</span>")
        cells = [f"{html.escape(str(r[f'{k}_direction']))} {format_p(r[f'{k}_p'])}<br><span class=\"detail\">A12 "
                 f"{_ci(r[f'{k}_a12'], r[f'{k}_a12_low'], r[f'{k}_a12_high'])}</span>" for k in ("ours", "authors")]
        body.append(f"<tr><td>{html.escape(r['table'])}<br><span class=\"detail\">"
                    f"{html.escape(ARM_MEASURES[r['measure']])}</span></td><td>{html.escape(r['treatment_a'])} vs "
                    f"{html.escape(r['treatment_b'])}</td><td>{paper}</td><td>{cells[0]}</td><td>{cells[1]}</td>"
                    f"<td class=\"num\">{_ci(r['a12_difference'], r['difference_low'], r['difference_high'])}"
                    "</td></tr>")
    parts.append("<h4>The paper's pairs on one scale</h4><table><caption>Direction and p of the paper's test "
                 f"chain; A12 of \"a vs b\". The paper's A12 is implied by its p at {PAPER_RUNS} vs {PAPER_RUNS} "
                 "runs (normal approximation, no ties; \"0.5 &plusmn; d\" where it gives no side). Last column: "
                 "our A12 minus the authors' code's, BCa 95 % interval.</caption><thead><tr><th>Table</th>"
                 "<th>Pair</th><th>paper</th><th>ours</th><th>authors' code</th><th>A12 ours &minus; authors'</th>"
                 "</tr></thead><tbody>" + "".join(body) + "</tbody></table>")
    return page("The authors' code through our analysis", "\n".join(parts))


__all__ = ["ARM_MEASURES", "ARM_PAIRS_COLUMNS", "ARM_RUNS_COLUMNS", "PAIRED_TABLES", "arm_page", "arm_pairs",
           "arm_runs", "implied_a12"]
