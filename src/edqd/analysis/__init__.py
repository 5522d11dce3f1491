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
"""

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
