"""Analysis of finished runs: the paper's metrics and its statistical test chain (Hart et al., GECCO 2018).

Metrics (paper §5; definitions and interpretations in docs/metrics.md):
    expressed_map               map of the behaviours expressed by the active robots (Figs. 4, 6)
    optimum                     best fitness per cell over every map of every run (§5.2)
    precision                   mean over filled cells of fitness / optimum (Figs. 7, 9)
    median_localmap_precision   median over robots of their LocalMap precision (Fig. 7a, Table 4)
    EMPTY, N_BINS, n_occ, coverage, qd_score   the map library's (``edqd.maps``), re-exported: the empty-cell
                                sentinel, 15 bins, distinct cells of the active robots (Fig. 3, Tables 2-3),
                                the fraction of filled cells, the sum of fitness over them. The swarm-map
                                (Fig. 8) is ``edqd.maps.swarm_map``; run.npz stores it.

Statistics (paper §4; Tables 2, 4, 5):
    compare_pair, PairResult    Shapiro-Wilk -> Kruskal-Wallis | Levene -> Welch | ANOVA, for two samples
    pairwise_table              every pair of treatments, with Holm-adjusted p-values and effect sizes
    TREATMENTS                  the treatment names in the paper's table order
    TEST_KRUSKAL, TEST_WELCH, TEST_ANOVA, TEST_NONE   values of ``PairResult.test``

The names below are imported on first use (``__getattr__``), so ``import edqd.analysis`` loads neither
matplotlib nor the other steps' modules, and each workflow step's code stays its own (``edqd.stages``; the
package's code imports the private modules directly).

The workflow's steps (``edqd metrics``, ``stats``, ``tables``, ``figures``, ``ablation-compare``):
    run_metrics, metrics_tables, load_history, optimum_of_runs, swarm_map_of_run, drop_missing,
    pairwise_columns, pairwise_stats, omnibus_stats, METRIC_COLUMNS, is_edqd
                                runs -> the per-run metrics and their statistics (``_aggregate``)
    TABLES, table_name, write_table, num_behaviours, pairwise_layout, pairwise_csv, pairwise_html,
    pairwise_latex, paper_comparison, format_p
                                the paper's tables and the comparison with the paper (``_tables``)
    UNIQ_B, NUM_BEHAVIOURS, PRECISION_LM, SWARM_P, PAIRWISE_TABLES
                                the paper's published numbers (``_paper``)
    z_comparison, Z_COLUMNS, kw_floor, kw_floor_of, z_of_p, a12_interval, bootstrap_stream, PAPER_RUNS,
    paper_z_summary             the paper's p and ours on one z scale, the test floors, A12 with its interval
                                (``_compare``; the table ``paper_z``)
    FIGURES, FigureData, write_figures, figure_name, TREATMENT_COLOURS, colour, bin_edges, fitness_scale
                                the paper's figures (``_figures``)
    ablation_comparison, ablation_summary, write_comparison, ABLATION_COLUMNS
                                the fidelity ablation's comparison (``_ablation``; its ``COLUMNS``)

The paper's measurements as the authors' code makes them (``_authors``; docs/metrics.md), beside today's:
    elite_swarm_map, elite_optimum, eog_n_occ, authors_metrics, authors_run_metrics, AUTHORS_METRIC_COLUMNS

The authors' own code through our analysis, beside our runs at the same N (``_authors_arm``):
    arm_runs, arm_pairs, arm_page, implied_a12, ARM_MEASURES

The measurement definitions (ours, authors) at N = 30 and 31, each a view of its own files (``_definitions``):
    DEFINITIONS, analysis_ns, views, view_prefix, parse_view, authors_runs_table, definitions_page

The experiments beyond the paper, one namespace each (their names are parallel: collect, METRICS, ...):
    battery_results             the battery's metrics, tests, verdicts, summary and figures
"""

import importlib

from edqd.analysis._metrics import (
    expressed_map,
    median_localmap_precision,
    optimum,
    precision,
)
from edqd.analysis._stats import (
    TEST_ANOVA,
    TEST_KRUSKAL,
    TEST_NONE,
    TEST_WELCH,
    TREATMENTS,
    PairResult,
    compare_pair,
    pairwise_table,
)
from edqd.maps import EMPTY, N_BINS, coverage, n_occ, qd_score

_HOME: dict[str, tuple[str, str | None]] = {
    **{n: ("_aggregate", n) for n in (
        "run_metrics", "metrics_tables", "load_history", "optimum_of_runs", "swarm_map_of_run", "drop_missing",
        "pairwise_columns", "pairwise_stats", "omnibus_stats", "METRIC_COLUMNS")},
    "is_edqd": ("_names", "is_edqd"),
    **{n: ("_authors", n) for n in ("elite_swarm_map", "elite_optimum", "eog_n_occ", "authors_metrics",
                                    "authors_run_metrics", "AUTHORS_METRIC_COLUMNS")},
    **{n: ("_authors_arm", n) for n in ("arm_runs", "arm_pairs", "arm_page", "implied_a12", "ARM_MEASURES")},
    **{n: ("_definitions", n) for n in ("DEFINITIONS", "analysis_ns", "views", "view_prefix", "parse_view",
                                        "authors_runs_table", "definitions_page")},
    **{n: ("_tables", n) for n in (
        "TABLES", "table_name", "write_table", "num_behaviours", "pairwise_layout", "pairwise_csv", "pairwise_html",
        "pairwise_latex", "paper_comparison", "format_p")},
    **{n: ("_paper", n) for n in ("UNIQ_B", "NUM_BEHAVIOURS", "PRECISION_LM", "SWARM_P", "PAIRWISE_TABLES")},
    **{n: ("_compare", n) for n in (
        "z_comparison", "Z_COLUMNS", "kw_floor", "kw_floor_of", "z_of_p", "a12_interval", "a12_difference_interval",
        "bootstrap_stream",
        "PAPER_RUNS")},
    "paper_z_summary": ("_tables", "paper_z_summary"),
    **{n: ("_figures", n) for n in (
        "FIGURES", "FigureData", "write_figures", "figure_name", "TREATMENT_COLOURS", "colour", "bin_edges",
        "fitness_scale")},
    **{n: ("_ablation", n) for n in ("ablation_comparison", "ablation_summary", "write_comparison")},
    "ABLATION_COLUMNS": ("_ablation", "COLUMNS"),
    "battery_results": ("_battery", None),
}
"""Name imported on first use -> (its module, its name there; None: the module itself)."""

__all__ = [
    # metrics
    "EMPTY",
    "N_BINS",
    "expressed_map",
    "n_occ",
    "optimum",
    "precision",
    "median_localmap_precision",
    "coverage",
    "qd_score",
    # the authors' measurements (authors.npz, authors_history.csv), beside today's
    "elite_swarm_map",
    "elite_optimum",
    "eog_n_occ",
    "authors_metrics",
    "authors_run_metrics",
    "AUTHORS_METRIC_COLUMNS",
    # the authors' code through our analysis (the target `authors`)
    "arm_runs",
    "arm_pairs",
    "arm_page",
    "implied_a12",
    "ARM_MEASURES",
    # the measurement definitions and run counts of the tables
    "DEFINITIONS",
    "analysis_ns",
    "views",
    "view_prefix",
    "parse_view",
    "authors_runs_table",
    "definitions_page",
    # statistics
    "TREATMENTS",
    "TEST_KRUSKAL",
    "TEST_WELCH",
    "TEST_ANOVA",
    "TEST_NONE",
    "PairResult",
    "compare_pair",
    "pairwise_table",
    # the workflow's steps: per-run metrics and their statistics
    "run_metrics",
    "metrics_tables",
    "load_history",
    "optimum_of_runs",
    "swarm_map_of_run",
    "drop_missing",
    "pairwise_columns",
    "pairwise_stats",
    "omnibus_stats",
    "METRIC_COLUMNS",
    "is_edqd",
    # the paper's tables and its published numbers
    "TABLES",
    "table_name",
    "write_table",
    "num_behaviours",
    "pairwise_layout",
    "pairwise_csv",
    "pairwise_html",
    "pairwise_latex",
    "paper_comparison",
    "format_p",
    "UNIQ_B",
    "NUM_BEHAVIOURS",
    "PRECISION_LM",
    "SWARM_P",
    "PAIRWISE_TABLES",
    # the paper on one z scale
    "z_comparison",
    "Z_COLUMNS",
    "kw_floor",
    "kw_floor_of",
    "z_of_p",
    "a12_interval",
    "a12_difference_interval",
    "bootstrap_stream",
    "PAPER_RUNS",
    "paper_z_summary",
    # the paper's figures
    "FIGURES",
    "FigureData",
    "write_figures",
    "figure_name",
    "TREATMENT_COLOURS",
    "colour",
    "bin_edges",
    "fitness_scale",
    # the fidelity ablation
    "ablation_comparison",
    "ablation_summary",
    "write_comparison",
    "ABLATION_COLUMNS",
    # the experiments beyond the paper
    "battery_results",
]


def __getattr__(name: str) -> object:
    if name in _HOME:
        module, attr = _HOME[name]
        m = importlib.import_module(f"edqd.analysis.{module}")
        return m if attr is None else getattr(m, attr)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
