"""The paper's test chain (§4) against scipy / statsmodels on fixed data, one test per path.

Each path and degenerate case is documented in docs/metrics.md.
"""

import warnings

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from statsmodels.stats.multitest import multipletests

from edqd.analysis import (
    TEST_ANOVA,
    TEST_KRUSKAL,
    TEST_NONE,
    TEST_WELCH,
    TREATMENTS,
    PairResult,
    compare_pair,
    pairwise_table,
)

# Fixed samples of 30 (one value per run, as in the paper). Each fixture asserts the property that puts it on
# its path, so a change of NumPy's generator cannot silently move a test to another path.


@pytest.fixture
def skewed():
    """Two exponential samples (seed 0): Shapiro rejects both -> Kruskal-Wallis; medians 0.76 < 2.01."""
    rng = np.random.default_rng(0)
    a, b = rng.exponential(1.0, 30), rng.exponential(2.0, 30) + 0.5
    assert stats.shapiro(a).pvalue < 0.01
    assert stats.shapiro(b).pvalue < 0.01
    return a, b


@pytest.fixture
def normal_equal_var():
    """N(10, 1) and N(11, 1) (seed 0): normal, Levene does not reject -> ANOVA, significant."""
    rng = np.random.default_rng(0)
    a, b = rng.normal(10, 1, 30), rng.normal(11, 1, 30)
    assert stats.shapiro(a).pvalue > 0.2
    assert stats.shapiro(b).pvalue > 0.2
    assert stats.levene(a, b).pvalue > 0.2
    return a, b


@pytest.fixture
def normal_unequal_var():
    """N(10, 0.5) and N(12, 3) (seed 0): normal, Levene rejects -> Welch, significant."""
    rng = np.random.default_rng(0)
    a, b = rng.normal(10, 0.5, 30), rng.normal(12, 3, 30)
    assert stats.shapiro(a).pvalue > 0.2
    assert stats.shapiro(b).pvalue > 0.2
    assert stats.levene(a, b).pvalue < 0.01
    return a, b


def no_warnings(fn, *args, **kwargs):
    """Call ``fn`` and fail on any warning (degenerate paths must be handled, not warned about)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn(*args, **kwargs)


# ---------------------------------------------------------------------------------------------------------
# the three paths of the chain
# ---------------------------------------------------------------------------------------------------------


def test_non_normal_path_uses_kruskal_wallis(skewed):
    a, b = skewed
    r = compare_pair(a, b)
    kw = stats.kruskal(a, b)
    assert r.test == TEST_KRUSKAL
    assert (r.normal_a, r.normal_b) == (False, False)
    assert r.p_shapiro_a == pytest.approx(stats.shapiro(a).pvalue)
    assert r.equal_var is None
    assert np.isnan(r.p_levene)
    assert r.statistic == pytest.approx(kw.statistic)
    assert r.p == pytest.approx(kw.pvalue)
    assert r.p_kruskal == r.p
    assert r.significant
    assert r.direction == "<"
    assert r.note == ""


def test_one_non_normal_sample_is_enough_for_kruskal_wallis(skewed, normal_equal_var):
    a, _ = skewed
    _, b = normal_equal_var
    r = compare_pair(b, a)
    assert (r.normal_a, r.normal_b) == (True, False)
    assert r.test == TEST_KRUSKAL
    assert r.p == pytest.approx(stats.kruskal(b, a).pvalue)
    assert r.direction == ">"  # median 11 > median 0.76


def test_normal_equal_variance_path_uses_anova(normal_equal_var):
    a, b = normal_equal_var
    r = compare_pair(a, b)
    f = stats.f_oneway(a, b)
    assert r.test == TEST_ANOVA
    assert (r.normal_a, r.normal_b, r.equal_var) == (True, True, True)
    assert r.p_levene == pytest.approx(stats.levene(a, b, center="median").pvalue)
    assert r.statistic == pytest.approx(f.statistic)
    assert r.p == pytest.approx(f.pvalue)
    # for two groups the ANOVA is Student's t-test: F = t^2, same p
    t = stats.ttest_ind(a, b, equal_var=True)
    assert r.statistic == pytest.approx(t.statistic**2)
    assert r.p == pytest.approx(t.pvalue)
    assert r.p_kruskal == pytest.approx(stats.kruskal(a, b).pvalue)
    assert r.significant
    assert r.direction == "<"


def test_normal_unequal_variance_path_uses_welch(normal_unequal_var):
    a, b = normal_unequal_var
    r = compare_pair(a, b)
    w = stats.ttest_ind(a, b, equal_var=False)
    assert r.test == TEST_WELCH
    assert (r.normal_a, r.normal_b, r.equal_var) == (True, True, False)
    assert r.statistic == pytest.approx(w.statistic)
    assert r.p == pytest.approx(w.pvalue)
    assert r.p != pytest.approx(stats.f_oneway(a, b).pvalue)  # not the pooled-variance test
    assert r.significant
    assert r.direction == "<"


def test_swapping_samples_flips_direction_and_sign(normal_unequal_var):
    a, b = normal_unequal_var
    ab, ba = compare_pair(a, b), compare_pair(b, a)
    assert (ab.direction, ba.direction) == ("<", ">")
    assert ba.statistic == pytest.approx(-ab.statistic)
    assert ba.p == pytest.approx(ab.p)
    assert ba.a12 == pytest.approx(1 - ab.a12)
    assert ba.hedges_g == pytest.approx(-ab.hedges_g)


def test_not_significant_gives_equals():
    rng = np.random.default_rng(5)
    a, b = rng.normal(10, 1, 30), rng.normal(10, 1, 30)
    r = compare_pair(a, b)
    assert r.test == TEST_ANOVA
    assert r.p > 0.3
    assert not r.significant
    assert r.direction == "="


def test_alpha_sets_every_threshold(normal_equal_var):
    a, b = normal_equal_var  # ANOVA p is about 1e-7
    r = compare_pair(a, b, alpha=1e-9)
    assert r.test == TEST_ANOVA
    assert not r.significant
    assert r.direction == "="
    # Shapiro uses the same alpha: at alpha = 0.99 normality is rejected and the chain takes Kruskal-Wallis
    assert compare_pair(a, b, alpha=0.99).test == TEST_KRUSKAL


def test_direction_of_kruskal_wallis_with_equal_medians_follows_mean_ranks():
    a = np.array([0.0] * 16 + [10.0] * 14)  # median 0
    b = np.array([-5.0] * 14 + [0.0] * 16)  # median 0
    r = compare_pair(a, b)
    assert r.median_a == r.median_b == 0.0
    assert r.test == TEST_KRUSKAL
    assert r.significant
    assert r.a12 > 0.5
    assert r.direction == ">"


def test_direction_of_kruskal_wallis_follows_a12_where_the_medians_disagree():
    # issue 33: medians 5 > 4, yet a lies above b in only 16 x 16 of the 30 x 30 pairs: A12 = 256/900
    a = np.array([0.0] * 14 + [5.0] * 16)
    b = np.array([4.0] * 16 + [100.0] * 14)
    r = compare_pair(a, b)
    assert (r.median_a, r.median_b) == (5.0, 4.0)
    assert r.test == TEST_KRUSKAL
    assert r.p == pytest.approx(stats.kruskal(a, b).pvalue)
    assert r.p < 0.01
    assert r.a12 == pytest.approx(256 / 900)
    assert r.direction == "<"
    assert compare_pair(b, a).direction == ">"


def test_direction_of_kruskal_wallis_where_medians_and_a12_agree():
    a = np.array([0.0] * 20 + [1.0, 2.0, 3.0] * 3 + [4.5])  # median 0
    b = np.array([5.0] * 20 + [6.0, 7.0, 8.0] * 3 + [60.0])  # median 5, every b above every a
    r = compare_pair(a, b)
    assert r.test == TEST_KRUSKAL
    assert r.median_a < r.median_b
    assert r.a12 == 0.0
    assert r.direction == "<"


def test_parametric_direction_compares_means(normal_equal_var):
    a, b = normal_equal_var
    r = compare_pair(b, a)
    assert r.mean_a > r.mean_b
    assert r.direction == ">"


# ---------------------------------------------------------------------------------------------------------
# effect sizes
# ---------------------------------------------------------------------------------------------------------


def test_a12_and_cliffs_delta_on_hand_computed_pairs():
    # pairs (a, b) with a > b: 3>1, 3>2, 4>1, 4>2 -> 4 of 6, no ties
    r = compare_pair([3.0, 4.0], [1.0, 2.0, 5.0])
    assert r.a12 == pytest.approx(4 / 6)
    assert r.cliffs_delta == pytest.approx(1 / 3)


def test_a12_counts_ties_as_half():
    r = compare_pair([1.0, 2.0], [1.0, 1.0])  # 1=1 twice (half each), 2>1 twice -> (1 + 2) / 4
    assert r.a12 == pytest.approx(0.75)


def test_hedges_g_matches_hand_formula(normal_unequal_var):
    a, b = normal_unequal_var
    na, nb = a.size, b.size
    sp = np.sqrt(((na - 1) * a.var(ddof=1) + (nb - 1) * b.var(ddof=1)) / (na + nb - 2))
    g = (a.mean() - b.mean()) / sp * (1 - 3 / (4 * (na + nb) - 9))
    assert compare_pair(a, b).hedges_g == pytest.approx(g, rel=1e-6)


# ---------------------------------------------------------------------------------------------------------
# degenerate samples
# ---------------------------------------------------------------------------------------------------------


def test_all_values_identical_runs_no_test():
    r = no_warnings(compare_pair, [5.0] * 30, [5.0] * 30)
    assert r.test == TEST_NONE
    assert np.isnan(r.statistic)
    assert r.p == 1.0
    assert r.p_kruskal == 1.0
    assert not r.significant
    assert r.direction == "="
    assert (r.normal_a, r.normal_b) == (False, False)
    assert np.isnan(r.p_shapiro_a)
    assert r.a12 == 0.5
    assert r.cliffs_delta == 0.0
    assert np.isnan(r.hedges_g)
    assert "all values of a and b are equal" in r.note
    assert "a: constant" in r.note


def test_two_different_constants_use_kruskal_wallis():
    r = no_warnings(compare_pair, [1.0, 1.0, 1.0], [2.0, 2.0, 2.0])
    assert r.test == TEST_KRUSKAL
    assert (
        r.p == pytest.approx(stats.kruskal([1, 1, 1], [2, 2, 2]).pvalue) == pytest.approx(0.025347, rel=1e-4)
    )
    assert r.significant
    assert r.direction == "<"
    assert r.a12 == 0.0
    assert np.isnan(r.hedges_g)


def test_one_constant_sample_counts_as_not_normal(normal_equal_var):
    a, _ = normal_equal_var
    r = no_warnings(compare_pair, a, np.full(30, 10.0))
    assert (r.normal_a, r.normal_b) == (True, False)
    assert np.isnan(r.p_shapiro_b)
    assert r.test == TEST_KRUSKAL
    assert r.p == pytest.approx(stats.kruskal(a, np.full(30, 10.0)).pvalue)
    assert "b: constant" in r.note
    assert np.isfinite(r.hedges_g)


def test_identical_non_constant_samples(normal_equal_var):
    a, _ = normal_equal_var
    r = no_warnings(compare_pair, a, a.copy())
    assert r.test == TEST_ANOVA
    assert r.statistic == pytest.approx(0.0)
    assert r.p == pytest.approx(1.0)
    assert r.direction == "="
    assert r.a12 == 0.5
    assert r.hedges_g == pytest.approx(0.0)


@pytest.mark.parametrize(
    ("a", "b"), [([1.0], [2.0]), ([1.0, 2.0], [3.0, 4.0]), ([1.0], [2.0, 3.0, 4.0, 5.0])]
)
def test_tiny_samples_use_kruskal_wallis(a, b):
    r = no_warnings(compare_pair, a, b)
    assert r.test == TEST_KRUSKAL
    assert r.p == pytest.approx(stats.kruskal(a, b).pvalue)
    assert "< 3, Shapiro-Wilk undefined" in r.note
    if min(len(a), len(b)) < 2:
        assert np.isnan(r.hedges_g)  # pingouin would silently run a one-sample effect size


def test_single_equal_values_run_no_test():
    r = no_warnings(compare_pair, [3], [3])
    assert r.test == TEST_NONE
    assert r.p == 1.0
    assert r.direction == "="


def test_levene_undefined_means_equal_variances():
    # every absolute deviation from the median is 0.5 in both samples: Levene is 0/0
    a, b = [0.0, 0.0, 1.0, 1.0], [2.0, 2.0, 3.0, 3.0]
    with np.errstate(invalid="ignore"):
        assert np.isnan(stats.levene(a, b).pvalue)
    r = no_warnings(compare_pair, a, b, alpha=0.01)  # Shapiro p = 0.024 >= 0.01: both "normal"
    assert r.equal_var is True
    assert np.isnan(r.p_levene)
    assert r.test == TEST_ANOVA
    assert "Levene undefined" in r.note


def test_integer_samples_are_accepted():
    r = compare_pair(np.array([87, 88, 86, 90, 85]), [94, 95, 93, 96, 92])
    assert r.n_a == r.n_b == 5
    assert isinstance(r, PairResult)
    assert r.direction == "<"


@pytest.mark.parametrize(
    ("a", "b", "kwargs", "error", "match"),
    [
        ([], [1.0], {}, ValueError, r"a must hold at least one value"),
        (
            [1.0],
            np.ones((2, 2)),
            {},
            ValueError,
            r"b must be a 1-D sample of shape \(n,\), got shape \(2, 2\)",
        ),
        ([1.0, np.nan], [1.0], {}, ValueError, r"a must be finite, got 1 NaN"),
        (["x"], [1.0], {}, TypeError, r"a must hold real numbers"),
        ([True], [1.0], {}, TypeError, r"a must hold real numbers, got dtype bool"),
        ([1.0], [1.0], {"alpha": 0}, ValueError, r"alpha must be a number in \(0, 1\), got 0"),
        ([1.0], [1.0], {"alpha": 1.5}, ValueError, r"alpha must be a number in \(0, 1\)"),
    ],
)
def test_compare_pair_rejects_bad_input(a, b, kwargs, error, match):
    with pytest.raises(error, match=match):
        compare_pair(a, b, **kwargs)


# ---------------------------------------------------------------------------------------------------------
# pairwise_table
# ---------------------------------------------------------------------------------------------------------


@pytest.fixture
def three_treatments(skewed, normal_equal_var):
    """Long table, rows deliberately not in the paper's order."""
    s, _ = skewed
    n1, n2 = normal_equal_var
    return pd.DataFrame(
        {
            "treatment": ["mEDEA-fps"] * 30 + ["EDQD-M1"] * 30 + ["EDQD-R"] * 30,
            "value": np.concatenate([s, n2, n1]),
        }
    )


def test_pairwise_table_rows_follow_paper_order(three_treatments):
    t = pairwise_table(three_treatments)
    assert list(zip(t["treatment_a"], t["treatment_b"], strict=True)) == [
        ("EDQD-R", "EDQD-M1"),
        ("EDQD-R", "mEDEA-fps"),
        ("EDQD-M1", "mEDEA-fps"),
    ]
    required = (
        "n_a n_b median_a median_b normal_a normal_b equal_var test statistic p direction significant "
        "p_kruskal p_holm significant_holm a12 cliffs_delta hedges_g"
    ).split()
    assert set(required) <= set(t.columns)


def test_pairwise_table_rows_equal_compare_pair(three_treatments):
    t = pairwise_table(three_treatments)
    groups = {k: g.to_numpy() for k, g in three_treatments.groupby("treatment")["value"]}
    row = t.iloc[0]
    r = compare_pair(groups["EDQD-R"], groups["EDQD-M1"])
    assert row["test"] == r.test == TEST_ANOVA
    assert row["p"] == r.p
    assert row["direction"] == "<"
    assert t.iloc[1]["test"] == TEST_KRUSKAL
    assert t.iloc[1]["direction"] == ">"
    assert t["equal_var"].dtype == "boolean"
    assert pd.isna(t.iloc[1]["equal_var"])


def test_holm_adjustment_equals_statsmodels(three_treatments):
    t = pairwise_table(three_treatments)
    reject, p_adj, _, _ = multipletests(t["p"], alpha=0.05, method="holm")
    np.testing.assert_allclose(t["p_holm"], p_adj)
    np.testing.assert_array_equal(t["significant_holm"], reject)
    # and it is Holm, not Bonferroni: step-down multipliers 3, 2, 1 with a running maximum
    p = t["p"].to_numpy()
    order = np.argsort(p)
    stepped = np.maximum.accumulate(np.minimum(p[order] * (len(p) - np.arange(len(p))), 1.0))
    np.testing.assert_allclose(t["p_holm"].to_numpy()[order], stepped)


def test_holm_on_hand_p_values_matches_statsmodels():
    # the same call pairwise_table makes, on p-values with a known Holm answer
    _, p_adj, _, _ = multipletests([0.01, 0.04, 0.03], alpha=0.05, method="holm")
    np.testing.assert_allclose(p_adj, [0.03, 0.06, 0.06])


def test_pairwise_table_order_selects_and_orders(three_treatments):
    t = pairwise_table(three_treatments, order=["EDQD-M1", "EDQD-R"])
    assert len(t) == 1
    assert (t.iloc[0]["treatment_a"], t.iloc[0]["treatment_b"]) == ("EDQD-M1", "EDQD-R")
    assert t.iloc[0]["direction"] == ">"
    assert t.iloc[0]["p_holm"] == t.iloc[0]["p"]


def test_pairwise_table_puts_unknown_treatments_last():
    df = pd.DataFrame({"treatment": ["other"] * 3 + ["EDQD-M3"] * 3, "value": [1, 2, 3, 4, 5, 6]})
    t = pairwise_table(df)
    assert (t.iloc[0]["treatment_a"], t.iloc[0]["treatment_b"]) == ("EDQD-M3", "other")


def test_pairwise_table_of_all_five_treatments_has_ten_rows():
    rng = np.random.default_rng(1)
    df = pd.DataFrame({"treatment": np.repeat(TREATMENTS, 30), "value": rng.integers(60, 100, 150)})
    t = no_warnings(pairwise_table, df)
    assert len(t) == 10
    assert t.iloc[0]["treatment_a"] == "EDQD-R"
    assert t.iloc[-1]["treatment_b"] == "mEDEA-fps"


def test_pairwise_table_with_degenerate_groups():
    df = pd.DataFrame({"treatment": ["EDQD-R"] * 4 + ["EDQD-M1"] * 4, "value": [225.0] * 8})
    t = no_warnings(pairwise_table, df)  # e.g. every swarm-map fills all 225 cells
    assert t.iloc[0]["test"] == TEST_NONE
    assert t.iloc[0]["p_holm"] == 1.0
    assert not t.iloc[0]["significant_holm"]


@pytest.mark.parametrize(
    ("values", "kwargs", "error", "match"),
    [
        ({"treatment": ["a", "b"]}, {}, ValueError, r"missing \['value'\]"),
        ({"treatment": ["a", "a"], "value": [1.0, 2.0]}, {}, ValueError, r"at least two treatments.*\['a'\]"),
        (
            {"treatment": ["a", "b"], "value": [1.0, np.nan]},
            {},
            ValueError,
            r"1 NaN values \(treatments \['b'\]\)",
        ),
        ({"treatment": ["a", "b"], "value": ["x", "y"]}, {}, TypeError, r"values\['value'\] must be numeric"),
        (
            {"treatment": ["a", "b"], "value": [1, 2]},
            {"order": ["a", "c"]},
            ValueError,
            r"no values: \['c'\]",
        ),
        ({"treatment": ["a", "b"], "value": [1, 2]}, {"order": ["a", "a"]}, ValueError, r"must not repeat"),
        ({"treatment": ["a", "b"], "value": [1, 2]}, {"order": "ab"}, TypeError, r"order must be a sequence"),
    ],
)
def test_pairwise_table_rejects_bad_input(values, kwargs, error, match):
    with pytest.raises(error, match=match):
        pairwise_table(pd.DataFrame(values), **kwargs)


def test_pairwise_table_rejects_non_dataframe():
    with pytest.raises(TypeError, match=r"values must be a pandas DataFrame"):
        pairwise_table({"treatment": ["a"], "value": [1.0]})
