"""The paper on one z scale: Kruskal-Wallis floors, z from p, A12 with its bootstrap interval, the table."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from edqd._rng import PURPOSES, stream
from edqd.analysis import (
    PAPER_RUNS,
    SWARM_P,
    UNIQ_B,
    Z_COLUMNS,
    a12_interval,
    bootstrap_stream,
    compare_pair,
    format_p,
    kw_floor,
    kw_floor_of,
    pairwise_table,
    z_comparison,
    z_of_p,
)
from edqd.analysis._compare import BOOTSTRAP_SEED

# ---------------------------------------------------------------------------------------------------------
# floors
# ---------------------------------------------------------------------------------------------------------


def _h_separated_untied(n_a: int, n_b: int) -> float:
    """H of every a below every b, by the textbook formula: ranks 1..n_a and n_a+1..N, no ties."""
    n = n_a + n_b
    r_a, r_b = n_a * (n_a + 1) / 2, (n_a + 1 + n) * n_b / 2
    return 12 / (n * (n + 1)) * (r_a**2 / n_a + r_b**2 / n_b) - 3 * (n + 1)


def test_untied_floor_of_31_vs_31_is_the_papers_repeated_minimum():
    assert kw_floor(31, 31) == pytest.approx(1.335e-11, rel=1e-3)
    assert format_p(kw_floor(31, 31)) == "1.34e-11"  # Table 4, four cells
    assert kw_floor(30, 30) == pytest.approx(2.87e-11, rel=1e-3)  # the 30 runs the paper states
    assert PAPER_RUNS == 31


@pytest.mark.parametrize(("n_a", "n_b"), [(2, 2), (5, 3), (30, 30), (31, 31)])
def test_untied_floor_is_the_chi_square_tail_of_the_largest_h(n_a, n_b):
    assert kw_floor(n_a, n_b) == pytest.approx(stats.chi2.sf(_h_separated_untied(n_a, n_b), 1), rel=1e-9)


def test_untied_floor_by_hand_for_two_vs_two():
    # ranks {1, 2} vs {3, 4}: H = 12/20 * (9/2 + 49/2) - 15 = 2.4
    assert kw_floor(2, 2) == pytest.approx(stats.chi2.sf(2.4, 1))


def test_ties_lower_the_floor_and_their_order_does_not_matter():
    untied = kw_floor(31, 31)
    tied = kw_floor(31, 31, [2] * 15 + [1], [3] * 10 + [1])
    assert tied < untied
    assert kw_floor(31, 31, [1] + [2] * 15, [1] + [3] * 10) == tied
    # [1, 1, 1] vs [2, 2, 2]: the docs' example of two constant samples, p = 0.0253
    assert kw_floor(3, 3, [3], [3]) == pytest.approx(0.0253, abs=5e-5)
    # two constant samples are the lowest of all: H = N - 1 (for 30 vs 30, 59: p = 1.58e-14)
    assert kw_floor(30, 30, [30], [30]) == pytest.approx(stats.chi2.sf(59, 1), rel=1e-9)
    assert kw_floor(30, 30, [30], [30]) < kw_floor(30, 30, [15, 15], [10] * 3) < kw_floor(30, 30)


def test_floor_of_observed_samples_counts_their_ties():
    a, b = [1, 1, 2, 3], [7, 8, 8, 8, 9]
    assert kw_floor_of(a, b) == kw_floor(4, 5, [2, 1, 1], [1, 3, 1])
    assert kw_floor_of(a, b) == pytest.approx(stats.kruskal(a, b).pvalue)  # these two are separated
    x = np.array([0.0, 5.0, 1.0, 6.0])  # not separated: its p lies above its floor
    y = np.array([3.0, 4.0, 8.0, 9.0])
    assert stats.kruskal(x, y).pvalue > kw_floor_of(x, y)


@pytest.mark.parametrize(("args", "message"), [((0, 3), "n_a"), ((3, 2.5), "n_b"), ((True, 3), "n_a"),
                                               ((3, 3, [2, 2]), "add up to n = 3"), ((3, 3, [3, 0]), "sizes >= 1")])
def test_floor_errors(args, message):
    with pytest.raises(ValueError, match=message):
        kw_floor(*args)


# ---------------------------------------------------------------------------------------------------------
# z
# ---------------------------------------------------------------------------------------------------------


def test_z_of_p():
    assert z_of_p(0.05) == pytest.approx(1.959964, abs=1e-6)
    assert z_of_p(0.05, -3.0) == pytest.approx(-1.959964, abs=1e-6)
    assert z_of_p(1.0) == 0.0
    assert z_of_p(0.3, 0.0) == 0.0
    assert math.copysign(1.0, z_of_p(1.0, -1.0)) == 1.0  # no -0
    assert z_of_p(5.62e-63) == pytest.approx(16.75, abs=0.01)  # finite where 1 - p/2 rounds to 1
    for p in (0.2, 1e-5, 1e-40):
        assert 2 * stats.norm.sf(z_of_p(p)) == pytest.approx(p, rel=1e-9)


@pytest.mark.parametrize("p", [0.0, -0.1, 1.5, float("nan")])
def test_z_of_p_refuses_a_p_outside_0_1(p):
    with pytest.raises(ValueError, match="p must be in"):
        z_of_p(p)


# ---------------------------------------------------------------------------------------------------------
# A12 and its interval
# ---------------------------------------------------------------------------------------------------------


def test_bootstrap_streams_are_named_by_what_they_are_for():
    first = bootstrap_stream("n_occ", "EDQD-R", "EDQD-M1").integers(0, 2**62, 4)
    assert np.array_equal(first, bootstrap_stream("n_occ", "EDQD-R", "EDQD-M1").integers(0, 2**62, 4))
    others = [bootstrap_stream("n_occ", "EDQD-M1", "EDQD-R"), bootstrap_stream("swarm_map_precision", "EDQD-R",
              "EDQD-M1"), *(stream(BOOTSTRAP_SEED, p) for p in PURPOSES)]
    for g in others:
        assert not np.array_equal(first, g.integers(0, 2**62, 4))


def test_a12_interval_is_reproducible_and_holds_the_estimate():
    rng = np.random.default_rng(3)
    a, b = np.round(rng.normal(88, 3, 30)), np.round(rng.normal(90, 3, 30))
    got = a12_interval(a, b, bootstrap_stream("n_occ", "x", "y"))
    assert got == a12_interval(a, b, bootstrap_stream("n_occ", "x", "y"))
    a12, lo, hi = got
    assert a12 == pytest.approx(compare_pair(a, b).a12)  # the chain's A12 (Mann-Whitney U), ties included
    assert 0 <= lo < a12 < hi <= 1
    assert got != a12_interval(a, b, bootstrap_stream("n_occ", "y", "x"))  # another stream, other resamples


def test_a12_interval_of_a_null_effect_holds_one_half_and_narrows_with_n():
    rng = np.random.default_rng(8)
    widths = []
    for n in (20, 200):
        a, b = rng.normal(0, 1, n), rng.normal(0, 1, n)
        _, lo, hi = a12_interval(a, b, bootstrap_stream("t", str(n), ""))
        assert lo < 0.5 < hi
        widths.append(hi - lo)
    assert widths[1] < widths[0] / 2  # about 1/sqrt(10) as wide


def test_a12_interval_of_separated_samples_is_the_point():
    assert a12_interval([1, 2, 3], [4, 5, 6], bootstrap_stream("t", "a", "b")) == (0.0, 0.0, 0.0)
    assert a12_interval([9, 8], [4, 5, 6], bootstrap_stream("t", "a", "b")) == (1.0, 1.0, 1.0)


def test_a12_interval_needs_two_values_each():
    with pytest.raises(ValueError, match="n >= 2"):
        a12_interval([1.0], [2.0, 3.0], bootstrap_stream("t", "a", "b"))


# ---------------------------------------------------------------------------------------------------------
# the table
# ---------------------------------------------------------------------------------------------------------


def _metrics(values: dict[str, np.ndarray], column: str) -> pd.DataFrame:
    rows = [{"treatment": t, "seed": s, column: float(v)} for t, vs in values.items() for s, v in enumerate(vs)]
    return pd.DataFrame(rows)


def _with_p(table: pd.DataFrame, pair: tuple[str, str], p: float) -> pd.DataFrame:
    out = table.copy()
    out.loc[(out["treatment_a"] == pair[0]) & (out["treatment_b"] == pair[1]), "p"] = p
    return out


def test_z_comparison_of_table_5_edqd_r_vs_m1():
    rng = np.random.default_rng(1)
    t4 = ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3"]
    values = {t: rng.normal(0.49 + 0.02 * i, 0.015, 30) for i, t in enumerate(t4)}
    metrics = _metrics(values, "swarm_map_precision")
    long = metrics.rename(columns={"swarm_map_precision": "value"})[["treatment", "value"]]
    st = _with_p(pairwise_table(long, order=t4), ("EDQD-R", "EDQD-M1"), 2.05e-10)  # ours in the record
    zt = z_comparison(metrics, {"swarm_map_precision": st}, [*t4, "mEDEA-fps"])
    assert list(zt.columns) == list(Z_COLUMNS)
    assert len(zt) == len(SWARM_P) == 6
    r = zt.iloc[0]
    assert (r["treatment_a"], r["treatment_b"], r["paper_direction"], r["paper_p"]) == ("EDQD-R", "EDQD-M1", "=",
                                                                                       0.263)
    assert r["our_direction"] == "<"
    assert r["paper_sign"] == "ours"  # "=" has no side: it takes ours
    assert r["paper_z"] == pytest.approx(-1.119, abs=1e-3)
    assert r["our_z"] == pytest.approx(-6.36, abs=0.01)
    assert r["dz_sqrt2"] == pytest.approx((-6.357 + 1.119) / math.sqrt(2), abs=0.01)  # -3.7 (issue 33)
    assert r["p_dz"] == pytest.approx(2 * stats.norm.sf(abs(r["dz_sqrt2"])))
    assert not r["paper_at_floor"]
    assert r["a12"] == pytest.approx(compare_pair(values["EDQD-R"], values["EDQD-M1"]).a12)
    assert r["a12_low"] <= r["a12"] <= r["a12_high"]
    assert (r["n_a"], r["n_b"]) == (30, 30)


def test_z_comparison_flags_floors_and_gives_no_difference_there():
    five = ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps"]
    rng = np.random.default_rng(2)
    values = {t: np.round(rng.normal(88, 4, 30)) for t in five[:4]}
    values["mEDEA-fps"] = np.round(rng.normal(50, 2, 30))  # below every EDQD run: Kruskal-Wallis at its floor
    metrics = _metrics(values, "n_occ")
    st = pairwise_table(metrics.rename(columns={"n_occ": "value"})[["treatment", "value"]], order=five)
    zt = z_comparison(metrics, {"n_occ": st}, five).set_index(["treatment_a", "treatment_b"])
    assert len(zt) == len(UNIQ_B)
    r = zt.loc[("EDQD-R", "mEDEA-fps")]
    assert r["paper_p"] == 1.28e-11
    assert r["paper_at_floor"]
    assert r["paper_floor"] == kw_floor(31, 31)
    if r["our_test"] == "kruskal":
        assert r["our_floor"] == kw_floor_of(values["EDQD-R"], values["mEDEA-fps"])
        assert r["our_at_floor"]
    assert math.isnan(r["dz_sqrt2"])
    assert math.isnan(r["p_dz"])
    assert (r["a12"], r["a12_low"], r["a12_high"]) == (1.0, 1.0, 1.0)
    free = zt.loc[("EDQD-R", "EDQD-M1")]  # the paper's 9.21e-06 is far from any floor
    assert not free["paper_at_floor"]
    assert free["dz_sqrt2"] == pytest.approx((free["our_z"] - free["paper_z"]) / math.sqrt(2))
    assert free["paper_z"] == pytest.approx(-z_of_p(9.21e-06))  # "<": negative


def test_z_comparison_floor_only_after_kruskal_wallis():
    t4 = ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3"]
    rng = np.random.default_rng(4)
    values = {t: rng.normal(0.2 + 0.1 * i, 0.01, 30) for i, t in enumerate(t4)}  # normal: Welch or ANOVA
    metrics = _metrics(values, "localmap_precision")
    st = pairwise_table(metrics.rename(columns={"localmap_precision": "value"})[["treatment", "value"]], order=t4)
    zt = z_comparison(metrics, {"localmap_precision": st}, t4)
    parametric = zt[zt["our_test"] != "kruskal"]
    assert len(parametric) > 0
    assert parametric["our_floor"].isna().all()
    assert not parametric["our_at_floor"].any()
    # the paper's repeated 1.34e-11 is at its floor, 2.48e-10 and 1.35e-09 are not
    assert list(zt["paper_at_floor"]) == [False, True, True, False, True, True]


def test_a_pair_with_no_side_in_either_study_keeps_the_papers_size():
    t4 = ["EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3"]
    same = np.array([0.5, 0.6, 0.7, 0.8])
    metrics = _metrics({t: same for t in t4}, "swarm_map_precision")  # every pair: A12 = 1/2, p = 1
    st = pairwise_table(metrics.rename(columns={"swarm_map_precision": "value"})[["treatment", "value"]], order=t4)
    r = z_comparison(metrics, {"swarm_map_precision": st}, t4).iloc[0]  # the paper: EDQD-R = EDQD-M1, p = 0.263
    assert (r["paper_direction"], r["our_z"], r["a12"]) == ("=", 0.0, 0.5)
    assert r["paper_z"] == pytest.approx(z_of_p(0.263))
    assert r["dz_sqrt2"] == pytest.approx(-z_of_p(0.263) / math.sqrt(2))
