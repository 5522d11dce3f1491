"""The robustness experiment (edqd.robustness): the changed world, the replay and the library.

Its metrics, tests, verdict and summary: tests/analysis/test_robustness_results.py."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pandas as pd
import pytest

from edqd.cli import main
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.record import RECORD_FILE, RunFileError, history_record, write_record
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
    before_change = meta.pop("before_change")
    assert meta == {"treatment": name, "seed": 1, "change": ("green", "red")[group], "run_dir": str(runs[name]),
                    "generations": K, "move_to_other": False}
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
    with pytest.raises(RunFileError, match=r"history\.csv: damaged: .* but run\.json records"):
        adapt(tiny(), "EDQD-M2", 1, d, 0, K)  # its record says it is not the run's history
    rec = json.loads((d / RECORD_FILE).read_text())
    write_record(d / RECORD_FILE, history_record((d / HISTORY_FILE).read_bytes(), rec["treatment"], rec["seed"],
                                                 rec["config_digest"], rec["generations"]))
    with pytest.raises(ReplayError, match="replaying the final state"):
        adapt(tiny(), "EDQD-M2", 1, d, 0, K)  # recorded: a history of another run, found by the replay


@pytest.mark.parametrize("bad", [2, -1, "blue", True, 0.5])
def test_bad_group_is_refused_naming_what_is_allowed(bad):
    with pytest.raises(ValueError, match=r"vanish: got .* allowed: 0, 1, 'green' or 'red'"):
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


def test_library_batches_evaluate_every_genome_once_in_a_drawn_order_the_padding_is_dropped(monkeypatch):
    """n + 3 genomes with n robots: two batches, filled in an order from the named stream ``library_order`` (not
    the library's, where the last batch's few genomes would run among copies of the first); genome k's result is
    the one of its own robot, and the padding, the first genomes of that order, is dropped."""
    from edqd._rng import experiment_stream
    from edqd.robustness import _batch_seed

    n = SIM.n_robots
    rng = np.random.default_rng(0)
    genomes = rng.uniform(-1, 1, (n + 3, SIM.n_weights))
    seen = []
    real_step = Run.collect_and_insert

    def spy(self):
        seen.append(self.swarm.state.genome.copy())
        return real_step(self)

    monkeypatch.setattr(Run, "collect_and_insert", spy)
    res = evaluate_library(tiny(), "EDQD-R", 4, genomes, 0)
    assert res.shape == (n + 3, 3)
    assert len(seen) == 2
    order = experiment_stream(_batch_seed(4, 0, 0), "library_order").permutation(n + 3)
    assert not np.array_equal(order, np.arange(n + 3))
    np.testing.assert_array_equal(seen[0], genomes[order[:n]])
    np.testing.assert_array_equal(seen[1][:3], genomes[order[n:]])  # then padding from the order's start
    np.testing.assert_array_equal(seen[1][3:], genomes[order[:n - 3]])
    assert sorted(map(tuple, np.concatenate([seen[0], seen[1][:3]]))) == sorted(map(tuple, genomes))  # each once
    assert (res[:, 1] == 0).all()  # group 0 vanished: none collected
    np.testing.assert_array_equal(res[:, 0], res[:, 1] + res[:, 2])
    monkeypatch.undo()
    np.testing.assert_array_equal(evaluate_library(tiny(), "EDQD-R", 4, genomes, 0), res)
