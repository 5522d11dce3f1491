"""The authors' arm beside ours (edqd.analysis._authors_arm): hand-made tables of both arms."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from edqd.analysis import AUTHORS_METRIC_COLUMNS, a12_difference_interval, arm_page, arm_pairs, arm_runs, implied_a12
from edqd.analysis._compare import bootstrap_stream, kw_floor
from edqd.analysis._names import is_edqd

TREATMENTS = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")


def arm_table(n: int, shift: dict[str, float], rng: np.random.Generator) -> pd.DataFrame:
    """N runs per treatment in AUTHORS_METRIC_COLUMNS: n_occ around 80 + shift, precision around 0.5 + shift/100."""
    rows = []
    for t in TREATMENTS:
        for s in range(n):
            e = is_edqd(t)
            d = shift.get(t, 0.0)
            rows.append({"treatment": t, "seed": s, "n_occ_eog": float(round(80 + d + rng.normal(0, 3))),
                         "n_occ_end": float(round(81 + d + rng.normal(0, 3))),
                         "swarm_map_coverage_elite": 150 + rng.normal(0, 5) if e else math.nan,
                         "swarm_map_qd_score_elite": 1000 + rng.normal(0, 20) if e else math.nan,
                         "swarm_map_precision_elite": 0.5 + d / 100 + rng.normal(0, 0.02) if e else math.nan,
                         "expressed_precision_elite": math.nan if e else 0.3 + rng.normal(0, 0.02)})
    return pd.DataFrame(rows, columns=list(AUTHORS_METRIC_COLUMNS))


def test_implied_a12_inverts_the_normal_approximation_and_reaches_the_bounds_at_the_floor():
    # a p from A12 = 0.8 at 31 vs 31 (z from U's normal approximation) gives A12 = 0.8 back
    n = 31
    z = (0.8 - 0.5) / math.sqrt((2 * n + 1) / (12 * n * n))
    p = 2 * stats.norm.sf(z)
    assert implied_a12(p, n, n, ">") == pytest.approx((0.8, 0.3))
    assert implied_a12(p, n, n, "<") == pytest.approx((0.2, 0.3))
    a12, dist = implied_a12(p, n, n, "=")
    assert math.isnan(a12)
    assert dist == pytest.approx(0.3)
    # the untied floor of 31 vs 31 is complete separation: A12 = 1 (clipped, never beyond)
    assert implied_a12(kw_floor(n, n), n, n, ">")[0] == pytest.approx(1.0, abs=2e-3)
    assert implied_a12(1e-300, n, n, ">")[0] == 1.0
    assert implied_a12(1.0, n, n, "<") == (0.5, 0.0)


def test_arm_runs_finds_a_shifted_treatment_and_only_that_one():
    ours = arm_table(10, {"EDQD-M1": 12.0}, np.random.default_rng(1))
    authors = arm_table(10, {}, np.random.default_rng(2))
    t = arm_runs(ours, authors)
    # one row per measure and treatment that has it: both n_occ 5 each, the EDQD-only three 4 each, expressed 1
    assert len(t) == 2 * 5 + 3 * 4 + 1
    assert set(t.loc[t["measure"] == "expressed_precision_elite", "treatment"]) == {"mEDEA-fps"}
    row = t.set_index(["measure", "treatment"])
    m1 = row.loc[("n_occ_eog", "EDQD-M1")]
    assert m1["a12"] > 0.9
    assert m1["a12_low"] <= m1["a12"] <= m1["a12_high"]
    assert m1["significant_holm"]
    assert row.loc[("swarm_map_precision_elite", "EDQD-M1")]["significant_holm"]
    others = t.loc[t["treatment"] != "EDQD-M1"]
    assert not others["significant_holm"].any()
    # Holm over exactly the table's rows: each adjusted p is at least the raw one, the largest at most 1
    assert (t["p_holm"] >= t["p"] - 1e-12).all()
    assert (t["p_holm"] <= 1).all()
    assert row.loc[("n_occ_eog", "EDQD-R")]["paper_median"] == 87  # Table 3's median beside n_occ
    assert math.isnan(row.loc[("swarm_map_precision_elite", "EDQD-R")]["paper_median"])
    # the medians are each arm's own
    sub = ours.loc[ours["treatment"] == "EDQD-M1", "n_occ_eog"]
    assert m1["median_ours"] == sub.median()
    assert m1["n_ours"] == 10
    assert m1["n_authors"] == 10


def test_arm_tables_refuse_arms_of_different_n_or_treatments():
    ours = arm_table(10, {}, np.random.default_rng(1))
    authors = arm_table(10, {}, np.random.default_rng(2))
    with pytest.raises(ValueError, match="EDQD-R: 9 runs of ours against 10 of the authors' code"):
        arm_runs(ours.drop(index=0), authors)
    with pytest.raises(ValueError, match="different treatments"):
        arm_pairs(ours.loc[ours["treatment"] != "mEDEA-fps"], authors)
    with pytest.raises(ValueError, match="lacks the column"):
        arm_runs(ours.drop(columns=["n_occ_eog"]), authors)


def test_arm_pairs_puts_an_effect_that_only_ours_has_in_the_difference():
    # ours: EDQD-R far below EDQD-M1 on precision; the authors' code: no difference
    ours = arm_table(10, {"EDQD-R": -8.0}, np.random.default_rng(3))
    authors = arm_table(10, {}, np.random.default_rng(4))
    t = arm_pairs(ours, authors)
    assert set(t["comparison"]) == {"n_occ", "swarm_map_precision"}
    assert len(t) == 2 * 10 + 6  # Table 2 under both normalisers and 5; Table 4 cannot be filled from the logs
    assert set(t.loc[t["comparison"] == "n_occ", "measure"]) == {"n_occ_eog", "n_occ_end"}
    r = t.set_index(["measure", "treatment_a", "treatment_b"]).loc[("swarm_map_precision_elite", "EDQD-R", "EDQD-M1")]
    assert r["ours_direction"] == "<"
    assert r["ours_a12"] < 0.1
    assert r["authors_direction"] == "="
    assert 0.15 < r["authors_a12"] < 0.85
    assert r["a12_difference"] == pytest.approx(r["ours_a12"] - r["authors_a12"])
    assert r["difference_low"] <= r["a12_difference"] <= r["difference_high"] < 0
    assert r["paper_direction"] == "="
    assert math.isnan(r["paper_a12"])
    assert 0 < r["paper_a12_distance"] < 0.15
    q = t.set_index(["measure", "treatment_a", "treatment_b"]).loc[("n_occ_eog", "EDQD-R", "mEDEA-fps")]
    assert q["paper_a12"] == pytest.approx(1.0, abs=2e-3)  # the paper's p is at the 31 vs 31 floor
    assert (t["n"] == 10).all()


def test_a12_difference_interval_is_a_point_where_both_pairs_are_separated_and_reproducible():
    a, b = np.arange(5.0), np.arange(5.0) + 10
    assert a12_difference_interval(a, b, b, a, bootstrap_stream("x", "a", "b")) == (-1.0, -1.0, -1.0)
    rng = np.random.default_rng(0)
    x, y, u, v = (rng.normal(m, 1, 8) for m in (0, 0.5, 0, 0))
    one = a12_difference_interval(x, y, u, v, bootstrap_stream("x", "a", "b"))
    two = a12_difference_interval(x, y, u, v, bootstrap_stream("x", "a", "b"))
    assert one == two
    assert one[1] < one[0] < one[2]
    with pytest.raises(ValueError, match="n >= 2"):
        a12_difference_interval(x[:1], y, u, v, bootstrap_stream("x", "a", "b"))


def test_arm_page_shows_every_row():
    ours = arm_table(4, {}, np.random.default_rng(5))
    authors = arm_table(4, {}, np.random.default_rng(6))
    runs, pairs = arm_runs(ours, authors), arm_pairs(ours, authors)
    page = arm_page(runs, pairs)
    assert page.count("<tr><td>") == len(runs) + len(pairs)
    assert "seeds 0..3" in page
    assert "0.5 &plusmn;" in page


def test_the_arm_tables_are_the_same_bytes_for_the_same_runs():
    ours = arm_table(5, {"EDQD-R": -3.0}, np.random.default_rng(7))
    authors = arm_table(5, {}, np.random.default_rng(8))
    first = arm_runs(ours, authors).to_csv(index=False), arm_pairs(ours, authors).to_csv(index=False)
    again = arm_runs(ours, authors).to_csv(index=False), arm_pairs(ours, authors).to_csv(index=False)
    assert first == again
