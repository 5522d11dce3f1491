"""The robustness experiment's results (edqd.analysis.robustness_results): each metric on hand-made curves,
the verdict rule, the generated summary and the figures."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import robustness_results


# ------------------------------------------------------------------------------------------------- metrics
@pytest.mark.parametrize(("curve", "target", "expected"), [
    ([1.0, 2.0, 3.0], 5.0, (3, False)),  # never reached: censored at K
    ([6.0, 2.0, 3.0], 5.0, (0, True)),  # reached at once
    ([1.0, 4.0, 5.0, 9.0], 5.0, (2, True)),  # exactly the target counts
    ([np.nan, 1.0, 7.0], 5.0, (2, True)),  # no active robot is not a recovery
    ([np.nan, np.nan], 0.0, (2, False)),
])
def test_recovery_generations_on_hand_made_curves(curve, target, expected):
    assert robustness_results.recovery_generations(curve, target) == expected


def test_fitness_auc_is_the_mean_relative_to_the_baseline():
    assert robustness_results.fitness_auc([5.0, 5.0, 5.0], 5.0) == 1.0
    assert robustness_results.fitness_auc([0.0, 5.0, 10.0], 10.0) == pytest.approx(0.5)
    assert robustness_results.fitness_auc([np.nan, 4.0], 4.0) == pytest.approx(0.5)  # no active robot: no fitness
    assert np.isnan(robustness_results.fitness_auc([1.0], 0.0))
    with pytest.raises(ValueError, match="non-empty 1-D"):
        robustness_results.fitness_auc([], 1.0)


def test_run_metrics_from_hand_made_files():
    hist = pd.DataFrame({"generation": range(6), "mean_fitness": [1.0, 1.0, 10.0, 10.0, 12.0, 8.0]})
    ada = pd.DataFrame({"since_change": [0, 1, 2, 3], "mean_fitness": [3.0, 6.0, 9.0, 9.5]})
    lib = pd.DataFrame({"fitness": [2.0, 7.0, 11.0, 4.0]})
    m = robustness_results.run_metrics(hist, ada, lib, pre_change_median=5.0, recovery_fraction=0.9, window=4)
    assert m["baseline_fitness"] == 10.0
    assert m["fitness_after_change"] == 3.0
    assert m["relative_fitness_after_change"] == pytest.approx(0.3)
    assert (m["recovery_generations"], m["recovered"]) == (2, True)
    assert m["fitness_auc"] == pytest.approx((3 + 6 + 9 + 9.5) / 40)
    assert (m["library_size"], m["library_best_fitness"], m["library_median_fitness"]) == (4, 11.0, 5.5)
    assert m["library_above_median"] == 2
    assert m["horizon"] == 4
    m2 = robustness_results.run_metrics(hist, ada, lib, 5.0, 1.0, 1)  # baseline 8: 9.0 >= 8 at k = 2
    assert (m2["recovery_generations"], m2["recovered"]) == (2, True)
    with pytest.raises(ValueError, match="recovery_fraction"):
        robustness_results.run_metrics(hist, ada, lib, 5.0, 0.0, 2)


def test_relative_levels_of_the_best_robot_and_the_top_10_percent_and_a_collapsed_lifetime_kept():
    hist = pd.DataFrame({"generation": range(4), "mean_fitness": [1.0, 1.0, 10.0, 10.0],
                         "max_fitness": [2.0, 2.0, 20.0, 30.0]})
    ada = pd.DataFrame({"since_change": [0, 1, 2], "mean_fitness": [np.nan, 5.0, 10.0],
                        "best_fitness": [0.0, 25.0, 50.0], "top10_fitness": [0.0, 12.0, 24.0]})
    lib = pd.DataFrame({"fitness": [2.0, 45.0]})
    m = robustness_results.run_metrics(hist, ada, lib, 5.0, 0.9, 2, before={"top10_fitness": 18.0,
                                                                            "best_fitness": 30.0})
    assert m["best_relative_auc"] == pytest.approx(25.0 / 25.0)  # mean 25 over a baseline of (20 + 30) / 2
    assert m["top10_relative_auc"] == pytest.approx(12.0 / 18.0)
    assert m["library_best_relative"] == pytest.approx(1.5)
    assert m["collapsed_lifetimes"] == 1
    assert m["fitness_after_change"] == 0.0  # not NaN: the run stays in every test
    assert m["relative_fitness_after_change"] == 0.0
    assert np.isnan(robustness_results.run_metrics(hist, ada, lib, 5.0, 0.9, 2)["top10_relative_auc"])  # no before


def test_swarm_levels_count_every_robot_and_a_lifetime_with_none_active_is_zero():
    from edqd.robustness import swarm_levels

    fit = np.arange(20, dtype=float)  # robots 0..19, fitness = index
    act = np.ones(20, bool)
    act[19] = False  # the best robot is inactive: it counts 0
    lv = swarm_levels(fit, act)
    assert lv["best_fitness"] == 18.0
    assert lv["top10_fitness"] == pytest.approx((18 + 17) / 2)  # ceil(0.1 x 20) = 2 robots
    assert lv["mean_fitness"] == pytest.approx(np.mean(np.arange(19)))
    none = swarm_levels(fit, np.zeros(20, bool))
    assert (none["best_fitness"], none["top10_fitness"], none["active"]) == (0.0, 0.0, 0)
    assert np.isnan(none["mean_fitness"])
    assert swarm_levels(np.arange(21.0), np.ones(21, bool))["top10_fitness"] == pytest.approx(19.0)  # 3 robots


# ------------------------------------------------------------------------------------------------- verdict
def _metrics(values: dict[str, list[float]], change: str = "green",
             primary: dict[str, list[float]] | None = None) -> pd.DataFrame:
    rows = []
    for t, vs in values.items():
        for s, v in enumerate(vs):
            rows.append({"treatment": t, "seed": s, "change": change, "baseline_fitness": 10.0,
                         "pre_change_median_fitness": 9.0, "fitness_after_change": v,
                         "relative_fitness_after_change": v / 10, "recovery_generations": 20 - v,
                         "recovered": v > 5, "fitness_auc": v / 10, "baseline_best": 20.0,
                         "best_relative_auc": v / 20, "baseline_top10": 15.0,
                         "top10_relative_auc": primary[t][s] if primary else v / 15,
                         "collapsed_lifetimes": 0, "library_size": 50,
                         "library_best_fitness": 2 * v, "library_best_relative": v / 5,
                         "library_median_fitness": v, "library_above_median": 3, "horizon": 20})
    return pd.DataFrame(rows)


SETTINGS = {"recovery_fraction": 0.9, "alpha": 0.05, "treatments": ["EDQD-M3", "mEDEA-fps"]}


def test_verdict_follows_the_stated_rule_and_the_summary_is_built_from_the_numbers():
    rng = np.random.default_rng(1)
    high, low = list(rng.normal(9, 0.5, 10)), list(rng.normal(3, 0.5, 10))
    ts = ["EDQD-M3", "mEDEA-fps"]
    m = _metrics({"EDQD-M3": high, "mEDEA-fps": low})
    stats = robustness_results.robustness_stats(m, ts, 0.05)
    comp = robustness_results.baseline_comparisons(stats)
    # higher fitness, auc and library fitness and a shorter recovery: every metric favours EDQD
    assert (comp["favours"] == "EDQD").all()
    assert len(comp) == len(robustness_results.METRICS)
    assert {"a12_low", "a12_high"} <= set(stats.columns)
    prim = robustness_results.robustness_primary(m, ts, 0.05)
    assert len(prim) == 1
    assert robustness_results.verdict(prim) == "supported"
    text = robustness_results.summary_paragraph(m, stats, SETTINGS)
    assert f"{100 * np.median(high) / 10:.0f}%" in text
    assert f"{100 * np.median(low) / 10:.0f}%" in text
    assert f"{100 * np.median(high) / 15:.0f}% (EDQD-M3)" in text  # the primary metric's medians
    assert "Verdict: supported" in text
    assert "Of the 1 primary comparisons" in text
    assert "1 favour EDQD (EDQD-M3 (green, A12 1.00 [1.00, 1.00]))" in text
    swapped = _metrics({"EDQD-M3": low, "mEDEA-fps": high})
    assert robustness_results.verdict(robustness_results.robustness_primary(swapped, ts, 0.05)) == "contradicted"
    same = _metrics({"EDQD-M3": high, "mEDEA-fps": high})
    assert robustness_results.verdict(robustness_results.robustness_primary(same, ts, 0.05)) == "not supported"
    mixed = pd.concat([m, _metrics({"EDQD-M3": low, "mEDEA-fps": high}, "red")], ignore_index=True)
    s4 = robustness_results.robustness_stats(mixed, ts, 0.05)
    p4 = robustness_results.robustness_primary(mixed, ts, 0.05)
    assert len(p4) == 2
    assert robustness_results.verdict(p4.loc[p4["change"] == "green"]) == "supported"
    assert robustness_results.verdict(p4.loc[p4["change"] == "red"]) == "contradicted"
    html = robustness_results.summary_html(mixed, s4, {**SETTINGS, "move_to_other": False, "generations": 1000,
                                                       "seeds": 10, "robustness_generations": 20,
                                                       "baseline_window": 10})
    for text in ("Verdict: supported", "Verdict: contradicted", "Hypothesis", "green tokens vanish",
                 "red tokens vanish", "Primary metric", "runs with a collapsed lifetime"):
        assert text in html


def test_the_verdict_reads_the_primary_metric_only_with_holm_over_both_changes():
    """Every other metric favours mEDEA-fps; the primary, by a margin that survives Holm over 2, favours EDQD."""
    rng = np.random.default_rng(3)
    ts = ["EDQD-M3", "mEDEA-fps"]
    up, down = list(rng.normal(3, 0.5, 10)), list(rng.normal(9, 0.5, 10))
    prim = {"EDQD-M3": list(rng.normal(2, 0.1, 10)), "mEDEA-fps": list(rng.normal(1, 0.1, 10))}
    m = pd.concat([_metrics({"EDQD-M3": up, "mEDEA-fps": down}, c, prim) for c in ("green", "red")],
                  ignore_index=True)
    comp = robustness_results.baseline_comparisons(robustness_results.robustness_stats(m, ts, 0.05))
    assert (comp.loc[comp["metric"] != "top10_relative_auc", "favours"] == "mEDEA-fps").all()
    prim_t = robustness_results.robustness_primary(m, ts, 0.05)
    assert list(prim_t["metric"]) == ["top10_relative_auc"] * 2
    np.testing.assert_allclose(prim_t["p_holm"], np.minimum(1, 2 * prim_t["p"].min()))  # Holm over both rows
    assert (prim_t["favours"] == "EDQD").all()


def test_figures_are_written(tmp_path):
    m = _metrics({"EDQD-M3": [1.0, 2.0, 3.0, 4.0, 5.0], "mEDEA-fps": [2.0, 2.0, 3.0, 3.0, 6.0]})
    curves = pd.DataFrame({"treatment": "EDQD-M3", "seed": np.repeat([0, 1], 6), "change": "green",
                           "since_change": np.tile(np.arange(-3, 3), 2), "mean_fitness": np.arange(12.0)})
    paths = [tmp_path / f"{f}.png" for f in robustness_results.FIGURES] + [tmp_path / "recovery_survival.pdf"]
    robustness_results.write_figures(m, curves, ["EDQD-M3", "mEDEA-fps"], paths, dpi=50)
    assert all(p.stat().st_size > 1000 for p in paths)
    with pytest.raises(ValueError, match="allowed"):
        robustness_results.write_figures(m, curves, ["EDQD-M3"], [tmp_path / "nope.png"])


def test_not_recovered_counts_a_run_from_its_recovery_on_and_keeps_censored_runs():
    m = pd.DataFrame({"change": "green", "treatment": "EDQD-M3", "seed": [0, 1, 2],
                      "recovery_generations": [0, 3, 5], "recovered": [True, True, False]})
    c = robustness_results.not_recovered(m, horizon=5)
    assert list(c["generation"]) == [0, 1, 2, 3, 4, 5]
    np.testing.assert_allclose(c["not_recovered"], [2 / 3, 2 / 3, 2 / 3, 1 / 3, 1 / 3, 1 / 3])
    assert set(c["runs"]) == {3}
    # a run recovered exactly at K is recovered at K; a censored one at K is not
    m2 = m.assign(recovered=[False, False, True])
    np.testing.assert_allclose(robustness_results.not_recovered(m2, horizon=5)["not_recovered"], [1, 1, 1, 1, 1, 2 / 3])
