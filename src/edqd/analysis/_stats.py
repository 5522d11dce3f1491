"""The paper's statistical decision chain for two samples, and the pairwise table over treatments.

Paper §4 (after Steyven et al., GECCO 2017), at a 5% level: Shapiro-Wilk on both samples; if either is
not Gaussian, Kruskal-Wallis; otherwise Levene's test, then Welch's t-test for unequal variances or a
one-way ANOVA for equal ones. Tables 2, 4 and 5 report, for each pair, the p-value and a direction
("<", ">", "="). Degenerate samples (constant, n < 3) and every other choice are listed in docs/metrics.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from itertools import combinations

import numpy as np
import pandas as pd
from scipy import stats

from edqd.analysis._names import TREATMENTS

# pingouin and statsmodels are imported where used: they take about 2 s to import, and every
# `edqd run` process imports this package (run.py logs n_occ) without needing them.


TEST_KRUSKAL = "kruskal"
TEST_WELCH = "welch"
TEST_ANOVA = "anova"
TEST_NONE = "none"
"""``PairResult.test`` values: Kruskal-Wallis, Welch's t-test, one-way ANOVA, no test (all equal)."""


@dataclass(frozen=True, slots=True)
class PairResult:
    """Outcome of :func:`compare_pair` for samples ``a`` and ``b``; direction reads "a <direction> b".

    Attributes:
        n_a, n_b: sample sizes.
        median_a, median_b, mean_a, mean_b: location of each sample.
        normal_a, normal_b: Shapiro-Wilk did not reject normality (False when it could not run).
        p_shapiro_a, p_shapiro_b: Shapiro-Wilk p-values; NaN when not run (constant sample or n < 3).
        equal_var: Levene did not reject equal variances; None when Levene was not run.
        p_levene: Levene's p-value (median-centred); NaN when not run or undefined.
        test: the test that gave ``p``: ``"kruskal"``, ``"welch"``, ``"anova"`` or ``"none"``.
        statistic: that test's statistic (H, t or F); NaN for ``"none"``.
        p: that test's p-value (1.0 for ``"none"``).
        direction: ``"="`` if not significant, else ``"<"`` or ``">"`` (A12, i.e. the mean ranks, for
            Kruskal-Wallis; means for Welch and ANOVA).
        significant: ``p < alpha``.
        p_kruskal: the Kruskal-Wallis p-value whatever the chain chose (1.0 when all values are equal).
        a12: Vargha-Delaney A = P(a > b) + P(a = b) / 2, from the Mann-Whitney U of ``a``.
        cliffs_delta: Cliff's delta = 2 * a12 - 1 (equal to the rank-biserial correlation).
        hedges_g: Hedges' g (pooled SD, small-sample corrected; positive when mean a > mean b); NaN when a
            sample has n < 2 or both samples are constant.
        note: why a step was skipped or replaced ("" when the chain ran as the paper states).
    """

    n_a: int
    n_b: int
    median_a: float
    median_b: float
    mean_a: float
    mean_b: float
    normal_a: bool
    normal_b: bool
    p_shapiro_a: float
    p_shapiro_b: float
    equal_var: bool | None
    p_levene: float
    test: str
    statistic: float
    p: float
    direction: str
    significant: bool
    p_kruskal: float
    a12: float
    cliffs_delta: float
    hedges_g: float
    note: str

    def to_dict(self) -> dict[str, object]:
        """Fields as a plain dict (one row of :func:`pairwise_table`)."""
        return asdict(self)


# --------------------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------------------


def _check_alpha(alpha: float) -> float:
    if isinstance(alpha, bool) or not isinstance(alpha, int | float | np.floating) or not 0 < alpha < 1:
        raise ValueError(f"alpha must be a number in (0, 1), got {alpha!r}")
    return float(alpha)


def _as_sample(name: str, value: object) -> np.ndarray:
    arr = np.asarray(value)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D sample of shape (n,), got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one value, got an empty sample")
    if arr.dtype == np.bool_ or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        raise ValueError(
            f"{name} must be finite, got {int((~np.isfinite(arr)).sum())} NaN or infinite values"
        )
    return arr


# --------------------------------------------------------------------------------------------------------
# steps of the chain
# --------------------------------------------------------------------------------------------------------


def _normality(name: str, x: np.ndarray, alpha: float) -> tuple[bool, float, str]:
    """Shapiro-Wilk on ``x``: (normal, p, note). Untestable samples count as not normal."""
    if x.size < 3:
        return False, float("nan"), f"{name}: n = {x.size} < 3, Shapiro-Wilk undefined, treated as not normal"
    if np.all(x == x[0]):
        return False, float("nan"), f"{name}: constant, Shapiro-Wilk undefined, treated as not normal"
    p = float(stats.shapiro(x).pvalue)
    return p >= alpha, p, ""


def _kruskal(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Kruskal-Wallis (tie-corrected, as R's kruskal.test); caller ensures not all values are equal."""
    res = stats.kruskal(x, y)
    return float(res.statistic), float(res.pvalue)


def _a12(x: np.ndarray, y: np.ndarray) -> float:
    """Vargha-Delaney A12 = U_x / (n_x n_y), with scipy's U of the first sample (ties count one half)."""
    return float(stats.mannwhitneyu(x, y, alternative="two-sided").statistic) / (x.size * y.size)


def _hedges_g(x: np.ndarray, y: np.ndarray) -> float:
    """Hedges' g via pingouin; NaN where it is undefined (n < 2, or zero pooled SD)."""
    # pingouin treats ny == 1 as a one-sample test, so guard n < 2 here.
    if x.size < 2 or y.size < 2 or (np.all(x == x[0]) and np.all(y == y[0])):
        return float("nan")
    import pingouin

    return float(pingouin.compute_effsize(x, y, paired=False, eftype="hedges"))


def _direction(significant: bool, test: str, x: np.ndarray, y: np.ndarray, a12: float) -> str:
    """"=" if not significant; else the side the test itself compares.

    Kruskal-Wallis compares mean ranks, whose difference is (n_a + n_b)(A12 - 1/2), so after it the direction
    is A12's: the medians can point the other way (docs/metrics.md). Welch and ANOVA compare means. A significant
    test never has A12 = 1/2 (then H = 0) or equal means (then t = F = 0).
    """
    if not significant:
        return "="
    if test == TEST_KRUSKAL:
        return ">" if a12 > 0.5 else "<"
    return ">" if float(np.mean(x)) > float(np.mean(y)) else "<"


# --------------------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------------------


def compare_pair(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, alpha: float = 0.05
) -> PairResult:
    """Compare two samples with the paper's decision chain (paper §4; Tables 2, 4, 5).

    Shapiro-Wilk on both (the same ``alpha``); if either is not normal, Kruskal-Wallis; else Levene
    (median-centred, as R's ``car::leveneTest`` default); if variances differ, Welch's t-test, else a
    one-way ANOVA. Degenerate samples never raise: a constant sample or one with n < 3 counts as not
    normal (Kruskal-Wallis), and if every value of both samples is the same no test is run
    (``test="none"``, p = 1). Kruskal-Wallis p and effect sizes are reported whatever the path.

    Args:
        a: 1-D sample (e.g. one value per run); any size >= 1.
        b: the other 1-D sample, any size >= 1.
        alpha: significance level for every step.

    Returns:
        A :class:`PairResult`; ``direction`` reads "a <direction> b".

    Raises:
        ValueError: a sample is not 1-D, is empty or holds NaN / inf, or ``alpha`` is not in (0, 1).
        TypeError: a sample does not hold real numbers.
    """
    alpha = _check_alpha(alpha)
    x, y = _as_sample("a", a), _as_sample("b", b)
    normal_a, p_sw_a, note_a = _normality("a", x, alpha)
    normal_b, p_sw_b, note_b = _normality("b", y, alpha)
    notes = [n for n in (note_a, note_b) if n]
    equal_var: bool | None = None
    p_levene = float("nan")

    both = np.concatenate([x, y])
    if np.all(both == both[0]):
        test, statistic, p = TEST_NONE, float("nan"), 1.0
        p_kruskal = 1.0
        notes.append("all values of a and b are equal: nothing to test, p = 1")
    else:
        h, p_kruskal = _kruskal(x, y)
        if not (normal_a and normal_b):
            test, statistic, p = TEST_KRUSKAL, h, p_kruskal
        else:
            with np.errstate(invalid="ignore", divide="ignore"):  # 0/0 when every deviation is equal
                p_levene = float(stats.levene(x, y, center="median").pvalue)
            if np.isnan(p_levene):  # every absolute deviation from the median is equal: same spread
                equal_var = True
                notes.append("Levene undefined (equal absolute deviations): variances taken as equal")
            else:
                equal_var = p_levene >= alpha
            if equal_var:
                res = stats.f_oneway(x, y)
                test, statistic, p = TEST_ANOVA, float(res.statistic), float(res.pvalue)
            else:
                res = stats.ttest_ind(x, y, equal_var=False)
                test, statistic, p = TEST_WELCH, float(res.statistic), float(res.pvalue)

    significant = bool(p < alpha)
    a12 = _a12(x, y)
    return PairResult(
        n_a=int(x.size),
        n_b=int(y.size),
        median_a=float(np.median(x)),
        median_b=float(np.median(y)),
        mean_a=float(np.mean(x)),
        mean_b=float(np.mean(y)),
        normal_a=bool(normal_a),
        normal_b=bool(normal_b),
        p_shapiro_a=p_sw_a,
        p_shapiro_b=p_sw_b,
        equal_var=equal_var,
        p_levene=p_levene,
        test=test,
        statistic=statistic,
        p=p,
        direction=_direction(significant, test, x, y, a12),
        significant=significant,
        p_kruskal=float(p_kruskal),
        a12=a12,
        cliffs_delta=2.0 * a12 - 1.0,
        hedges_g=_hedges_g(x, y),
        note="; ".join(notes),
    )


def _treatment_order(present: list[str], order: Sequence[str] | None) -> list[str]:
    if order is None:
        known = [t for t in TREATMENTS if t in present]
        return known + [t for t in present if t not in TREATMENTS]
    if isinstance(order, str):
        raise TypeError(f"order must be a sequence of treatment names, got the string {order!r}")
    order = list(order)
    if len(set(order)) != len(order):
        raise ValueError(f"order must not repeat a treatment, got {order}")
    missing = [t for t in order if t not in present]
    if missing:
        raise ValueError(f"order names treatments that have no values: {missing}; present: {present}")
    return order


def pairwise_table(
    values: pd.DataFrame, alpha: float = 0.05, order: Sequence[str] | None = None
) -> pd.DataFrame:
    """Run :func:`compare_pair` on every pair of treatments: the content of the paper's Tables 2, 4 and 5.

    Rows are the upper triangle of the paper's tables, row treatment ``treatment_a`` against column
    treatment ``treatment_b`` ("EDQD-R < EDQD-M1"). The paper reports unadjusted p-values; ``p_holm`` adds
    Holm's correction of the chain's ``p`` over all rows of this table (statsmodels ``multipletests``).

    Args:
        values: long table with columns ``treatment`` (name) and ``value`` (one number per run).
        alpha: significance level, for the chain and for Holm.
        order: treatments to compare, in table order; None: the project's :data:`TREATMENTS` order for
            known names, then others in order of appearance. Treatments not named are left out.

    Returns:
        One row per pair ``(a, b)`` with ``a`` before ``b`` in ``order``: ``treatment_a``, ``treatment_b``,
        the :class:`PairResult` fields, ``p_holm`` and ``significant_holm``.

    Raises:
        ValueError: a column is missing, a value is NaN, fewer than two treatments are compared, or
            ``order`` repeats or names an absent treatment.
        TypeError: ``values`` is not a DataFrame or ``order`` is a string.
    """
    alpha = _check_alpha(alpha)
    if not isinstance(values, pd.DataFrame):
        raise TypeError(
            f"values must be a pandas DataFrame with columns treatment, value; got {type(values)}"
        )
    missing_cols = [c for c in ("treatment", "value") if c not in values.columns]
    if missing_cols:
        raise ValueError(
            f"values must have columns treatment and value; missing {missing_cols}, "
            f"got {list(values.columns)}"
        )
    if not pd.api.types.is_numeric_dtype(values["value"]) or pd.api.types.is_bool_dtype(values["value"]):
        raise TypeError(f"values['value'] must be numeric, got dtype {values['value'].dtype}")
    nan_rows = values["value"].isna()
    if nan_rows.any():
        bad = sorted(values.loc[nan_rows, "treatment"].astype(str).unique())
        raise ValueError(
            f"values['value'] holds {int(nan_rows.sum())} NaN values (treatments {bad}); "
            "drop or explain them before testing"
        )
    present = [str(t) for t in pd.unique(values["treatment"])]
    names = _treatment_order(present, order)
    if len(names) < 2:
        raise ValueError(f"at least two treatments are needed for a pairwise table, got {names}")

    groups = {
        str(t): g.to_numpy(dtype=np.float64) for t, g in values.groupby("treatment", sort=False)["value"]
    }
    rows = []
    for ta, tb in combinations(names, 2):
        rows.append(
            {"treatment_a": ta, "treatment_b": tb, **compare_pair(groups[ta], groups[tb], alpha).to_dict()}
        )
    table = pd.DataFrame(rows)
    from statsmodels.stats.multitest import multipletests

    reject, p_holm, _, _ = multipletests(table["p"].to_numpy(dtype=np.float64), alpha=alpha, method="holm")
    table.insert(table.columns.get_loc("p_kruskal") + 1, "p_holm", p_holm)
    table.insert(table.columns.get_loc("p_holm") + 1, "significant_holm", reject.astype(bool))
    table["equal_var"] = table["equal_var"].astype("boolean")
    return table
