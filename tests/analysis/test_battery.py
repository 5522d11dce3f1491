"""The battery's metrics, tests, verdicts, summary and figures (edqd.analysis.battery_results), on hand-made numbers and
on a few tiny runs end to end through the command."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import battery_results
from edqd.cli import main

TWO = ["EDQD-M3", "mEDEA-fps"]


# ------------------------------------------------------------------------------------------------- metrics
@pytest.mark.parametrize(("curve", "target", "expected"), [
    ([1.0, 2.0, 3.0], 5.0, (3, False)),  # never reached: censored at K
    ([6.0, 2.0, 3.0], 5.0, (0, True)),  # reached at once
    ([1.0, 4.0, 5.0, 9.0], 5.0, (2, True)),  # exactly the target counts
    ([np.nan, 1.0, 7.0], 5.0, (2, True)),  # no active robot is not a recovery
    ([np.nan, np.nan], 0.0, (2, False)),
])
def test_recovery_generations_on_hand_made_curves(curve, target, expected):
    assert battery_results.recovery_generations(curve, target) == expected


def test_relative_level_counts_a_collapsed_lifetime_as_zero_and_needs_a_level_before():
    assert battery_results.relative_level([np.nan, 5.0, 10.0], 5.0) == pytest.approx(1.0)
    assert np.isnan(battery_results.relative_level([1.0], 0.0))
    with pytest.raises(ValueError, match="non-empty 1-D"):
        battery_results.relative_level([], 1.0)


@pytest.mark.parametrize(("favours", "expected"), [
    (["EDQD", ""], "supported"), (["mEDEA-fps", ""], "contradicted"), (["EDQD", "mEDEA-fps"], "mixed"),
    (["", ""], "not supported"),
])
def test_the_verdict_rule(favours, expected):
    assert battery_results.verdict(pd.DataFrame({"favours": favours})) == expected


def test_the_reference_is_the_best_window_mean_of_any_curve():
    assert battery_results.best_window_mean([1.0, 5.0, 3.0, 9.0, 1.0], 2) == 6.0
    assert battery_results.best_window_mean([1.0, 5.0], 10) == 3.0  # a window longer than the curve: all of it
    assert battery_results.best_window_mean([np.nan, 4.0], 1) == 4.0  # no active robot counts as 0
    assert battery_results.reference([np.array([1.0, 2.0, 3.0]), np.array([4.0, 0.0, 0.0])], 2) == 2.5


def test_curve_metrics_against_the_reference():
    m = battery_results.curve_metrics(np.array([2.0, 6.0, 9.0, 10.0]), ref=10.0, recovery_fraction=0.9, window=2)
    assert m["fraction_after_change"] == pytest.approx(0.2)
    assert (m["recovery_generations"], m["recovered"]) == (2, True)
    assert m["auc"] == pytest.approx(27 / 40)
    assert m["final_fraction"] == pytest.approx(0.95)
    never = battery_results.curve_metrics(np.array([1.0, 2.0]), 10.0, 0.9, 10)
    assert (never["recovery_generations"], never["recovered"]) == (2, False)  # censored at K
    with pytest.raises(ValueError, match=r"recovery_fraction: got 0.0, allowed: a number in \(0, 1\]"):
        battery_results.curve_metrics(np.array([1.0]), 1.0, 0.0, 1)


def test_a_lifetime_with_no_active_robot_counts_zero_and_keeps_the_run():
    """A collapsed first lifetime (NaN mean) was NaN in fraction_after_change and dropped the run (issue 34)."""
    m = battery_results.curve_metrics(np.array([np.nan, 5.0]), ref=10.0, recovery_fraction=0.5, window=1)
    assert m["fraction_after_change"] == 0.0
    assert m["auc"] == pytest.approx(0.25)
    assert (m["recovery_generations"], m["recovered"]) == (1, True)  # the NaN lifetime is not a recovery


def test_library_coverage_and_qd_score_count_each_cell_once_at_its_best():
    cov, qd = battery_results.library_coverage_qd(np.array([3, 3, 7, 9, 9, 9]), np.array([1.0, 4.0, 0.0, 2, 5, 3]))
    assert (cov, qd) == (3, 4.0 + 0.0 + 5.0)
    assert battery_results.library_coverage_qd(np.array([], int), np.array([])) == (0, 0.0)


def test_ties_at_the_best_share_the_credit_for_the_expected_cells():
    """argmax would give the lowest flat cell (here 0, in the mask) the whole credit; the split gives 1/3."""
    mask = np.zeros((2, 2), bool)
    mask[0, 0] = True  # flat cell 0
    fit = np.array([7.0, 7.0, 3.0, 7.0])
    cells = np.array([0, 1, 0, 3])
    assert battery_results.winner_credit(fit, cells, mask) == (pytest.approx(1 / 3), 3)
    assert battery_results.winner_credit(np.array([1.0, 9.0]), np.array([0, 1]), mask) == (0.0, 1)
    assert battery_results.winner_credit(fit, cells, None) == (None, 3)  # scarcity: no cells expected


def test_the_deploy_gain_is_compared_with_the_same_runs_gain_under_scarcity():
    m = pd.DataFrame({"treatment": ["EDQD-M3"] * 4 + ["mEDEA-fps"] * 2,
                      "seed": [0, 1, 0, 1, 0, 0],
                      "change": ["poison-green", "poison-green", "scarcity", "scarcity", "poison-green", "relocate"],
                      "deploy_gain_relative": [0.5, 0.2, 0.1, 0.3, 0.4, 0.2]})
    did = battery_results.difference_in_differences(m)
    np.testing.assert_allclose(did[:2], [0.4, -0.1])  # each seed against its own scarcity row
    assert did[2:4].isna().all()  # the control itself
    assert did[4:].isna().all()  # no scarcity row for that run: no difference
    # a gain as large under the control as under the change is no gain of the change
    same = m.assign(deploy_gain_relative=[0.3, 0.3, 0.3, 0.3, 0.0, 0.0])
    np.testing.assert_allclose(battery_results.difference_in_differences(same)[:2], [0.0, 0.0])


# ------------------------------------------------------------------------------------------------- verdicts
def _metrics(values: dict[str, list[float]], change: str, primary: dict[str, list[float]] | None = None,
             ) -> pd.DataFrame:
    """Every metric v-based (higher v better, recovery shorter), the primary one from ``primary`` where given."""
    rows = []
    for t, vs in values.items():
        for s, v in enumerate(vs):
            row = {c: v / 10 for c in battery_results.RUN_COLUMNS}
            row.update({"treatment": t, "seed": s, "change": change, "kind": change.split("-")[0],
                        "reference": 10.0, "baseline_fitness": 12.0, "recovery_generations": 20 - v,
                        "recovered": v > 5, "deployed_recovered": True, "winner_cell": 3, "winner_ratio_bin": 0,
                        "winner_distance_bin": 3, "winner_ties": 1, "winner_expected": float(s % 2 == 0),
                        "library_expected_share": 0.4, "library_best_expected": 2 * v, "library_best_other": v,
                        "collapsed_lifetimes": int(s == 0), "horizon": 20, "library_coverage_after": 10 * v})
            if primary is not None:
                row["top10_relative_auc"] = primary[t][s]
            rows.append(row)
    return pd.DataFrame(rows)


SETTINGS = {"recovery_fraction": 0.9, "alpha": 0.05, "treatments": ["EDQD-M2", "EDQD-M3", "mEDEA-fps"]}


def test_a_verdict_per_change_by_the_stated_rule_and_a_summary_from_the_numbers():
    rng = np.random.default_rng(1)
    high, low = list(rng.normal(9, 0.5, 10)), list(rng.normal(3, 0.5, 10))
    m = pd.concat([_metrics({"EDQD-M3": high, "mEDEA-fps": low}, "poison-green"),
                   _metrics({"EDQD-M3": low, "mEDEA-fps": high}, "relocate"),
                   _metrics({"EDQD-M3": high, "mEDEA-fps": high}, "scarcity")], ignore_index=True)
    order = ["poison-green", "relocate", "scarcity"]
    stats = battery_results.battery_stats(m, TWO, 0.05, order)
    assert set(stats["metric"]) == set(battery_results.METRICS)
    assert {"p_holm", "significant_holm", "a12", "a12_low", "a12_high", "hedges_g"} <= set(stats.columns)
    assert (stats["a12_low"] <= stats["a12"] + 1e-12).all()
    assert (stats["a12"] <= stats["a12_high"] + 1e-12).all()
    primary = battery_results.primary_family(m, TWO, 0.05, order)
    assert battery_results.verdicts(primary, order) == {"poison-green": "supported", "relocate": "contradicted",
                                                        "scarcity": "not supported"}
    deploy = battery_results.deploy_tests(m, TWO, 0.05, order)
    assert len(deploy) == 6
    assert {"median_did", "p_did", "p_did_holm"} <= set(deploy.columns)
    cells = battery_results.cell_table(m, order)
    assert cells.loc[0, ["change", "treatment", "runs", "winner_expected"]].tolist() == ["poison-green", "EDQD-M3",
                                                                                         10, 5.0]
    settings = {**SETTINGS, "treatments": TWO}
    text = battery_results.summary_paragraph(m, stats, deploy, settings, order)
    assert f"{100 * np.median(high) / 10:.0f}% (EDQD-M3)" in text
    assert "in 5.0/10 runs of EDQD-M3 (ties share the credit; library share 40%)" in text
    assert "cells that collected mostly red tokens" in text
    assert "1 favour EDQD and 0 mEDEA-fps after Holm over all 3 of the battery: supported" in text
    assert "no active robot (kept, counted as 0): 1 (EDQD-M3), 1 (mEDEA-fps)" in text
    assert text.index("poison-green:") < text.index("relocate:") < text.index("scarcity:")
    design = {**settings, "generations": 400, "seeds": 10, "battery_generations": 20, "reference_window": 10}
    page = battery_results.summary_html(m, stats, deploy, design, order)
    for s in ("Hypothesis", "Primary metric of every change", "contradicted", "gain beyond scarcity",
              "The verdicts&#x27; family", "runs with a collapsed lifetime"):
        assert s in page
    assert "maps" not in page.split("Library deployed")[1].split(". ")[0]  # no experiment.json said: nothing
    page = battery_results.summary_html(m, stats, deploy, {**design, "deploy_maps": ["clear", "keep"]}, order)
    assert "best genome, the maps at deployment differing between runs (clear, keep), then evolution" in page
    tests_page = battery_results.stats_html(stats, 0.05, order)
    assert "relocate" in tests_page
    assert "A12 1 [1, 1]" in tests_page  # every comparison shown with its interval (here separated)
    assert "A12 0.5 [0.24, 0.76]" in tests_page


def test_only_the_primary_metric_of_edqd_against_medea_enters_a_verdict_holm_over_every_change():
    """Every other metric favours mEDEA-fps, the primary EDQD: the verdict reads the primary only. EDQD-EDQD pairs
    are left out of the family, and Holm runs over the rows of all changes together (not per change)."""
    rng = np.random.default_rng(2)
    n = 8
    up, down = list(rng.normal(3, 0.5, n)), list(rng.normal(9, 0.5, n))  # v: mEDEA-fps higher everywhere
    # the primary: EDQD-M3 clearly above mEDEA-fps; EDQD-M2 a little (p near 0.05 alone)
    prim = {"EDQD-M3": list(rng.normal(2.0, 0.1, n)), "EDQD-M2": list(rng.normal(1.1, 0.2, n)),
            "mEDEA-fps": list(rng.normal(1.0, 0.2, n))}
    m = pd.concat([_metrics({"EDQD-M2": up, "EDQD-M3": up, "mEDEA-fps": down}, c, prim)
                   for c in ("poison-green", "relocate")], ignore_index=True)
    ts = ["EDQD-M2", "EDQD-M3", "mEDEA-fps"]
    fam = battery_results.primary_family(m, ts, 0.05)
    assert len(fam) == 4  # 2 changes x 2 EDQD variants, no EDQD-EDQD pair
    assert set(fam["metric"]) == {"top10_relative_auc"}
    assert set(fam["baseline"]) == {"mEDEA-fps"}
    from statsmodels.stats.multitest import multipletests

    np.testing.assert_allclose(fam["p_holm"], multipletests(fam["p"], method="holm")[1])
    per_change = multipletests(fam["p"][:2], method="holm")[1]
    assert not np.allclose(fam["p_holm"][:2], per_change)  # not Holm per change
    assert (fam["a12_low"] <= fam["a12"]).all()
    assert (fam["a12"] <= fam["a12_high"]).all()
    assert battery_results.verdicts(fam, ["poison-green", "relocate"]) == {"poison-green": "supported",
                                                                           "relocate": "supported"}
    stats = battery_results.battery_stats(m, ts, 0.05)
    comp = battery_results.baseline_comparisons(stats)
    assert (comp.loc[comp["metric"] == "relative_auc", "favours"] == "mEDEA-fps").all()  # shown, not counted


def test_the_a12_interval_is_drawn_from_a_named_stream_and_holds_the_point():
    from edqd.analysis._compare import a12_interval, bootstrap_stream

    a, b = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [2.5, 3.5, 4.5, 0.5, 1.5, 5.5]
    one = a12_interval(a, b, bootstrap_stream("x", "A", "B"), n_resamples=999)
    assert one == a12_interval(a, b, bootstrap_stream("x", "A", "B"), n_resamples=999)  # the same stream
    assert one != a12_interval(a, b, bootstrap_stream("y", "A", "B"), n_resamples=999)  # another comparison's
    assert one[0] == pytest.approx(21 / 36)
    assert one[1] < one[0] < one[2]
    assert a12_interval([5.0, 6.0], [1.0, 2.0], bootstrap_stream("x", "A", "B")) == (1.0, 1.0, 1.0)  # separated
    with pytest.raises(ValueError, match="n >= 2"):
        a12_interval([1.0], [1.0, 2.0], bootstrap_stream("x", "A", "B"))


# ------------------------------------------------------------------------------------------------- end to end
def test_the_battery_through_the_command_end_to_end(tmp_path):
    from edqd.config import RunConfig
    from edqd.evo import EvoConfig
    from edqd.run import run
    from edqd.sim import SimConfig

    sim = SimConfig(n_robots=20, token_counts=(15, 15), arena_radius=110.0, robot_init_area=(420, 420, 160, 160),
                    token_init_size=(220, 220))
    cfg = RunConfig(sim=sim, evo=EvoConfig(dist_norm_radius=110.0), lifetime=100, generations=3,
                    checkpoint_every=2, log_every=1)
    (tmp_path / "run.json").write_text(json.dumps(cfg.to_dict()))
    changes = ["poison-green", "relocate", "scarcity"]
    exps = []
    for t in TWO:
        for seed in (0, 1, 2):
            d = tmp_path / "runs" / t / str(seed)
            run(cfg, t, seed, d)
            outs = [str(tmp_path / "battery" / c / t / str(seed)) for c in changes]
            assert main(["battery", "--treatment", t, "--seed", str(seed), "--run-dir", str(d), "--change", *changes,
                         "--generations", "3", "--config-json", f"@{tmp_path / 'run.json'}",
                         "--battery-json", json.dumps({"scarcity_counts": [5, 5]}), "--out", *outs]) == 0
            exps += outs
    settings = {"treatments": TWO, "alpha": 0.05, "recovery_fraction": 0.9, "reference_window": 2,
                "baseline_window": 2, "plot_before": 2, "changes": changes, "generations": 3, "seeds": 3}
    out = tmp_path / "out"
    names = [*(f"{t}.csv" for t in ("metrics", "curves", "references", "stats", "deploy", "cells")), "summary.html",
             "tests.html"]
    assert main(["battery-analyse", "--experiments", *exps, "--config-json", json.dumps(settings),
                 "--out", *(str(out / n) for n in names)]) == 0
    m = pd.read_csv(out / "metrics.csv")
    assert len(m) == 18
    assert list(m.columns) == list(battery_results.RUN_COLUMNS)
    refs = pd.read_csv(out / "references.csv").set_index("change")["reference"]
    curves = pd.read_csv(out / "curves.csv")
    for c in changes:
        after = curves.loc[(curves["change"] == c) & (curves["since_change"] >= 0)]
        best = max(battery_results.best_window_mean(g.sort_values("since_change")["mean_fitness"].to_numpy(), 2)
                   for _, g in after.groupby(["treatment", "seed", "arm"]))
        assert refs[c] == pytest.approx(best, rel=1e-5)  # the best of any run, online or deployed
    assert (m["auc"] <= 1 + 1e-9).all()
    assert m["deployed_auc"].notna().all()
    assert m["top10_relative_auc"].notna().all()  # from experiment.json's levels before the change
    assert m["winner_vs_best"].notna().all() or (m["best_after_change"] == 0).any()
    assert m["library_coverage_after"].ge(1).all()
    # the difference in differences: each run's deploy gain minus its own under scarcity
    key = ["treatment", "seed"]
    ctl = m.loc[m["change"] == "scarcity"].set_index(key)["deploy_gain_relative"]
    pg = m.loc[m["change"] == "poison-green"].set_index(key)
    np.testing.assert_allclose(pg["deploy_gain_did"], pg["deploy_gain_relative"] - ctl.reindex(pg.index), rtol=1e-5)
    assert m.loc[m["change"] == "scarcity", "deploy_gain_did"].isna().all()
    deploy = pd.read_csv(out / "deploy.csv")
    assert deploy.loc[deploy["change"] == "poison-green", "n_did"].eq(3).all()
    stats = pd.read_csv(out / "stats.csv")
    assert stats[["a12_low", "a12_high"]].notna().all().all()
    summary = (out / "summary.html").read_text()
    assert "The battery" in summary
    assert "best genome, every robot's maps holding the library as re-evaluated" in summary  # the default
    figs = [str(out / f"{c}.png") for c in changes] + [str(out / "relocate.pdf")]
    assert main(["battery-figures", "--curves", str(out / "curves.csv"), "--references", str(out / "references.csv"),
                 "--config-json", json.dumps({"treatments": TWO, "dpi": 50}), "--out", *figs]) == 0
    assert all((out / f"{c}.png").stat().st_size > 1000 for c in changes)
    assert main(["battery-figures", "--curves", str(out / "curves.csv"), "--references", str(out / "references.csv"),
                 "--out", str(out / "neutral-red.png")]) == 2  # not a change of curves.csv
