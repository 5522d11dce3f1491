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


# ------------------------------------------------------------------------------------------------- verdict
def _metrics(values: dict[str, list[float]], change: str = "green") -> pd.DataFrame:
    rows = []
    for t, vs in values.items():
        for s, v in enumerate(vs):
            rows.append({"treatment": t, "seed": s, "change": change, "baseline_fitness": 10.0,
                         "pre_change_median_fitness": 9.0, "fitness_after_change": v,
                         "relative_fitness_after_change": v / 10, "recovery_generations": 20 - v,
                         "recovered": v > 5, "fitness_auc": v / 10, "library_size": 50,
                         "library_best_fitness": 2 * v, "library_median_fitness": v, "library_above_median": 3,
                         "horizon": 20})
    return pd.DataFrame(rows)


def test_verdict_follows_the_stated_rule_and_the_summary_is_built_from_the_numbers():
    rng = np.random.default_rng(1)
    high, low = list(rng.normal(9, 0.5, 10)), list(rng.normal(3, 0.5, 10))
    m = _metrics({"EDQD-M3": high, "mEDEA-fps": low})
    stats = robustness_results.robustness_stats(m, ["EDQD-M3", "mEDEA-fps"], 0.05)
    comp = robustness_results.baseline_comparisons(stats)
    # higher fitness, auc and library fitness and a shorter recovery: every metric favours EDQD
    assert (comp["favours"] == "EDQD").all()
    assert len(comp) == 4
    assert robustness_results.verdict(comp) == "supported"
    text = robustness_results.summary_paragraph(m, stats, {"recovery_fraction": 0.9, "alpha": 0.05})
    assert f"{100 * np.median(high) / 10:.0f}%" in text
    assert f"{100 * np.median(low) / 10:.0f}%" in text
    assert "4 favour EDQD significantly" in text
    assert "the hypothesis is supported" in text
    swapped = _metrics({"EDQD-M3": low, "mEDEA-fps": high})
    s2 = robustness_results.robustness_stats(swapped, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert robustness_results.verdict(robustness_results.baseline_comparisons(s2)) == "contradicted"
    same = _metrics({"EDQD-M3": high, "mEDEA-fps": high})
    s3 = robustness_results.robustness_stats(same, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert robustness_results.verdict(robustness_results.baseline_comparisons(s3)) == "not supported"
    mixed = pd.concat([m, _metrics({"EDQD-M3": low, "mEDEA-fps": high}, "red")], ignore_index=True)
    s4 = robustness_results.robustness_stats(mixed, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert robustness_results.verdict(robustness_results.baseline_comparisons(s4)) == "mixed"
    html = robustness_results.summary_html(mixed, s4, {"recovery_fraction": 0.9, "alpha": 0.05, "move_to_other": False,
                                      "generations": 1000, "seeds": 10, "robustness_generations": 20,
                                      "baseline_window": 10})
    for text in ("the hypothesis is mixed", "Hypothesis", "green tokens vanish", "red tokens vanish"):
        assert text in html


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
