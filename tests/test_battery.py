"""The changed-world experiment, the battery (edqd.battery): the replay, the library, each change run, the library
deployed, the job.

The changes themselves (edqd.changes): tests/test_changes.py. Its metrics, tests, verdicts and summary:
tests/analysis/test_battery.py."""

from __future__ import annotations

import hashlib
import json
import re

import numpy as np
import pandas as pd
import pytest

from edqd.battery import (
    ADAPTATION_COLUMNS,
    ADAPTATION_FILE,
    BATTERY_LIBRARY_COLUMNS,
    DEPLOYED_FILE,
    EXPERIMENT_FILE,
    LIBRARY_COLUMNS,
    LIBRARY_FILE,
    REEVALUATIONS,
    ReplayError,
    adapt,
    battery_run,
    evaluate_library,
    library,
    map_based,
    pick_winner,
    swarm_levels,
)
from edqd.changes import change_named
from edqd.cli import main
from edqd.config import RunConfig
from edqd.evo import TREATMENTS, EvoConfig
from edqd.record import RECORD_FILE, RunFileError, history_record, write_record
from edqd.run import HISTORY_FILE, RUN_FILE, Run, load_state, read_run, run
from edqd.sim import SimConfig

SIM = SimConfig(n_robots=20, token_counts=(15, 15), arena_radius=110.0, robot_init_area=(420, 420, 160, 160),
                token_init_size=(220, 220))  # the smoke preset's world
GENS, K = 4, 3
NAMES = ["vanish-green", "vanish-red", "vanish_replace-green", "vanish_replace-red", "poison-green", "poison-red",
         "relocate", "scarcity", "neutral-green", "neutral-red", "relocate_distance"]
SETTINGS = {"poison_value": -1.0, "relocate_min_radius": 0.7, "scarcity_counts": [5, 5],
            "relocate_distance_value": 10.0}
KEEP_SHA256 = "cc68be49ff691ebe1f5842c36df83d446228e34e837caf667fea22a2d9caca3d"  # see the test using it


def tiny() -> RunConfig:
    return RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=110.0), lifetime=200, generations=GENS,
                     checkpoint_every=2, log_every=1)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for name in ("EDQD-M2", "mEDEA-fps"):
        d = tmp_path_factory.mktemp(name)
        run(tiny(), name, 1, d)
        out[name] = d
    return out


def _digest(d) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(d.iterdir())}


# ------------------------------------------------------------------------------------------------- vanish
@pytest.mark.parametrize("name", ["EDQD-M2", "mEDEA-fps"])
@pytest.mark.parametrize("group", [0, 1])
def test_vanished_colour_never_appears_again_and_the_run_is_untouched(tmp_path, runs, name, group):
    before = _digest(runs[name])
    change = change_named(f"vanish-{('green', 'red')[group]}", SETTINGS)
    battery_run(tiny(), name, 1, runs[name], tmp_path, change, K, deploy=False)
    assert _digest(runs[name]) == before  # the normal outputs stay byte-identical
    ada = pd.read_csv(tmp_path / ADAPTATION_FILE)
    assert list(ada.columns) == list(ADAPTATION_COLUMNS)
    assert ada["generation"].tolist() == list(range(GENS, GENS + K))
    assert ada["since_change"].tolist() == list(range(K))
    assert (ada[f"tokens_group{group}"] == 0).all()  # nobody collects a vanished token, in any lifetime
    assert ada[f"tokens_group{1 - group}"].sum() > 0
    lib = pd.read_csv(tmp_path / LIBRARY_FILE)
    assert list(lib.columns)[:len(LIBRARY_COLUMNS)] == list(LIBRARY_COLUMNS)
    assert (lib[f"tokens_group{group}"] == 0).all()
    meta = json.loads((tmp_path / EXPERIMENT_FILE).read_text())
    assert (meta["change"], meta["treatment"], meta["generations"], meta["deployed"]) == (change.name, name, K, False)
    before_change = meta["before_change"]
    # the levels before the change are those of the run's final lifetime (the replay), its best robot the history's
    last = pd.read_csv(runs[name] / HISTORY_FILE).iloc[-1]
    assert before_change["mean_fitness"] == pytest.approx(last["mean_fitness"], rel=1e-5)
    assert before_change["best_fitness"] == pytest.approx(last["max_fitness"])
    assert before_change["active"] == last["active"]
    assert before_change["best_fitness"] >= before_change["top10_fitness"] > 0
    # per lifetime after the change: the best robot is the history's max, the top 10 % between it and the mean
    np.testing.assert_allclose(ada["best_fitness"], ada["max_fitness"].fillna(0.0))
    assert (ada["top10_fitness"] <= ada["best_fitness"] + 1e-9).all()
    assert (ada["top10_fitness"] * 1.0 >= ada["mean_fitness"].fillna(0.0) * ada["active"] / SIM.n_robots - 1e-9).all()


def test_the_remaining_count_is_as_configured(runs):
    """Without the move the 15 tokens of the other colour remain; with it all 30 come back in that colour."""
    for move, expected in ((False, 15), (True, 30)):
        r = Run(tiny(), "EDQD-M2", 1)
        load_state(r, runs["EDQD-M2"] / "final_state.npz")
        r.step_generation()
        r.collect_and_insert()
        r.swarm.remove_token_group(0, move)
        r.swarm.step(r.select_and_vary())
        st = r.swarm.state
        assert not (st.tgroup[st.tvis] == 0).any()
        assert int((st.tvis | st.tpending).sum()) == expected
        assert int(st.tvis.sum()) <= expected


def test_adaptation_is_deterministic_and_continues_the_run(runs):
    red, green = change_named("vanish-red", SETTINGS), change_named("vanish-green", SETTINGS)
    a = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], red, K)
    b = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], red, K)
    pd.testing.assert_frame_equal(a, b)
    c = adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], green, K)
    assert not a.equals(c)


def test_a_final_state_that_does_not_replay_the_run_is_refused(tmp_path, runs):
    d = tmp_path / "run"
    d.mkdir()
    for f in runs["EDQD-M2"].iterdir():
        (d / f.name).write_bytes(f.read_bytes())
    hist = pd.read_csv(d / HISTORY_FILE)
    hist.loc[hist.index[-1], "mean_fitness"] += 1.0
    hist.to_csv(d / HISTORY_FILE, index=False)
    green = change_named("vanish-green", SETTINGS)
    with pytest.raises(RunFileError, match=r"history\.csv: damaged: .* but run\.json records"):
        adapt(tiny(), "EDQD-M2", 1, d, green, K)  # its record says it is not the run's history
    rec = json.loads((d / RECORD_FILE).read_text())
    write_record(d / RECORD_FILE, history_record((d / HISTORY_FILE).read_bytes(), rec["treatment"], rec["seed"],
                                                 rec["config_digest"], rec["generations"]))
    with pytest.raises(ReplayError, match="replaying the final state"):
        adapt(tiny(), "EDQD-M2", 1, d, green, K)  # recorded: a history of another run, found by the replay


def test_a_change_is_the_same_bytes_alone_or_after_the_others(tmp_path, runs):
    """One job per (run, change) in the workflow, several in one call here: a change's files do not depend on
    which changes ran before it in the same process (each starts from the run's final state)."""
    cfg = json.dumps(tiny().to_dict())
    base = ["battery", "--config-json", cfg, "--treatment", "EDQD-M2", "--seed", "1", "--generations", str(K),
            "--run-dir", str(runs["EDQD-M2"]), "--battery-json", json.dumps(SETTINGS)]
    assert main([*base, "--change", "vanish-red", "--out", str(tmp_path / "alone")]) == 0
    assert main([*base, "--change", "poison-green", "vanish-red",
                 "--out", str(tmp_path / "p"), str(tmp_path / "after")]) == 0
    assert _digest(tmp_path / "alone") == _digest(tmp_path / "after")


# ------------------------------------------------------------------------------------------------- the library
def test_map_based_is_read_from_the_treatments_configuration():
    assert {t: map_based(t) for t in TREATMENTS} == {t: TREATMENTS[t].map_selection for t in TREATMENTS}
    assert map_based("EDQD-M3")
    assert not map_based("mEDEA-fps")
    with pytest.raises(ValueError, match="treatment: got 'EDQD-X'"):
        map_based("EDQD-X")  # a name that only starts like EDQD is not map-based by its name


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


def test_library_batches_evaluate_every_genome_once_in_a_drawn_order_the_padding_is_dropped(monkeypatch):
    """n + 3 genomes with n robots: two batches, filled in an order from the named stream ``library_order`` (not
    the library's, where the last batch's few genomes would run among copies of the first); genome k's result is
    the one of its own robot, and the padding, the first genomes of that order, is dropped."""
    from edqd._rng import experiment_stream

    n = SIM.n_robots
    rng = np.random.default_rng(0)
    genomes = rng.uniform(-1, 1, (n + 3, SIM.n_weights))
    seen = []
    real_step = Run.collect_and_insert

    def spy(self):
        seen.append(self.swarm.state.genome.copy())
        return real_step(self)

    green = change_named("vanish-green", SETTINGS)
    monkeypatch.setattr(Run, "collect_and_insert", spy)
    res = evaluate_library(tiny(), "EDQD-R", 4, genomes, green)
    assert res.shape == (n + 3, 5)
    assert len(seen) == 2
    order = experiment_stream(green.batch_seed(4, 0), "library_order").permutation(n + 3)
    assert not np.array_equal(order, np.arange(n + 3))
    np.testing.assert_array_equal(seen[0], genomes[order[:n]])
    np.testing.assert_array_equal(seen[1][:3], genomes[order[n:]])  # then padding from the order's start
    np.testing.assert_array_equal(seen[1][3:], genomes[order[:n - 3]])
    assert sorted(map(tuple, np.concatenate([seen[0], seen[1][:3]]))) == sorted(map(tuple, genomes))  # each once
    assert (res[:, 1] == 0).all()  # group 0 vanished: none collected
    np.testing.assert_array_equal(res[:, 0], res[:, 1] + res[:, 2])
    monkeypatch.undo()
    np.testing.assert_array_equal(evaluate_library(tiny(), "EDQD-R", 4, genomes, green), res)


def test_vanish_keeps_the_arenas_of_the_former_robustness_experiment():
    """vanish's library arenas are those of the robustness experiment it replaces (its seeds, so its bytes);
    every other change has arenas of its own."""
    for group, name in enumerate(("vanish-green", "vanish-red")):
        for b in (0, 3):
            seed = int(np.random.SeedSequence((7, 0x11B, group, b)).generate_state(1)[0])
            assert change_named(name, SETTINGS).batch_seed(7, b) == seed
            assert change_named(name.replace("vanish", "vanish_replace"), SETTINGS).batch_seed(7, b) == seed
    assert change_named("poison-green", SETTINGS).batch_seed(7, 0) != change_named("vanish-green", {}).batch_seed(7, 0)


def test_swarm_levels_count_every_robot_and_a_lifetime_with_none_active_is_zero():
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


# ------------------------------------------------------------------------------------------------- the job
@pytest.mark.parametrize("name", NAMES)
def test_every_change_runs_and_leaves_the_run_as_it_was(tmp_path, runs, name):
    before = _digest(runs["mEDEA-fps"])
    paths = battery_run(tiny(), "mEDEA-fps", 1, runs["mEDEA-fps"], tmp_path, change_named(name, SETTINGS), K)
    assert [p.name for p in paths] == [LIBRARY_FILE, ADAPTATION_FILE, DEPLOYED_FILE, "experiment.json"]
    assert _digest(runs["mEDEA-fps"]) == before
    for f in (ADAPTATION_FILE, DEPLOYED_FILE):
        t = pd.read_csv(tmp_path / f)
        assert list(t.columns) == list(ADAPTATION_COLUMNS)
        assert t["since_change"].tolist() == list(range(K))
    lib = pd.read_csv(tmp_path / LIBRARY_FILE)
    assert list(lib.columns) == list(BATTERY_LIBRARY_COLUMNS)
    meta = json.loads((tmp_path / "experiment.json").read_text())
    assert meta["change"] == name
    assert meta["deployed"]
    g = meta["deployed_genome"]
    assert lib["fitness"].iloc[g] == lib["fitness"].max()  # a winner, whichever of the tied
    assert meta["winner_ties"] == int((lib["fitness"] == lib["fitness"].max()).sum())
    assert meta["deployed_cell"] == int(lib["cell"].iloc[g])
    assert meta["reevaluations"] == REEVALUATIONS
    assert meta["winner_fitness_reevaluated"] == pytest.approx(lib["fitness_reevaluated"].iloc[g], rel=1e-5)
    assert set(meta["before_change"]) == {"mean_fitness", "best_fitness", "top10_fitness", "active"}
    assert lib["fitness_reevaluated"].notna().all()
    assert (lib["cell_after"].between(0, tiny().evo.n_bins ** 2 - 1)).all()


def test_a_tie_at_the_best_is_broken_from_a_named_stream_not_by_the_first_index():
    change = change_named("poison-green", SETTINGS)
    fit = np.array([3.0, 7.0, 7.0, 1.0, 7.0])
    picks = {pick_winner(fit, seed, change) for seed in range(40)}
    assert {w for w, _ in picks} == {1, 2, 4}  # every tied genome wins for some seed, argmax would give 1 always
    assert {t for _, t in picks} == {3}
    assert pick_winner(fit, 5, change) == pick_winner(fit, 5, change)  # the same stream, the same winner
    other = change_named("poison-red", SETTINGS)
    assert [pick_winner(fit, s, change) for s in range(20)] != [pick_winner(fit, s, other) for s in range(20)]
    assert pick_winner(np.array([1.0, 9.0, 2.0]), 0, change) == (1, 1)  # no tie: no draw
    assert pick_winner(np.array([]), 0, change) == (None, 0)


def test_the_library_is_re_evaluated_in_new_arenas(runs):
    """The re-evaluations run every genome in new arenas and orders: not the first lifetime again."""
    from edqd.battery import library_rows

    cfg = tiny()
    _, lib, _ = library_rows(cfg, "EDQD-M2", 1, runs["EDQD-M2"], change_named("relocate", SETTINGS), 2)
    assert not np.allclose(lib["fitness"], lib["fitness_reevaluated"])
    _, none, _ = library_rows(cfg, "EDQD-M2", 1, runs["EDQD-M2"], change_named("relocate", SETTINGS), 0)
    assert none["fitness_reevaluated"].isna().all()
    pd.testing.assert_series_equal(none["fitness"], lib["fitness"])  # the first evaluation does not depend on them


def test_relocate_distance_pays_for_the_distance_travelled_in_the_simulator_and_the_maps(runs):
    """The fitness is tokens + 10 per arena radius of the lifetime's maximum distance, in the kernel (what a robot
    broadcasts, what mEDEA-fps selects on) and in what the maps insert; relocate's tokens as relocate's."""
    from edqd.run import Run

    cfg = tiny()
    change = change_named("relocate_distance", SETTINGS)
    assert change.params() == {"kind": "relocate_distance", "min_radius": 0.7, "distance_value": 10.0}
    r = Run(cfg, "EDQD-M2", 3)
    change.apply(r.swarm)
    r.swarm.step(cfg.lifetime)
    st = r.swarm.state
    b = r.collect_and_insert()
    earned = st.tokens.sum(axis=1) + 10.0 * st.max_dist / SIM.arena_radius
    moved = b.active & (st.max_dist > 0)
    assert moved.any()
    np.testing.assert_allclose(b.fitness[b.active], earned[b.active], rtol=1e-6)  # lagged by one step: Q31
    assert (b.fitness[moved] > st.tokens.sum(axis=1)[moved]).all()
    genomes = np.random.default_rng(0).normal(size=(7, SIM.n_weights))
    far = evaluate_library(cfg, "EDQD-M2", 1, genomes, change)  # the library's world pays for distance too
    assert (far[:, 0] >= far[:, 1] + far[:, 2]).all()
    assert (far[:, 0] > far[:, 1] + far[:, 2]).any()
    lag_off = RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=110.0, insert_fitness_lag=False), lifetime=200,
                        generations=GENS)
    with pytest.raises(ValueError, match=re.escape("relocate_distance needs evo.insert_fitness_lag")):
        battery_run(lag_off, "EDQD-M2", 1, runs["EDQD-M2"], "/nonexistent", change, K)


def test_neutral_pays_only_the_other_colour(runs):
    cfg = tiny()
    change = change_named("neutral-green", SETTINGS)
    assert change.params() == {"kind": "neutral", "colour": "green", "token_value": 0.0}
    genomes = np.random.default_rng(0).normal(size=(7, SIM.n_weights))
    res = evaluate_library(cfg, "EDQD-M2", 1, genomes, change)
    np.testing.assert_array_equal(res[:, 0], res[:, 2])  # fitness = red tokens
    assert res[:, 1].sum() > 0  # green tokens are still there and collected, for nothing
    ada = adapt(cfg, "EDQD-M2", 1, runs["EDQD-M2"], change, K)
    assert (ada["mean_fitness"] * ada["active"]).to_numpy() == pytest.approx(ada["tokens_group1"].to_numpy())


def test_poison_costs_fitness_in_the_adaptation_and_the_library(runs):
    cfg = tiny()
    change = change_named("poison-red", SETTINGS)
    ada = adapt(cfg, "EDQD-M2", 1, runs["EDQD-M2"], change, K)
    # the fitness counts green +1, red -1, floored at 0: the mean fitness is at most the green tokens per robot
    assert (ada["mean_fitness"] * ada["active"] <= ada["tokens_group0"] + 1e-9).all()
    genomes = np.random.default_rng(0).normal(size=(7, SIM.n_weights))
    res = evaluate_library(cfg, "EDQD-M2", 1, genomes, change)
    np.testing.assert_allclose(res[:, 0], np.maximum(res[:, 1] - res[:, 2], 0))


def test_relocate_keeps_every_token_in_the_ring_in_the_library_world():
    from edqd.run import Run

    cfg = tiny()
    r = Run(cfg, "EDQD-M2", 3)
    change_named("relocate", SETTINGS).apply(r.swarm)
    r.swarm.step(50)
    st = r.swarm.state
    rad = np.hypot(*(r.swarm.token_pos[st.tvis] - 500.0).T)
    assert st.tvis.sum() > 0
    assert (rad >= 0.7 * SIM.arena_radius).all()


def test_the_deployed_swarm_starts_from_the_librarys_best_genome(runs, monkeypatch):
    from edqd import run as run_module

    seen = []
    orig = run_module.Run.select_and_vary

    def spy(self, after_selection=None):
        out = orig(self, after_selection)
        seen.append((after_selection is not None, self.swarm.state.genome.copy(), self.swarm.state.active.copy()))
        return out

    monkeypatch.setattr(run_module.Run, "select_and_vary", spy)
    best = np.full(SIM.n_weights, 0.25)
    adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], change_named("poison-green", SETTINGS), K, deploy=best)
    assert not seen[0][0]  # the replay of the run's final generation, before the change
    deployed, genome, active = seen[1]  # the first selection in the changed world
    assert deployed
    assert (genome == best).all()
    assert active.all()
    assert not any(s[0] for s in seen[2:])  # later selections are evolution's own
    assert not (seen[2][1] == best).all()


def test_deployment_is_a_genome_load_for_every_robot_inactive_ones_included(runs, monkeypatch):
    """A robot inactive at deployment starts its lifetime where it stands, as a loaded one does (no stale start
    position or maximum distance from its last active lifetime, Q9)."""
    from edqd import run as run_module

    seen = {}
    orig = run_module.Run.select_and_vary

    def spy(self, after_selection=None):
        if after_selection is None:
            return orig(self, None)

        def wrapped(run):
            st = run.swarm.state
            st.active[:3] = False  # as selection leaves a robot that heard no one (_fresh_start)
            st.max_dist[:3] = 40.0
            st.start[:3] = run.swarm.robot_pos[:3] + 25.0
            seen["before"] = st.active.copy()
            after_selection(run)
            seen["after"] = (st.start.copy(), run.swarm.robot_pos.copy(), st.max_dist.copy(),
                             run.evolution.birth.copy(), run.swarm.iteration)

        return orig(self, wrapped)

    monkeypatch.setattr(run_module.Run, "select_and_vary", spy)
    adapt(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], change_named("relocate", SETTINGS), K,
          deploy=np.full(SIM.n_weights, 0.25))
    assert not seen["before"][:3].any()
    start, pos, max_dist, birth, it = seen["after"]
    np.testing.assert_array_equal(start, pos)
    assert (max_dist == 0.0).all()
    assert (birth == it).all()


def test_cli_runs_a_change_and_refuses_a_bad_one(tmp_path, runs, capsys):
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps(tiny().to_dict()))
    args = ["battery", "--treatment", "EDQD-M2", "--seed", "1", "--run-dir", str(runs["EDQD-M2"]),
            "--generations", str(K), "--config-json", f"@{cfg}", "--battery-json", json.dumps(SETTINGS)]
    assert main([*args, "--change", "scarcity", "relocate", "--out", str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    assert json.loads((tmp_path / "a" / "experiment.json").read_text())["change"] == "scarcity"
    assert json.loads((tmp_path / "b" / "experiment.json").read_text())["change"] == "relocate"
    assert main([*args, "--change", "relocate", "flood", "--out", str(tmp_path / "c"), str(tmp_path / "d")]) == 2
    assert "--change: got 'flood', allowed:" in capsys.readouterr().err
    assert not (tmp_path / "c" / "experiment.json").exists()  # checked before the first change runs
    assert main([*args, "--change", "relocate", "--out", str(tmp_path / "c"), str(tmp_path / "d")]) == 2
    assert "--out: got 2 directories, allowed: one per --change (1)" in capsys.readouterr().err


# ------------------------------------------------------------------------------------- the maps at deployment
def _maps_after_deployment(monkeypatch, cfg, treatment, run_dir, change, deploy_maps):
    """Run the deployed adaptation; return (the library's genomes, table, map, the maps before and after the
    deployment's boundary: (LocalMaps, MemoryMaps) copies, and the boundary's iteration)."""
    from edqd import run as run_module
    from edqd.battery import library_rows

    genomes, lib, lib_map = library_rows(cfg, treatment, 1, run_dir, change)
    best = int(lib["fitness"].idxmax())
    seen = []
    orig = run_module.Run.select_and_vary

    def spy(self, after_selection=None):
        before = (self.evolution.maps.copy(), self.evolution.memory.copy(), self.swarm.iteration)
        out = orig(self, after_selection)
        if after_selection is not None:
            seen.append((*before, self.evolution.maps.copy(), self.evolution.memory.copy()))
        return out

    monkeypatch.setattr(run_module.Run, "select_and_vary", spy)
    adapt(cfg, treatment, 1, run_dir, change, K, deploy=genomes[best], deploy_maps=deploy_maps, deployed_map=lib_map)
    assert len(seen) == 1
    return genomes, lib, lib_map, seen[0]


def test_deployed_with_library_maps_no_cell_keeps_a_fitness_from_before_the_change(runs, monkeypatch):
    from edqd.maps import EMPTY, cell_of

    cfg = tiny()
    change = change_named("poison-green", SETTINGS)
    genomes, lib, lib_map, (old_maps, _old_memory, it, maps, memory) = _maps_after_deployment(
        monkeypatch, cfg, "EDQD-M2", runs["EDQD-M2"], change, "library")
    assert memory.n_robots == maps.n_robots == SIM.n_robots  # EDQD-M2: a MemoryMap per robot
    for m in (maps, memory):
        np.testing.assert_array_equal(m.fitness, np.broadcast_to(lib_map.fitness, m.fitness.shape))
        np.testing.assert_array_equal(m.genome, np.broadcast_to(lib_map.genome, m.genome.shape))
        assert (m.birth[m.fitness != EMPTY] == it).all()
    assert not np.array_equal(old_maps.fitness, maps.fitness)  # the old world's maps were replaced
    # each filled cell holds a library genome at its changed-world fitness, in its changed-world cell
    res = evaluate_library(cfg, "EDQD-M2", 1, genomes, change)
    filled = np.argwhere(lib_map.fitness[0] != EMPTY)
    assert len(filled) > 0
    for i, j in filled:
        k = int(np.flatnonzero((genomes.astype(np.float32) == lib_map.genome[0, i, j]).all(axis=1))[0])
        assert lib_map.fitness[0, i, j] == np.float32(res[k, 0]) == np.float32(lib["fitness"].iloc[k])
        assert cell_of(res[k, 3], res[k, 4], cfg.evo.n_bins) == (i, j)
    # and the best genome is there, at its changed-world fitness
    assert lib_map.fitness.max() == np.float32(lib["fitness"].max())


def test_deployed_with_cleared_maps_empties_every_map(runs, monkeypatch):
    from edqd.maps import EMPTY

    *_, (old_maps, _, _, maps, memory) = _maps_after_deployment(
        monkeypatch, tiny(), "EDQD-M2", runs["EDQD-M2"], change_named("relocate", SETTINGS), "clear")
    assert (old_maps.fitness != EMPTY).any()
    assert (maps.fitness == EMPTY).all()
    assert (memory.fitness == EMPTY).all()


def test_deployed_with_kept_maps_gives_the_first_forms_bytes(tmp_path, runs):
    # sha256 of deployed.csv in the first form (`keep`, commit f2264f9), as re-pinned by issue 34: the library's
    # batches are filled in a drawn order (the winner's competition changed) and deployed.csv has the columns
    # best_fitness and top10_fitness
    battery_run(tiny(), "EDQD-M2", 1, runs["EDQD-M2"], tmp_path, change_named("poison-green", SETTINGS), K,
                deploy_maps="keep")
    assert hashlib.sha256((tmp_path / DEPLOYED_FILE).read_bytes()).hexdigest() == KEEP_SHA256
    assert json.loads((tmp_path / "experiment.json").read_text())["deploy_maps"] == "keep"


def test_for_medea_the_maps_at_deployment_change_no_genome_or_fitness(tmp_path, runs):
    """mEDEA-fps selects from the genomes it hears, never from a map: its deployed curve is the same under each
    form (only the history's map columns differ), so the forms cannot favour EDQD by what they do to mEDEA."""
    tables = {}
    for mode in ("library", "clear", "keep"):
        battery_run(tiny(), "mEDEA-fps", 1, runs["mEDEA-fps"], tmp_path / mode, change_named("poison-red", SETTINGS),
                    K, deploy_maps=mode)
        tables[mode] = pd.read_csv(tmp_path / mode / DEPLOYED_FILE)
    cols = ["generation", "active", "n_occ", "mean_fitness", "max_fitness", "tokens_group0", "tokens_group1"]
    for mode in ("clear", "keep"):
        pd.testing.assert_frame_equal(tables[mode][cols], tables["library"][cols])
    assert not tables["clear"]["qd_score"].equals(tables["keep"]["qd_score"])  # the maps did differ


def test_a_bad_deploy_maps_is_refused_naming_the_field(tmp_path, runs, capsys):
    from edqd.battery import check_deploy_maps

    with pytest.raises(ValueError, match=re.escape("battery.deploy_maps: got 'stale', allowed: one of "
                                                   "['library', 'clear', 'keep']")):
        check_deploy_maps("stale")
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps(tiny().to_dict()))
    assert main(["battery", "--treatment", "EDQD-M2", "--seed", "1", "--run-dir", str(runs["EDQD-M2"]),
                 "--generations", str(K), "--config-json", f"@{cfg}", "--change", "scarcity",
                 "--battery-json", json.dumps({**SETTINGS, "deploy_maps": "stale"}), "--out", str(tmp_path / "a")]) == 2
    assert "battery.deploy_maps: got 'stale'" in capsys.readouterr().err
    assert not (tmp_path / "a" / "experiment.json").exists()
