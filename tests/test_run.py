"""The run driver (edqd.run): determinism, checkpoints and resume, the two output files."""

from __future__ import annotations

import itertools
import json
import logging

import numpy as np
import pandas as pd
import pytest

from edqd import run as run_module
from edqd._state import load_state_file, state_bytes
from edqd.config import RunConfig
from edqd.evo import EvoConfig
from edqd.maps import EMPTY
from edqd.run import (
    CHECKPOINT_FILE,
    FINAL_STATE_FILE,
    HISTORY_COLUMNS,
    HISTORY_FILE,
    RUN_FILE,
    RUN_KEYS,
    Run,
    RunFileError,
    load_state,
    read_run,
    run,
)
from edqd.sim import SimConfig

TREATMENTS = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3", "mEDEA-fps")
SIM = SimConfig(n_robots=6, token_counts=(4, 4), arena_radius=60.0, robot_init_area=(460, 460, 80, 80),
                token_init_size=(120, 120))
N, GENS = SIM.n_robots, 5


def tiny(**run_kw) -> RunConfig:
    kw = {"lifetime": 30, "generations": GENS, "checkpoint_every": 2, "log_every": 1, **run_kw}
    evo = kw.pop("evo", {})
    return RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=60.0, **evo), **kw)


def outputs(d) -> tuple[bytes, bytes]:
    return (d / RUN_FILE).read_bytes(), (d / HISTORY_FILE).read_bytes()


class KilledError(RuntimeError):
    pass


def kill_at(monkeypatch, generation: int) -> None:
    """Make Run.step_generation raise once the run has completed ``generation`` generations."""
    real = Run.step_generation

    def step(self):
        if self.generation == generation:
            raise KilledError(f"killed after generation {generation}")
        real(self)

    monkeypatch.setattr(Run, "step_generation", step)


def count_steps(monkeypatch) -> list[int]:
    calls: list[int] = []
    real = Run.step_generation

    def step(self):
        calls.append(self.generation)
        real(self)

    monkeypatch.setattr(Run, "step_generation", step)
    return calls


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One uninterrupted run of each treatment (seed 0) and its output bytes."""
    out = {}
    for name in TREATMENTS:
        d = tmp_path_factory.mktemp(name)
        run(tiny(), name, 0, d)
        out[name] = (d, outputs(d))
    return out


# --------------------------------------------------------------------------------------------------
# determinism
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", TREATMENTS)
def test_same_config_treatment_and_seed_give_identical_bytes(tmp_path, reference, name):
    path = run(tiny(), name, 0, tmp_path)
    assert path == tmp_path / RUN_FILE
    assert outputs(tmp_path) == reference[name][1]


def test_another_seed_gives_another_run(tmp_path, reference):
    run(tiny(), "EDQD-M2", 1, tmp_path)
    npz, hist = outputs(tmp_path)
    ref_npz, ref_hist = reference["EDQD-M2"][1]
    assert npz != ref_npz
    assert hist != ref_hist
    a, b = read_run(tmp_path / RUN_FILE).arrays(), read_run(reference["EDQD-M2"][0] / RUN_FILE).arrays()
    assert int(a["seed"]) == 1
    assert int(b["seed"]) == 0
    assert not np.array_equal(a["genome"], b["genome"])


def test_bookkeeping_settings_do_not_change_the_results(tmp_path, reference):
    run(tiny(checkpoint_every=1, log_every=3), "EDQD-M3", 0, tmp_path)
    assert outputs(tmp_path)[1] == reference["EDQD-M3"][1][1]
    a, b = read_run(tmp_path / RUN_FILE).arrays(), read_run(reference["EDQD-M3"][0] / RUN_FILE).arrays()
    for k in RUN_KEYS:
        if k != "config_json":  # which records checkpoint_every and log_every too
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


# --------------------------------------------------------------------------------------------------
# checkpoints
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", TREATMENTS)
def test_killed_run_resumes_to_the_same_bytes(tmp_path, monkeypatch, caplog, reference, name):
    with monkeypatch.context() as m:
        kill_at(m, 3)
        with pytest.raises(KilledError):
            run(tiny(), name, 0, tmp_path)
    ckpt = tmp_path / CHECKPOINT_FILE
    assert ckpt.exists()
    assert not (tmp_path / RUN_FILE).exists()  # a killed run leaves nothing that looks finished
    assert load_state_file(ckpt)["generation"] == 2  # checkpoint_every = 2
    calls = count_steps(monkeypatch)
    with caplog.at_level(logging.INFO, logger="edqd.run"):
        run(tiny(), name, 0, tmp_path)
    assert calls == [2, 3, 4]  # it resumed, it did not start again
    assert "resumed" in caplog.text
    assert outputs(tmp_path) == reference[name][1]
    assert not ckpt.exists()


def test_checkpoint_resumes_under_other_bookkeeping_settings(tmp_path, monkeypatch, reference):
    """checkpoint_every and log_every do not change the results, so they do not orphan a checkpoint."""
    with monkeypatch.context() as m:
        kill_at(m, 3)
        with pytest.raises(KilledError):
            run(tiny(), "EDQD-M2", 0, tmp_path)
    calls = count_steps(monkeypatch)
    run(tiny(checkpoint_every=3, log_every=2), "EDQD-M2", 0, tmp_path)
    assert calls == [2, 3, 4]
    assert outputs(tmp_path)[1] == reference["EDQD-M2"][1][1]


def through_file(state: dict, tmp_path) -> dict:
    """``state`` written as a run state file and read back (edqd._state)."""
    path = tmp_path / "through.npz"
    path.write_bytes(state_bytes(state))
    return load_state_file(path)


def test_state_dict_round_trip_continues_identically(tmp_path, reference):
    """A Run saved by hand after two generations and restored into a fresh Run finishes identically."""
    cfg = tiny()
    a = Run(cfg, "EDQD-M2", 0)
    for _ in range(2):
        a.step_generation()
    saved = through_file(a.state_dict(), tmp_path)
    assert state_bytes(saved) == state_bytes(a.state_dict())  # the same types back: the same bytes
    b = Run(cfg, "EDQD-M2", 0)
    b.load_state_dict(saved)
    while b.generation < GENS:
        b.step_generation()
    run_module.write_outputs(b, b.collect_and_insert(), tmp_path)
    assert outputs(tmp_path) == reference["EDQD-M2"][1]


def _as_lists(sim: dict) -> dict:
    """A state's grid in the form run states had before the slots: a linked list per cell, in the slots' order."""
    start, sobj, sx = sim["gstart"], sim["sobj"], sim["sx"]
    n_cells, m = len(start) - 2, len(sobj)
    head, nxt, ocell = np.full(n_cells, -1, np.int64), np.full(m, -1, np.int64), np.full(m, -1, np.int64)
    for c in range(n_cells):
        cell = slice(start[c], start[c + 1])
        objs = [int(o) for o, x in zip(sobj[cell], sx[cell], strict=True) if x != np.inf]
        for o, after in itertools.pairwise(objs):
            nxt[o] = after
        if objs:
            head[c] = objs[0]
        ocell[objs] = c
    kept = {k: v for k, v in sim.items() if k not in ("gstart", "sobj", "sx", "sy", "oslot", "ocell")}
    return {**kept, "head": head, "nxt": nxt, "ocell": ocell}


def test_a_state_with_the_older_linked_list_grid_finishes_identically(tmp_path, reference):
    """A run state whose grid is linked lists per cell (before the slots) is converted on loading, order kept."""
    a = Run(tiny(), "EDQD-M2", 0)
    for _ in range(2):
        a.step_generation()
    saved = through_file(a.state_dict(), tmp_path)
    old = {**saved, "sim": _as_lists(saved["sim"])}
    assert "head" in old["sim"]
    assert "sobj" not in old["sim"]
    b = Run(tiny(), "EDQD-M2", 0)
    b.load_state_dict(old)
    while b.generation < GENS:
        b.step_generation()
    run_module.write_outputs(b, b.collect_and_insert(), tmp_path)
    assert outputs(tmp_path) == reference["EDQD-M2"][1]


def _foreign_checkpoint(tmp_path, monkeypatch, config: RunConfig, name: str, seed: int) -> None:
    with monkeypatch.context() as m:
        kill_at(m, 3)
        with pytest.raises(KilledError):
            run(config, name, seed, tmp_path)
    assert (tmp_path / CHECKPOINT_FILE).exists()


@pytest.mark.parametrize(("config", "name", "seed"), [
    (tiny(), "EDQD-M1", 1),  # another seed
    (tiny(), "EDQD-M2", 0),  # another treatment
    (tiny(lifetime=31), "EDQD-M1", 0),  # another config
    (tiny(generations=GENS + 2), "EDQD-M1", 0),  # another length
    (tiny(evo={"tie_break": "cell_centre"}), "EDQD-M1", 0),  # another evolution switch
])
def test_checkpoint_of_another_run_is_refused_and_kept(tmp_path, monkeypatch, config, name, seed):
    """A checkpoint is another run's work: the run stops before any simulation and leaves it as it was."""
    _foreign_checkpoint(tmp_path, monkeypatch, config, name, seed)
    before = (tmp_path / CHECKPOINT_FILE).read_bytes()
    calls = count_steps(monkeypatch)
    with pytest.raises(run_module.OutputDirError, match=rf"holds checkpoint\.npz of {name} seed {seed} "
                                                        rf"\(config {config.digest()}\), not of EDQD-M1 seed 0"):
        run(tiny(), "EDQD-M1", 0, tmp_path)
    assert calls == []
    assert (tmp_path / CHECKPOINT_FILE).read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [CHECKPOINT_FILE]


def test_unreadable_checkpoint_is_ignored_with_one_warning(tmp_path, caplog, reference):
    (tmp_path / CHECKPOINT_FILE).write_bytes(b"not an npz at all")
    with caplog.at_level(logging.WARNING, logger="edqd.run"):
        run(tiny(), "EDQD-R", 0, tmp_path)
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1, warnings
    assert "checkpoint.npz: unreadable" in warnings[0]
    assert "starts from generation 0" in warnings[0]
    assert outputs(tmp_path) == reference["EDQD-R"][1]


def test_finished_run_writes_no_checkpoint_at_its_last_generation(tmp_path, monkeypatch):
    writes = []
    real = run_module.save_state
    monkeypatch.setattr(run_module, "save_state",
                        lambda p, obj: (writes.append((p.name, obj["generation"])), real(p, obj)))
    run(tiny(checkpoint_every=1), "EDQD-R", 0, tmp_path)
    assert writes == [(CHECKPOINT_FILE, g) for g in (1, 2, 3, 4)] + [(FINAL_STATE_FILE, GENS - 1)]
    assert not (tmp_path / CHECKPOINT_FILE).exists()
    assert (tmp_path / FINAL_STATE_FILE).exists()


@pytest.mark.parametrize("name", TREATMENTS)
def test_final_state_replays_the_final_generation_exactly(reference, name):
    """final_state.npz is the state before the last generation: replayed, it gives run.npz's behaviours."""
    d = reference[name][0]
    r = Run(tiny(), name, 0)
    load_state(r, d / FINAL_STATE_FILE)
    assert r.generation == GENS - 1
    r.step_generation()
    b = r.collect_and_insert()
    ref = read_run(d / RUN_FILE).arrays()
    np.testing.assert_array_equal(b.fitness, ref["behaviour_fitness"])
    np.testing.assert_array_equal(b.cell, ref["behaviour_cell"])
    np.testing.assert_array_equal(r.swarm.state.genome.astype(np.float32), ref["genome"])
    hist = pd.read_csv(d / HISTORY_FILE)
    assert r.history[-1]["mean_fitness"] == pytest.approx(hist["mean_fitness"].iloc[-1], rel=1e-5)
    assert len(r.history) == len(hist) == GENS


def test_load_state_refuses_another_run_and_names_a_foreign_file(tmp_path, reference):
    d = reference["EDQD-M1"][0]
    with pytest.raises(ValueError, match="treatment EDQD-M1 seed 0"):
        load_state(Run(tiny(), "EDQD-M2", 0), d / FINAL_STATE_FILE)
    bad = tmp_path / "x.npz"
    bad.write_bytes(state_bytes({"a": 1}))
    with pytest.raises(RunFileError, match="not a run checkpoint"):
        load_state(Run(tiny(), "EDQD-M1", 0), bad)
    with pytest.raises(FileNotFoundError, match="no such file"):
        load_state(Run(tiny(), "EDQD-M1", 0), tmp_path / "missing.npz")


# --------------------------------------------------------------------------------------------------
# history.csv
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", TREATMENTS)
def test_history_has_one_sensible_row_per_generation(reference, name):
    d = reference[name][0]
    h = pd.read_csv(d / HISTORY_FILE)
    assert tuple(h.columns) == HISTORY_COLUMNS
    assert h["generation"].tolist() == list(range(GENS))
    assert h.loc[0, "active"] == N  # every robot is active in generation 0
    assert h["active"].between(0, N).all()
    assert (h["n_occ"] <= h["active"]).all()
    assert (h["n_occ"] >= 0).all()
    assert ((h["n_occ"] > 0) == (h["active"] > 0)).all()
    assert h["swarm_map_coverage"].between(0, 1).all()
    assert h["swarm_map_coverage"].is_monotonic_increasing  # LocalMaps are never cleared
    assert (h["qd_score"] >= 0).all()
    alive = h[h["active"] > 0]
    assert (alive["max_fitness"] >= alive["mean_fitness"]).all()
    assert (alive["mean_fitness"] >= 0).all()
    assert (h["tokens_group0"] >= 0).all()
    assert (h["tokens_group1"] >= 0).all()
    assert h.loc[0, "tokens_group0"] + h.loc[0, "tokens_group1"] > 0  # the tiny arena is crowded with tokens


def test_history_agrees_with_run_npz(reference):
    d = reference["EDQD-M3"][0]
    h = pd.read_csv(d / HISTORY_FILE).iloc[-1]
    z = read_run(d / RUN_FILE).arrays()
    act = z["active"]
    assert h["active"] == act.sum()
    cells = z["behaviour_cell"][act]
    assert h["n_occ"] == len({tuple(c) for c in cells})
    assert h["swarm_map_coverage"] == pytest.approx((z["swarm_map_fitness"] != EMPTY).mean(), rel=1e-5)
    sm = z["swarm_map_fitness"]
    assert h["qd_score"] == pytest.approx(sm[sm != EMPTY].sum(), rel=1e-5)
    tok = z["behaviour_tokens"]
    assert (h["tokens_group0"], h["tokens_group1"]) == (tok[:, 0].sum(), tok[:, 1].sum())
    if act.any():
        assert h["max_fitness"] == z["behaviour_fitness"][act].max()


# --------------------------------------------------------------------------------------------------
# run.npz
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", TREATMENTS)
def test_run_npz_holds_every_documented_key_with_its_shape(reference, name):
    z = read_run(reference[name][0] / RUN_FILE).arrays()
    assert set(z) == set(RUN_KEYS)
    b, w = 15, SIM.n_weights
    shapes = {"localmap_fitness": (N, b, b), "localmap_position": (N, b, b, 2), "active": (N,),
              "behaviour_position": (N, 2), "behaviour_cell": (N, 2), "behaviour_fitness": (N,),
              "behaviour_tokens": (N, 2), "swarm_map_fitness": (b, b), "swarm_map_position": (b, b, 2),
              "swarm_map_genome": (b, b, w), "swarm_map_sigma": (b, b), "swarm_map_robot": (b, b),
              "swarm_map_birth": (b, b), "genome": (N, w), "sigma": (N,), "treatment": (), "seed": (),
              "generations": (), "config_json": ()}
    assert {k: z[k].shape for k in RUN_KEYS} == shapes
    assert z["active"].dtype == bool
    # positions in double, as the authors keep them (authors-code §10.3); the cells are binned from them
    assert {k: z[k].dtype for k in ("localmap_position", "swarm_map_position", "behaviour_position")} == {
        "localmap_position": np.float64, "swarm_map_position": np.float64, "behaviour_position": np.float64}
    np.testing.assert_array_equal(z["behaviour_cell"], np.floor(z["behaviour_position"]))
    assert np.issubdtype(z["behaviour_cell"].dtype, np.integer)
    assert z["behaviour_cell"].min() >= 0
    assert z["behaviour_cell"].max() < b
    assert str(z["treatment"]) == name
    assert int(z["seed"]) == 0
    assert int(z["generations"]) == GENS
    assert json.loads(str(z["config_json"])) == json.loads(json.dumps(tiny().simulation_dict()))
    # every robot has inserted at least once; the swarm-map is the cell-wise best of the LocalMaps
    assert np.all((z["localmap_fitness"] != EMPTY).any(axis=(1, 2)))
    np.testing.assert_array_equal(z["swarm_map_fitness"], z["localmap_fitness"].max(axis=0))
    filled = z["swarm_map_fitness"] != EMPTY
    assert np.all(z["swarm_map_robot"][filled] >= 0)
    assert np.all(np.abs(z["swarm_map_genome"]) <= 1)


def test_read_run_names_a_truncated_file(tmp_path, reference):
    data = reference["EDQD-R"][1][0]
    bad = tmp_path / "cut" / RUN_FILE
    bad.parent.mkdir()
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match=str(bad)):
        read_run(bad)


def test_read_run_names_a_missing_file_and_a_missing_key(tmp_path):
    with pytest.raises(RunFileError, match=r"nowhere.*run\.npz.*missing"):
        read_run(tmp_path / "nowhere" / RUN_FILE)
    partial = tmp_path / "partial.npz"
    np.savez(partial, localmap_fitness=np.zeros((1, 15, 15)))
    with pytest.raises(RunFileError, match=r"partial\.npz.*lacks.*'active'"):
        read_run(partial)


def test_full_size_run_files_are_small(tmp_path):
    """The paper's 200 robots: a short run, then the same outputs with every map cell filled."""
    cfg = RunConfig(lifetime=50, generations=2)
    run(cfg, "EDQD-M3", 0, tmp_path)
    assert (tmp_path / RUN_FILE).stat().st_size < 5_000_000
    assert (tmp_path / HISTORY_FILE).stat().st_size < 10_000
    z = read_run(tmp_path / RUN_FILE).arrays()
    assert z["localmap_fitness"].shape == (200, 15, 15)
    assert z["genome"].shape == (200, 126)
    # worst case for the size: every LocalMap full of incompressible values
    r = Run(cfg, "EDQD-M3", 0)
    r.step_generation()
    rng = np.random.default_rng(0)
    for arr in r.evolution.maps.arrays():
        arr[...] = rng.random(arr.shape) * 10
    full = tmp_path / "full"
    run_module.write_outputs(r, r.collect_and_insert(), full)
    assert (full / RUN_FILE).stat().st_size < 5_000_000


# --------------------------------------------------------------------------------------------------
# bad input, before any work
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "seed", "match"), [
    ("EDQD-X", 0, r"treatment: got 'EDQD-X', allowed: \['EDQD-R'"),
    ("edqd-r", 0, r"treatment: got 'edqd-r'"),
    ("EDQD-R", -1, r"seed: got -1, allowed: an integer >= 0"),
    ("EDQD-R", 1.5, r"seed: got 1\.5"),
    ("EDQD-R", True, r"seed: got True"),
    ("EDQD-R", "3", r"seed: got '3'"),
])
def test_bad_treatment_or_seed_is_refused_before_any_work(tmp_path, monkeypatch, name, seed, match):
    def no_swarm(*a, **k):
        raise AssertionError("the simulator was built before the input was checked")

    monkeypatch.setattr(run_module, "Swarm", no_swarm)
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=match):
        run(tiny(), name, seed, out)
    assert not out.exists()


# --------------------------------------------------------------------------------------------------
# Q6: received maps as copies (the paper's reading)
# --------------------------------------------------------------------------------------------------


def test_received_map_copies_keep_the_swarm_alive(tmp_path):
    run(tiny(evo={"received_maps_live": False}), "EDQD-M1", 0, tmp_path)
    h = pd.read_csv(tmp_path / HISTORY_FILE)
    assert (h["active"] > 0).all()



@pytest.mark.parametrize("name", ["EDQD-M3", "EDQD-M2", "mEDEA-fps"])
def test_compact_maps_round_trip_exactly_and_store_shared_entries_once(name):
    from edqd.maps import LocalMaps
    from edqd.run import Run

    r = Run(tiny(), name, 1)
    for _ in range(4):
        r.step_generation()
    for maps in (r.evolution.maps, r.evolution.memory):
        c = maps.compact()
        back = LocalMaps.empty(maps.n_robots, maps.n_weights, maps.n_bins)
        back.load_compact(c)
        for k, v in maps.as_dict().items():
            np.testing.assert_array_equal(back.as_dict()[k], v, err_msg=k)
        n_filled = int((maps.fitness != -1).sum())
        assert len(c["index"]) == n_filled
        assert len(c["entries"]) <= n_filled
    if name == "EDQD-M3":  # the LocalMaps hold copies of each other's elites
        c = r.evolution.maps.compact()
        assert len(c["entries"]) < len(c["index"])
        # a checkpoint of the float32-position layout (two 32-bit words fewer per entry) is refused, not misread
        old = {**c, "entries": np.delete(c["entries"], [1, 3], axis=1)}
        with pytest.raises(ValueError, match="stored positions in float32"):
            LocalMaps.empty(r.evolution.maps.n_robots, r.evolution.maps.n_weights).load_compact(old)


def test_compact_maps_are_exact_when_the_hash_collides(monkeypatch):
    """Every entry hashed alike: the exact check finds the collision and the rows are sorted instead."""
    from edqd.maps import LocalMaps, _store

    r = Run(tiny(), "EDQD-M3", 1)
    for _ in range(4):
        r.step_generation()
    maps = r.evolution.maps
    honest = maps.compact()
    monkeypatch.setattr(_store, "_add_word_hash", lambda h, cells, words, mult: None)  # h stays 0: one group
    c = maps.compact()
    assert len(c["entries"]) == len(honest["entries"]) > 1
    back = LocalMaps.empty(maps.n_robots, maps.n_weights, maps.n_bins)
    back.load_compact(c)
    for k, v in maps.as_dict().items():
        np.testing.assert_array_equal(back.as_dict()[k], v, err_msg=k)


def test_history_csv_writes_the_bytes_pandas_wrote():
    """history.csv no longer goes through pandas (kept out of the run jobs): the same text, edge cases too."""
    import pandas as pd

    from edqd.run import HISTORY_COLUMNS, history_csv

    rng = np.random.default_rng(3)
    floats = [0.0, -0.0, 1.0, 19.0, 1 / 3, 2.5e-7, 123456789.0, 1e21, float("nan"), float("inf"), 0.1375]
    rows = []
    for g in range(40):
        row = {c: int(rng.integers(0, 500)) for c in HISTORY_COLUMNS}
        for c in ("mean_fitness", "max_fitness", "swarm_map_coverage", "qd_score"):
            row[c] = floats[(g + len(c)) % len(floats)] if g % 3 else float(rng.random() * 10.0 ** rng.integers(-3, 6))
        row["active"] = np.int64(row["active"])  # numpy integers are integers too
        rows.append(row)
    expected = pd.DataFrame(rows, columns=list(HISTORY_COLUMNS)).to_csv(index=False, float_format="%.6g")
    assert history_csv(rows) == expected
    assert history_csv([]) == pd.DataFrame([], columns=list(HISTORY_COLUMNS)).to_csv(index=False)
    assert ",," in expected  # NaN is an empty field: the test covers it


def test_a_key_added_to_state_dict_needs_no_code_in_the_format_or_its_checks(tmp_path, monkeypatch, caplog, reference):
    """Another part may add a key of nested arrays to ``state_dict``: checkpoints hold it and resume as before."""
    real = Run.state_dict

    def with_archive(self):
        d = real(self)
        d["archive"] = {"genomes": np.full((self.generation, 4), 0.5), "meta": [{"born": np.arange(2)}]}
        return d

    monkeypatch.setattr(Run, "state_dict", with_archive)
    with monkeypatch.context() as m:
        kill_at(m, 3)
        with pytest.raises(KilledError):
            run(tiny(), "EDQD-M3", 0, tmp_path)
    assert load_state_file(tmp_path / CHECKPOINT_FILE)["archive"]["genomes"].shape == (2, 4)
    with caplog.at_level(logging.INFO, logger="edqd.run"):
        run(tiny(), "EDQD-M3", 0, tmp_path)
    assert "resumed EDQD-M3 seed 0" in caplog.text
    assert "WARNING" not in caplog.text
    assert outputs(tmp_path) == reference["EDQD-M3"][1]


def _leaves(x, path=()):
    """Every path into a state: dict keys, the first items of lists."""
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(x, list):
        for i, v in enumerate(x[:1]):
            yield from _leaves(v, (*path, i))
        yield path
    else:
        yield path


@pytest.mark.parametrize("bad", [None, "x", -1, 10**40, float("nan"), [], np.zeros((2, 2)), np.full(3, -5)],
                         ids=repr)
def test_any_field_of_a_checkpoint_replaced_is_a_named_run_file_error(tmp_path, bad):
    """Every field of a checkpoint set to a wrong value: check_state (or the load after it) refuses it naming
    the file, never an unexpected error of the simulator or a crash in its kernels."""
    import copy

    cfg = tiny()
    r = Run(cfg, "EDQD-M3", 0)
    for _ in range(3):
        r.step_generation()
    base = r.state_dict()
    path = tmp_path / CHECKPOINT_FILE
    refused = 0
    for leaf in _leaves(base):
        if leaf[0] in ("version", "digest", "treatment", "seed"):  # who it is: check_out's and load_state's checks
            continue
        if len(leaf) == 3 and leaf[0] == "history" and isinstance(bad, float) and leaf[-1] not in (
                "generation", "active", "n_occ", "tokens_group0", "tokens_group1"):
            continue  # NaN is a history's float when no robot is active
        d = copy.deepcopy(base)
        parent = d
        for k in leaf[:-1]:
            parent = parent[k]
        parent[leaf[-1]] = bad
        path.write_bytes(state_bytes(d))
        with pytest.raises(RunFileError, match=rf"^{path}: "):
            run_module.load_checked(Run(cfg, "EDQD-M3", 0), load_state_file(path), path, 4, cfg.lifetime)
        refused += 1
    assert refused > 60
