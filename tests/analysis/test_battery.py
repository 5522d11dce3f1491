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


# ------------------------------------------------------------------------------------------------- verdicts
def _metrics(values: dict[str, list[float]], change: str) -> pd.DataFrame:
    rows = []
    for t, vs in values.items():
        for s, v in enumerate(vs):
            rows.append({"treatment": t, "seed": s, "change": change, "kind": change.split("-")[0],
                         "reference": 10.0, "baseline_fitness": 12.0, "fitness_after_change": v,
                         "relative_fitness_after_change": v / 12, "fraction_after_change": v / 10,
                         "recovery_generations": 20 - v, "recovered": v > 5, "auc": v / 10, "final_fraction": v / 10,
                         "library_size": 50, "library_best_fitness": 2 * v, "library_best_fraction": v / 5,
                         "deployed_fraction_after_change": v / 8, "deployed_recovery_generations": 10,
                         "deployed_recovered": True, "deployed_auc": v / 8, "deploy_gain_auc": v / 8 - v / 10,
                         "winner_cell": 3, "winner_ratio_bin": 0, "winner_distance_bin": 3,
                         "winner_expected": s % 2 == 0, "library_expected_share": 0.4,
                         "library_best_expected": 2 * v, "library_best_other": v, "horizon": 20})
    return pd.DataFrame(rows)


def test_a_verdict_per_change_by_the_stated_rule_and_a_summary_from_the_numbers():
    rng = np.random.default_rng(1)
    high, low = list(rng.normal(9, 0.5, 10)), list(rng.normal(3, 0.5, 10))
    m = pd.concat([_metrics({"EDQD-M3": high, "mEDEA-fps": low}, "poison-green"),
                   _metrics({"EDQD-M3": low, "mEDEA-fps": high}, "relocate"),
                   _metrics({"EDQD-M3": high, "mEDEA-fps": high}, "scarcity")], ignore_index=True)
    order = ["poison-green", "relocate", "scarcity"]
    stats = battery_results.battery_stats(m, TWO, 0.05, order)
    assert set(stats["metric"]) == set(battery_results.METRICS)
    assert {"p_holm", "significant_holm", "a12", "hedges_g"} <= set(stats.columns)
    assert battery_results.verdicts(stats, order) == {"poison-green": "supported", "relocate": "contradicted",
                                        "scarcity": "not supported"}
    deploy = battery_results.deploy_tests(m, TWO, 0.05, order)
    assert len(deploy) == 6
    assert (deploy["median_gain"] > 0).all()
    cells = battery_results.cell_table(m, order)
    assert cells.loc[0, ["change", "treatment", "runs", "winner_expected"]].tolist() == ["poison-green", "EDQD-M3",
                                                                                         10, 5]
    text = battery_results.summary_paragraph(m, stats, deploy, {"recovery_fraction": 0.9}, order)
    assert f"{100 * np.median(high) / 10:.0f}% (EDQD-M3)" in text
    assert f"in 5/10 runs of EDQD-M3 (library share 40%; best fitness there {2 * np.median(high):.1f}" in text
    assert "cells that collected mostly red tokens" in text
    assert "favour EDQD and 0 mEDEA-fps after Holm: supported" in text
    assert text.index("poison-green") < text.index("relocate") < text.index("scarcity")
    page = battery_results.summary_html(m, stats, deploy, {"recovery_fraction": 0.9, "generations": 400, "seeds": 10,
                                             "battery_generations": 20, "reference_window": 10}, order)
    for s in ("Hypothesis", "Verdict per change, fixed before", "contradicted", "gain of deploying"):
        assert s in page
    assert "maps" not in page.split("Library deployed")[1].split(". ")[0]  # no experiment.json said: nothing
    page = battery_results.summary_html(m, stats, deploy, {"recovery_fraction": 0.9, "generations": 400, "seeds": 10,
                                             "battery_generations": 20, "reference_window": 10,
                                             "deploy_maps": ["clear", "keep"]}, order)
    assert "best genome, the maps at deployment differing between runs (clear, keep), then evolution" in page
    assert "relocate" in battery_results.stats_html(stats, 0.05, order)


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
    changes = ["poison-green", "relocate"]
    exps = []
    for t in TWO:
        for seed in (0, 1, 2):
            d = tmp_path / "runs" / t / str(seed)
            run(cfg, t, seed, d)
            outs = [str(tmp_path / "battery" / c / t / str(seed)) for c in changes]
            assert main(["battery", "--treatment", t, "--seed", str(seed), "--run-dir", str(d), "--change", *changes,
                         "--generations", "3", "--config-json", f"@{tmp_path / 'run.json'}", "--out", *outs]) == 0
            exps += outs
    settings = {"treatments": TWO, "alpha": 0.05, "recovery_fraction": 0.9, "reference_window": 2,
                "baseline_window": 2, "plot_before": 2, "changes": changes, "generations": 3, "seeds": 3}
    out = tmp_path / "out"
    names = [*(f"{t}.csv" for t in ("metrics", "curves", "references", "stats", "deploy", "cells")), "summary.html",
             "tests.html"]
    assert main(["battery-analyse", "--experiments", *exps, "--config-json", json.dumps(settings),
                 "--out", *(str(out / n) for n in names)]) == 0
    m = pd.read_csv(out / "metrics.csv")
    assert len(m) == 12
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
    summary = (out / "summary.html").read_text()
    assert "The battery" in summary
    assert "best genome, every robot's maps holding the library as re-evaluated" in summary  # the default
    figs = [str(out / f"{c}.png") for c in changes] + [str(out / "relocate.pdf")]
    assert main(["battery-figures", "--curves", str(out / "curves.csv"), "--references", str(out / "references.csv"),
                 "--config-json", json.dumps({"treatments": TWO, "dpi": 50}), "--out", *figs]) == 0
    assert all((out / f"{c}.png").stat().st_size > 1000 for c in changes)
    assert main(["battery-figures", "--curves", str(out / "curves.csv"), "--references", str(out / "references.csv"),
                 "--out", str(out / "scarcity.png")]) == 2  # not a change of curves.csv
