"""Analysis of finished runs: the paper's metrics and its statistical test chain (Hart et al., GECCO 2018).

Metrics (paper §5; definitions and interpretations in docs/metrics.md):
    EMPTY, N_BINS               the empty-cell sentinel (-1.0) and bins per dimension (15)
    expressed_map               map of the behaviours expressed by the active robots (Figs. 4, 6)
    n_occ                       number of distinct cells they occupy (Fig. 3, Tables 2-3)
    swarm_map                   cell-wise best over all LocalMaps of a run (Fig. 8)
    optimum                     best fitness per cell over every map of every run (§5.2)
    precision                   mean over filled cells of fitness / optimum (Figs. 7, 9)
    median_localmap_precision   median over robots of their LocalMap precision (Fig. 7a, Table 4)
    coverage, qd_score          fraction of filled cells; sum of fitness over filled cells

Statistics (paper §4; Tables 2, 4, 5):
    compare_pair, PairResult    Shapiro-Wilk -> Kruskal-Wallis | Levene -> Welch | ANOVA, for two samples
    pairwise_table              every pair of treatments, with Holm-adjusted p-values and effect sizes
    TREATMENTS                  the treatment names in the paper's table order
    TEST_KRUSKAL, TEST_WELCH, TEST_ANOVA, TEST_NONE   values of ``PairResult.test``
"""

from edqd.analysis._metrics import (
    EMPTY,
    N_BINS,
    coverage,
    expressed_map,
    median_localmap_precision,
    n_occ,
    optimum,
    precision,
    qd_score,
    swarm_map,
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

__all__ = [
    # metrics
    "EMPTY",
    "N_BINS",
    "expressed_map",
    "n_occ",
    "swarm_map",
    "optimum",
    "precision",
    "median_localmap_precision",
    "coverage",
    "qd_score",
    # statistics
    "TREATMENTS",
    "TEST_KRUSKAL",
    "TEST_WELCH",
    "TEST_ANOVA",
    "TEST_NONE",
    "PairResult",
    "compare_pair",
    "pairwise_table",
]
