"""The robustness experiment (edqd.robustness, edqd.analysis._robustness): the changed world, the replay,
the library, each metric on hand-made curves, the verdict rule and the generated summary."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import _robustness as R
from edqd.cli import main
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.robustness import (
    ADAPTATION_COLUMNS,
    LIBRARY_COLUMNS,
    ReplayError,
    adapt,
    check_group,
    evaluate_library,
    library,
    robustness_run,
)
from edqd.run import HISTORY_FILE, RUN_FILE, Run, load_state, read_run, run
from edqd.sim import SimConfig

SIM = SimConfig(n_robots=20, token_counts=(15, 15), arena_radius=110.0, robot_init_area=(420, 420, 160, 160),
                token_init_size=(220, 220))  # the smoke preset's world
GENS, K = 4, 3


def tiny() -> RunConfig:
    return RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=110.0), lifetime=200, generations=GENS,
                     checkpoint_every=2, log_every=1)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A finished run of EDQD-M2 and of mEDEA-fps (seed 1)."""
    out = {}
    for name in ("EDQD-M2", "mEDEA-fps"):
        d = tmp_path_factory.mktemp(name)
        run(tiny(), name, 1, d)
        out[name] = d
    return out


def _digest(d) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(d.iterdir())}


# ------------------------------------------------------------------------------------------------- the change
@pytest.mark.parametrize("name", ["EDQD-M2", "mEDEA-fps"])
@pytest.mark.parametrize("group", [0, 1])
def test_vanished_colour_never_appears_again_and_the_run_is_untouched(tmp_path, runs, name, group):
    before = _digest(runs[name])
    ada_path, lib_path, meta_path = robustness_run(tiny(), name, 1, runs[name], tmp_path, group, K)
    assert _digest(runs[name]) == before  # the normal outputs stay byte-identical
    ada = pd.read_csv(ada_path)
    assert list(ada.columns) == list(ADAPTATION_COLUMNS)
    assert ada["generation"].tolist() == list(range(GENS, GENS + K))
    assert ada["since_change"].tolist() == list(range(K))
    assert (ada[f"tokens_group{group}"] == 0).all()  # nobody collects a vanished token, in any lifetime
    assert ada[f"tokens_group{1 - group}"].sum() > 0
    lib = pd.read_csv(lib_path)
    assert list(lib.columns) == list(LIBRARY_COLUMNS)
    assert (lib[f"tokens_group{group}"] == 0).all()
    meta = json.loads(meta_path.read_text())
    assert meta == {"treatment": name, "seed": 1, "change": ("green", "red")[group], "run_dir": str(runs[name]),
                    "generations": K, "move_to_other": False}


def test_the_remaining_count_is_as_configured(runs):
    """Without the move the 15 tokens of the other colour remain; with it all 30 come back in that colour."""
    for move, expected in ((False, 15), (True, 30)):
        r = Run(tiny(), "EDQD-M2", 1)
        load_state(r, runs["EDQD-M2"] / "final_state.pkl")
        r.step_generation()
        r.end_lifetime()
        r.swarm.remove_token_group(0, move)
        r.swarm.step(r.begin_generation())
        st = r.swarm.state
        assert not (st.tgroup[st.tvis] == 0).any()
        assert int((st.tvis | st.tpending).sum()) == expected
        assert int(st.tvis.sum()) <= expected


def test_adaptation_is_deterministic_and_continues_the_run(runs):
    a = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], 1, K)
    b = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], "red", K)
    pd.testing.assert_frame_equal(a, b)
    c = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], 0, K)
    assert not a.equals(c)


def test_a_final_state_that_does_not_replay_the_run_is_refused(tmp_path, runs):
    d = tmp_path / "run"
    d.mkdir()
    for f in runs["EDQD-M2"].iterdir():
        (d / f.name).write_bytes(f.read_bytes())
    hist = pd.read_csv(d / HISTORY_FILE)
    hist.loc[hist.index[-1], "mean_fitness"] += 1.0
    hist.to_csv(d / HISTORY_FILE, index=False)
    with pytest.raises(ReplayError, match="replaying the final state"):
        adapt(tiny(), "EDQD-M2", 1, d, 0, K)


@pytest.mark.parametrize("bad", [2, -1, "blue", True, 0.5])
def test_bad_group_is_refused_naming_what_is_allowed(bad):
    with pytest.raises(ValueError, match="vanish: got .* allowed: 0, 1, 'green' or 'red'"):
        check_group(bad)


def test_cli_refuses_a_bad_change_and_missing_state(tmp_path, runs, capsys):
    cfg = json.dumps(tiny().to_dict())
    args = ["robustness", "--config-json", cfg, "--treatment", "EDQD-M2", "--seed", "1", "--generations", "2",
            "--out", str(tmp_path / "x")]
    assert main([*args, "--run-dir", str(runs["EDQD-M2"]), "--vanish", "blue"]) == 2
    assert "vanish: got 'blue'" in capsys.readouterr().err
    assert main([*args, "--run-dir", str(tmp_path), "--vanish", "green"]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err
    assert "no such file" in err or "missing" in err


# ------------------------------------------------------------------------------------------------- the library
def test_library_is_the_swarm_map_for_edqd_and_the_expressed_genomes_for_medea(runs):
    d = read_run(runs["EDQD-M2"] / RUN_FILE)
    g, meta = library(d)
    filled = d.swarm_map_fitness.reshape(-1) != -1
    assert len(g) == len(meta) == int(filled.sum())
    np.testing.assert_array_equal(meta["fitness_before"], d.swarm_map_fitness.reshape(-1)[filled])
    m = read_run(runs["mEDEA-fps"] / RUN_FILE)
    g2, meta2 = library(m)
    assert len(g2) == int(m.active.sum())
    np.testing.assert_array_equal(g2, m.genome[m.active])
    assert (meta2["source"] == "expressed").all()


def test_library_batches_evaluate_every_genome_once_the_padding_is_dropped(monkeypatch):
    """n + 3 genomes with n robots: two batches; genome k's result is the one of its own robot."""
    n = SIM.n_robots
    rng = np.random.default_rng(0)
    genomes = rng.uniform(-1, 1, (n + 3, SIM.n_weights))
    seen = []
    real_step = Run.end_lifetime

    def spy(self):
        seen.append(self.swarm.state.genome.copy())
        return real_step(self)

    monkeypatch.setattr(Run, "end_lifetime", spy)
    res = evaluate_library(tiny(), "EDQD-R", 4, genomes, 0)
    assert res.shape == (n + 3, 3)
    assert len(seen) == 2
    np.testing.assert_array_equal(seen[0], genomes[:n])
    np.testing.assert_array_equal(seen[1][:3], genomes[n:])  # then padding from the start
    np.testing.assert_array_equal(seen[1][3:], genomes[:n - 3])
    assert (res[:, 1] == 0).all()  # group 0 vanished: none collected
    np.testing.assert_array_equal(res[:, 0], res[:, 1] + res[:, 2])
    monkeypatch.undo()
    np.testing.assert_array_equal(evaluate_library(tiny(), "EDQD-R", 4, genomes, 0), res)


# ------------------------------------------------------------------------------------------------- metrics
@pytest.mark.parametrize(("curve", "target", "expected"), [
    ([1.0, 2.0, 3.0], 5.0, (3, False)),  # never reached: censored at K
    ([6.0, 2.0, 3.0], 5.0, (0, True)),  # reached at once
    ([1.0, 4.0, 5.0, 9.0], 5.0, (2, True)),  # exactly the target counts
    ([np.nan, 1.0, 7.0], 5.0, (2, True)),  # no active robot is not a recovery
    ([np.nan, np.nan], 0.0, (2, False)),
])
def test_recovery_generations_on_hand_made_curves(curve, target, expected):
    assert R.recovery_generations(curve, target) == expected


def test_fitness_auc_is_the_mean_relative_to_the_baseline():
    assert R.fitness_auc([5.0, 5.0, 5.0], 5.0) == 1.0
    assert R.fitness_auc([0.0, 5.0, 10.0], 10.0) == pytest.approx(0.5)
    assert R.fitness_auc([np.nan, 4.0], 4.0) == pytest.approx(0.5)  # no active robot: no fitness
    assert np.isnan(R.fitness_auc([1.0], 0.0))
    with pytest.raises(ValueError, match="non-empty 1-D"):
        R.fitness_auc([], 1.0)


def test_run_metrics_from_hand_made_files():
    hist = pd.DataFrame({"generation": range(6), "mean_fitness": [1.0, 1.0, 10.0, 10.0, 12.0, 8.0]})
    ada = pd.DataFrame({"since_change": [0, 1, 2, 3], "mean_fitness": [3.0, 6.0, 9.0, 9.5]})
    lib = pd.DataFrame({"fitness": [2.0, 7.0, 11.0, 4.0]})
    m = R.run_metrics(hist, ada, lib, pre_change_median=5.0, recovery_fraction=0.9, window=4)
    assert m["baseline_fitness"] == 10.0
    assert m["fitness_after_change"] == 3.0
    assert m["relative_fitness_after_change"] == pytest.approx(0.3)
    assert (m["recovery_generations"], m["recovered"]) == (2, True)
    assert m["fitness_auc"] == pytest.approx((3 + 6 + 9 + 9.5) / 40)
    assert (m["library_size"], m["library_best_fitness"], m["library_median_fitness"]) == (4, 11.0, 5.5)
    assert m["library_above_median"] == 2
    assert m["horizon"] == 4
    m2 = R.run_metrics(hist, ada, lib, 5.0, 1.0, 1)  # baseline 8: 9.0 >= 8 at k = 2
    assert (m2["recovery_generations"], m2["recovered"]) == (2, True)
    with pytest.raises(ValueError, match="recovery_fraction"):
        R.run_metrics(hist, ada, lib, 5.0, 0.0, 2)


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
    stats = R.robustness_stats(m, ["EDQD-M3", "mEDEA-fps"], 0.05)
    comp = R.baseline_comparisons(stats)
    # higher fitness, auc and library fitness and a shorter recovery: every metric favours EDQD
    assert (comp["favours"] == "EDQD").all()
    assert len(comp) == 4
    assert R.verdict(comp) == "supported"
    text = R.summary_paragraph(m, stats, {"recovery_fraction": 0.9, "alpha": 0.05})
    assert f"{100 * np.median(high) / 10:.0f}%" in text
    assert f"{100 * np.median(low) / 10:.0f}%" in text
    assert "4 favour EDQD significantly" in text
    assert "the hypothesis is supported" in text
    swapped = _metrics({"EDQD-M3": low, "mEDEA-fps": high})
    s2 = R.robustness_stats(swapped, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert R.verdict(R.baseline_comparisons(s2)) == "contradicted"
    same = _metrics({"EDQD-M3": high, "mEDEA-fps": high})
    s3 = R.robustness_stats(same, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert R.verdict(R.baseline_comparisons(s3)) == "not supported"
    mixed = pd.concat([m, _metrics({"EDQD-M3": low, "mEDEA-fps": high}, "red")], ignore_index=True)
    s4 = R.robustness_stats(mixed, ["EDQD-M3", "mEDEA-fps"], 0.05)
    assert R.verdict(R.baseline_comparisons(s4)) == "mixed"
    html = R.summary_html(mixed, s4, {"recovery_fraction": 0.9, "alpha": 0.05, "move_to_other": False,
                                      "generations": 1000, "seeds": 10, "robustness_generations": 20,
                                      "baseline_window": 10})
    for text in ("the hypothesis is mixed", "Hypothesis", "green tokens vanish", "red tokens vanish"):
        assert text in html


def test_figures_are_written(tmp_path):
    m = _metrics({"EDQD-M3": [1.0, 2.0, 3.0, 4.0, 5.0], "mEDEA-fps": [2.0, 2.0, 3.0, 3.0, 6.0]})
    curves = pd.DataFrame({"treatment": "EDQD-M3", "seed": np.repeat([0, 1], 6), "change": "green",
                           "since_change": np.tile(np.arange(-3, 3), 2), "mean_fitness": np.arange(12.0)})
    paths = [tmp_path / f"{f}.png" for f in R.FIGURES] + [tmp_path / "recovery_survival.pdf"]
    R.write_figures(m, curves, ["EDQD-M3", "mEDEA-fps"], paths, dpi=50)
    assert all(p.stat().st_size > 1000 for p in paths)
    with pytest.raises(ValueError, match="allowed"):
        R.write_figures(m, curves, ["EDQD-M3"], [tmp_path / "nope.png"])


def test_not_recovered_counts_a_run_from_its_recovery_on_and_keeps_censored_runs():
    m = pd.DataFrame({"change": "green", "treatment": "EDQD-M3", "seed": [0, 1, 2],
                      "recovery_generations": [0, 3, 5], "recovered": [True, True, False]})
    c = R.not_recovered(m, horizon=5)
    assert list(c["generation"]) == [0, 1, 2, 3, 4, 5]
    np.testing.assert_allclose(c["not_recovered"], [2 / 3, 2 / 3, 2 / 3, 1 / 3, 1 / 3, 1 / 3])
    assert set(c["runs"]) == {3}
    # a run recovered exactly at K is recovered at K; a censored one at K is not
    m2 = m.assign(recovered=[False, False, True])
    np.testing.assert_allclose(R.not_recovered(m2, horizon=5)["not_recovered"], [1, 1, 1, 1, 1, 2 / 3])
