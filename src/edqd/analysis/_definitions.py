"""The measurement definitions and run counts the paper's tables are made under, and where each set's files live.

The same stats and tables code runs on every *view*: one measurement definition (:data:`DEFINITIONS`) at one run
count N (:func:`analysis_ns`). Today's definition (``ours``) at today's run count keeps today's paths
(results/metrics/, results/stats/, results/tables/); every other view lives under a prefix (:func:`view_prefix`):

    results/{prefix}metrics/runs.csv    the per-run metrics, today's columns (METRIC_COLUMNS)
    results/{prefix}stats/*.csv         `edqd stats` on them
    results/{prefix}tables/*            `edqd tables` on them: Tables 2-5, paper_comparison, paper_z, ...

with prefix "" (ours, N = min(seeds, 30)), "authors/" (the authors' definition at that N), "n31/" and
"n31/authors/" (N = 31, where seeds >= 31). Why N = 30 and 31: the paper states 30 runs, its Kruskal-Wallis
floors say 31 (docs/metrics.md, "Reading the paper's tables"). A view at N takes the seeds 0..N-1 only, its
optimum over exactly those runs, so the N = 30 view is byte for byte what ``seeds: 30`` gives.

    DEFINITIONS, OURS, AUTHORS      the measurement definitions (docs/metrics.md, "Measurement definitions")
    analysis_ns, views, view_prefix, parse_view, VIEW_PATTERN, DEFINITIONS_PAGE   the layout, defined once
    authors_runs_table              runs.csv under the authors' definition (``edqd authors-metrics``)
    definitions_page                the paper's tables under every view side by side (``edqd definitions``)
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

OURS = "ours"
AUTHORS = "authors"
DEFINITIONS: dict[str, str] = {
    OURS: "ours: n_occ of the boundary insert's cells (end-position normaliser, Q1); LocalMap and swarm-map "
          "precision against the optimum of the final LocalMaps and mEDEA-fps' expressed maps; the swarm-map of "
          "the final LocalMaps",
    AUTHORS: "the authors' logs: n_occ of the eog cells (start-position normaliser, authors-code §16.1, Q1); the "
             "swarm-map as the run-global elite map (bestmap, §16.1); every precision against the best-in-any-run "
             "optimum of the elite maps and mEDEA-fps' expressed maps",
}
"""Measurement definition -> what it measures (docs/metrics.md, "Measurement definitions")."""

BASE_N = 30
"""The run count the paper states: today's paths hold the view of ours at min(seeds, BASE_N) runs."""
PAPER_NS = (30, 31)
"""The run counts of the tables: the 30 the paper states and the 31 its floors reveal (edqd.analysis._compare)."""

DEFINITIONS_PAGE = "definitions.html"
"""The page of every view side by side (:func:`definitions_page`), under results/tables/."""

VIEW_PATTERN = r"(n[0-9]+/)?(authors/)?"
"""A view's prefix, as a regular expression (the workflow's wildcard)."""


def analysis_ns(seeds: int) -> list[int]:
    """The run counts the tables are made at, for ``seeds`` runs per treatment: 30 and 31 where they allow.

    min(seeds, 30) first (today's paths); then 31, and ``seeds`` itself, where there are more runs.

    Raises:
        ValueError: ``seeds`` is not an integer >= 1.
    """
    if isinstance(seeds, bool) or not isinstance(seeds, int | np.integer) or seeds < 1:
        raise ValueError(f"seeds: got {seeds!r}, allowed: an integer >= 1")
    seeds = int(seeds)
    return sorted({min(seeds, BASE_N), *(n for n in PAPER_NS if n <= seeds), seeds})


def view_prefix(definition: str, n: int, seeds: int) -> str:
    """The prefix under results/ of a view: "" for ours at the base N, else ``n{N}/`` and/or ``authors/``."""
    if definition not in DEFINITIONS:
        raise ValueError(f"definition: got {definition!r}, allowed: {list(DEFINITIONS)}")
    ns = analysis_ns(seeds)
    if n not in ns:
        raise ValueError(f"n: got {n!r}, allowed for seeds = {seeds}: {ns}")
    return ("" if n == ns[0] else f"n{n}/") + ("" if definition == OURS else f"{definition}/")


@dataclass(frozen=True)
class View:
    """One measurement definition at one run count, and where its files are (``results/{prefix}``)."""

    definition: str
    n: int
    prefix: str

    @property
    def label(self) -> str:
        return f"{self.definition}, N = {self.n}"


def views(seeds: int) -> list[View]:
    """Every view of ``seeds`` runs per treatment, N first, ours before the authors'."""
    return [View(d, n, view_prefix(d, n, seeds)) for n in analysis_ns(seeds) for d in DEFINITIONS]


def parse_view(prefix: str, seeds: int) -> View:
    """The view of a prefix (the workflow's wildcard ``view``).

    Raises:
        ValueError: not a prefix of :func:`views` for ``seeds``.
    """
    for v in views(seeds):
        if v.prefix == prefix:
            return v
    raise ValueError(f"view: got {prefix!r}, allowed for seeds = {seeds}: {[v.prefix for v in views(seeds)]}")


# --------------------------------------------------------------------------------------------------------
# the authors' definition as a runs.csv
# --------------------------------------------------------------------------------------------------------


def authors_runs_table(run_dirs: Iterable[Path | str]) -> pd.DataFrame:
    """runs.csv (today's :data:`~edqd.analysis._aggregate.METRIC_COLUMNS`) under the authors' definition.

    n_occ and n_active are the final generation's eog cells and eog activity (authors.npz); the swarm-map's
    coverage, precision and QD-score are the run-global elite map's; every precision (the swarm-map's, the
    median LocalMap's, mEDEA-fps' expressed map's) is against the optimum (elite) over exactly these runs
    (:func:`~edqd.analysis._authors.elite_optimum`; with the final LocalMaps, which it covers wherever an elite
    update falls in the last generation, so that no precision exceeds 1 at any run length). generations,
    n_robots, expressed_qd_score, mean_fitness and max_fitness are no definition's: today's values (run.npz).
    Rows sorted as runs.csv's.

    Raises:
        ValueError: no runs, or two runs hold the same treatment and seed.
        RunFileError: a run's files are missing or damaged (the message names the file).
    """
    from edqd.analysis._aggregate import METRIC_COLUMNS, expressed_genomes, sort_runs
    from edqd.analysis._authors import elite_optimum, elite_swarm_map, eog_n_occ
    from edqd.analysis._metrics import median_localmap_precision, precision
    from edqd.analysis._names import is_edqd
    from edqd.authors_record import read_authors
    from edqd.maps import map_metrics
    from edqd.record import RUN_FILE, read_run

    runs, seen = [], {}
    for d in run_dirs:
        r, a = read_run(Path(d) / RUN_FILE), read_authors(d)
        key = (r.treatment, r.seed)
        if key in seen:
            raise ValueError(f"runs: {d} and {seen[key]} both hold {key[0]} seed {key[1]}")
        seen[key] = d
        runs.append((r, a))
    if not runs:
        raise ValueError("runs: no runs given")
    n_bins = runs[0][0].n_bins
    expressed = [expressed_genomes(r) for r, _ in runs]
    # the final LocalMaps too: they add nothing where each elite map's last update saw them (an update falls in
    # the last generation of 1000, 400 and 8), and keep every LocalMap precision <= 1 for any run length
    edqd_maps = [m for r, a in runs if is_edqd(r.treatment) for m in (a.elite_fitness[None], r.localmap_fitness)]
    opt = elite_optimum(edqd_maps,
                        [e for (r, _), e in zip(runs, expressed, strict=True) if not is_edqd(r.treatment)], n_bins)
    rows = []
    for (r, a), ex in zip(runs, expressed, strict=True):
        fit = r.behaviour_fitness[r.active]
        row: dict[str, object] = {
            "treatment": r.treatment, "seed": r.seed, "generations": r.generations, "n_robots": r.n_robots,
            "n_active": int(np.asarray(a.eog_active, bool).sum()),
            "n_occ": eog_n_occ(a.eog_cell, a.eog_active, n_bins),
            "localmap_precision": np.nan, "expressed_precision": np.nan, "swarm_map_coverage": np.nan,
            "swarm_map_precision": np.nan, "swarm_map_qd_score": np.nan,
            "expressed_qd_score": map_metrics(ex)["qd_score"],
            "mean_fitness": float(fit.mean()) if fit.size else np.nan,
            "max_fitness": float(fit.max()) if fit.size else np.nan,
        }
        if is_edqd(r.treatment):
            elite = elite_swarm_map(a.elite_fitness, n_bins)
            scores = map_metrics(elite)
            row["localmap_precision"] = median_localmap_precision(r.localmap_fitness, opt, n_bins=n_bins)
            row["swarm_map_coverage"] = scores["coverage"]
            row["swarm_map_precision"] = float(precision(elite, opt, n_bins))
            row["swarm_map_qd_score"] = scores["qd_score"]
        else:
            row["expressed_precision"] = float(precision(ex, opt, n_bins))
        rows.append(row)
    return sort_runs(pd.DataFrame(rows, columns=list(METRIC_COLUMNS)))


# --------------------------------------------------------------------------------------------------------
# the page: every view side by side, per paper table
# --------------------------------------------------------------------------------------------------------

_PAPER_TABLES = (("uniqB", "Table 2 (uniqB): n_occ, pairwise", "n_occ"),
                 ("numBehaviours", "Table 3 (numBehaviours): n_occ, median over runs", None),
                 ("precisionLM", "Table 4 (precisionLM): median LocalMap precision, pairwise", "localmap_precision"),
                 ("swarmP", "Table 5 (swarmP): swarm-map precision, pairwise", "swarm_map_precision"))


def _p(x: float) -> str:
    from edqd.analysis._tables import format_p

    return "NA" if x is None or (isinstance(x, float) and math.isnan(x)) else format_p(float(x))


def _dz(r: Mapping[str, object]) -> str:
    if bool(r["paper_at_floor"]) or bool(r["our_at_floor"]):
        return "floor"
    d = float(r["dz_sqrt2"])
    return "NA" if math.isnan(d) else f"{d:+.2f}"


def _match(r: Mapping[str, object]) -> bool:
    """Our direction is the paper's ("<", ">" or "=": the same side and the same significance at alpha)."""
    return str(r["our_direction"]) == str(r["paper_direction"])


def definitions_page(views_data: Sequence[tuple[str, pd.DataFrame, pd.DataFrame]], drawn_seed: int) -> str:
    """The paper's Tables 2-5 under every view side by side, each pair with the paper's p and Δz/√2 (paper_z).

    Args:
        views_data: per view, in order: its label ("ours, N = 30"), its runs.csv and its paper_z table
            (``z_comparison``, or paper_z.csv read back).
        drawn_seed: the run of Table 3's "Count".
    """
    from edqd.analysis._paper import NUM_BEHAVIOURS, PAIRWISE_TABLES
    from edqd.analysis._tables import TABLES, paper_z_summary
    from edqd.viz.pages import page

    labels = [html.escape(v[0]) for v in views_data]
    parts = ["<p>One row per pair of the paper's tables: the paper's direction and p, then under each "
             "measurement definition and run count ours, with &Delta;z/&radic;2 (the table paper_z: roughly "
             "standard normal if both studies measure the same effect; \"floor\" where a p is at its "
             "Kruskal-Wallis floor). Bold: our direction is the paper's. Definitions (docs/metrics.md, "
             "\"Measurement definitions\"):</p><ul>"
             + "".join(f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>" for k, v in DEFINITIONS.items())
             + "</ul>",
             "<p>" + "<br>".join(f"<b>{lab}</b>: {html.escape(paper_z_summary(z))}"
                                 for lab, (_, _, z) in zip(labels, views_data, strict=True)) + "</p>"]
    head_views = "".join(f"<th>{lab}</th>" for lab in labels)
    for stem, title, comparison in _PAPER_TABLES:
        parts.append(f"<h4>{html.escape(title)}</h4>")
        if comparison is None:
            body = []
            for t, (count, median) in NUM_BEHAVIOURS.items():
                cells = []
                for _, m, _ in views_data:
                    sub = m.loc[m["treatment"] == t]
                    drawn = sub.loc[sub["seed"] == drawn_seed, "n_occ"]
                    c = f"{int(drawn.iloc[0])}" if len(drawn) else "NA"
                    med = f"{float(sub['n_occ'].median()):g}" if len(sub) else "NA"
                    cells.append(f"<td class=\"num\">{c} / {med}</td>")
                body.append(f"<tr><td>{html.escape(t)}</td><td class=\"num\">{count:g} / {median:g}</td>"
                            + "".join(cells) + "</tr>")
            parts.append(f"<table><caption>Count (the run drawn, seed {drawn_seed}) / median count over the "
                         "runs.</caption><thead><tr><th>Treatment</th><th>paper</th>"
                         f"{head_views}</tr></thead><tbody>{''.join(body)}</tbody></table>")
            continue
        cells_paper = PAIRWISE_TABLES[comparison][1]
        by_view = [{(r["treatment_a"], r["treatment_b"]): r
                    for r in z.loc[z["comparison"] == comparison].to_dict("records")} for _, _, z in views_data]
        body = []
        for (a, b), pp in cells_paper.items():
            cells = []
            for rows in by_view:
                r = rows.get((a, b))
                if r is None:
                    cells.append("<td>NA</td>")
                    continue
                ours = f"{html.escape(str(r['our_direction']))} {_p(r['our_p'])}"
                ours = f"<b>{ours}</b>" if _match(r) else ours
                cells.append(f"<td>{ours}<br><span class=\"detail\">&Delta;z/&radic;2 {_dz(r)}</span></td>")
            body.append(f"<tr><td>{html.escape(a)} vs {html.escape(b)}</td>"
                        f"<td>{html.escape(pp.direction)} {_p(pp.p)}</td>" + "".join(cells) + "</tr>")
        parts.append(f"<table><caption>{html.escape(TABLES[stem])}; each view's full table: "
                     f"results/&lt;view&gt;tables/{stem}.html.</caption><thead><tr><th>Pair</th><th>paper</th>"
                     f"{head_views}</tr></thead><tbody>{''.join(body)}</tbody></table>")
    return page("The paper's tables under each measurement definition, at N = 30 and N = 31", "\n".join(parts))

