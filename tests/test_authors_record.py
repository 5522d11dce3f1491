"""The authors' measurements a run records (edqd.authors_record): the elite map's schedule and ranking, eog cells."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from edqd import authors_record as ar
from edqd._io import RunFileError
from edqd.config import RunConfig
from edqd.evo import EvoConfig, Evolution, treatment
from edqd.maps import EMPTY, LocalMaps, merge_all, swarm_map, tiebreak
from edqd.run import FINAL_STATE_FILE, HISTORY_FILE, RUN_FILE, Run, run
from edqd.sim import SimConfig, SimState, Swarm

SIM = SimConfig(n_robots=6, token_counts=(4, 4), arena_radius=60.0, robot_init_area=(460, 460, 80, 80),
                token_init_size=(120, 120))
# lifetime 4: the updates fall at 3 + 5 k, so generation 6 has none (as generation 802 at the paper's 800)
L, GENS = 4, 9


def tiny(lifetime: int = L, generations: int = GENS) -> RunConfig:
    return RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=60.0), lifetime=lifetime, generations=generations,
                     checkpoint_every=2, log_every=100)


def md5(path) -> str:
    return hashlib.md5(path.read_bytes()).hexdigest()


# ---------------------------------------------------------------------- the schedule
def test_update_iterations_at_the_papers_lifetime_are_the_authors():
    it = ar.elite_update_iteration
    assert [it(g, 800) for g in (0, 1, 2, 3, 4)] == [-1, -1, 1600, 2401, 3202]
    assert it(801, 800) == 641599  # the last offset of a generation, 799
    assert it(802, 800) == -1  # the cycle of 801 skips this generation
    assert it(803, 800) == 642400  # then back at the boundary iteration
    assert it(1000, 800) == 800197
    assert [it(g, 4) for g in range(9)] == [-1, -1, 8, 13, 18, 23, -1, 28, 33]


@pytest.mark.parametrize("lifetime", [2, 4, 7, 800])
def test_every_update_falls_in_the_generation_that_holds_it_and_no_other(lifetime):
    updates = {lifetime - 1 + (lifetime + 1) * k for k in range(1, 4000)}
    found = {}
    for g in range(3000):
        it = ar.elite_update_iteration(g, lifetime)
        if it != -1:
            assert lifetime * g <= it < lifetime * (g + 1)
            found[g] = it
    horizon = 3000 * lifetime
    assert set(found.values()) == {u for u in updates if u < horizon}


# ---------------------------------------------------------------------- the ranking: a running best
def one_cell_maps(n: int, entries: list[tuple[int, int, int, float, tuple[float, float]]]) -> LocalMaps:
    """``n`` maps of 2 weights with entries (row, i, j, fitness, position); genome = (fitness, row)."""
    m = LocalMaps.empty(n, 2)
    for r, i, j, f, p in entries:
        m.fitness[r, i, j] = f
        m.position[r, i, j] = p
        m.genome[r, i, j] = (f, r)
        m.robot[r, i, j] = r
    return m


def test_a_later_worse_localmap_does_not_lower_the_elite_map():
    elite = LocalMaps.empty(1, 2)
    merge_all(elite, one_cell_maps(2, [(0, 1, 2, 5.0, (1.5, 2.5)), (1, 0, 0, 1.0, (0.5, 0.5))]))
    later = one_cell_maps(2, [(1, 1, 2, 3.0, (1.5, 2.5)), (0, 0, 0, 4.0, (0.2, 0.7))])
    changed = merge_all(elite, later)
    assert changed == 1  # only cell (0, 0), where the later map is better
    assert elite.fitness[0, 1, 2] == 5.0
    assert tuple(elite.genome[0, 1, 2]) == (5.0, 0.0)
    assert elite.fitness[0, 0, 0] == 4.0
    assert elite.robot[0, 0, 0] == 0
    assert np.all(elite.fitness[0] >= later.fitness.max(axis=0))


def test_an_equal_fitness_replaces_the_elite_only_on_a_smaller_tie_break():
    """Authors-code §12: no epsilon; on exactly equal fitness the smaller (mis-scaled) tie-break wins."""
    near, far = (1.0 + 1 / 14, 2.0), (1.02, 2.03)  # near a multiple of 1/14 in both, and not
    assert tiebreak(*near) < tiebreak(*far)
    elite = LocalMaps.empty(1, 2)
    merge_all(elite, one_cell_maps(1, [(0, 1, 2, 3.0, far)]))
    assert merge_all(elite, one_cell_maps(1, [(0, 1, 2, 3.0, near)])) == 1
    assert tuple(elite.position[0, 1, 2]) == near
    assert merge_all(elite, one_cell_maps(1, [(0, 1, 2, 3.0, far)])) == 0  # and back: no
    assert merge_all(elite, one_cell_maps(1, [(0, 1, 2, 2.0, near)])) == 0  # one less: no (the insert's eps 1 would)
    assert tuple(elite.position[0, 1, 2]) == near


def test_merge_all_into_an_empty_map_is_the_swarm_map():
    maps = one_cell_maps(3, [(0, 1, 2, 5.0, (1.5, 2.5)), (2, 1, 2, 5.0, (1.5, 2.5)), (1, 3, 3, 0.0, (3.1, 3.9))])
    elite = LocalMaps.empty(1, 2)
    merge_all(elite, maps)
    sm = swarm_map(maps)
    for a, b in zip(elite.arrays(), sm.arrays(), strict=True):
        np.testing.assert_array_equal(a, b)
    assert elite.robot[0, 1, 2] == 0  # a full tie keeps the map merged first
    with pytest.raises(ValueError, match="one map"):
        merge_all(maps, maps)


def test_the_log_updates_only_where_the_schedule_says_and_the_end_state_is_not_written():
    log = ar.AuthorsLog(2, 2, 15, LocalMaps.empty(1, 2).rule, lifetime=L)
    maps = one_cell_maps(2, [(0, 1, 2, 5.0, (1.5, 2.5))])
    log.after_boundary(1, maps)  # generation 1: no update
    assert np.all(log.elite.fitness == EMPTY)
    log.after_boundary(2, maps)
    assert log.elite.fitness[0, 1, 2] == 5.0
    assert log.history_rows(3)["elite_update_iteration"].tolist() == [-1, -1, 8]
    better = one_cell_maps(2, [(1, 1, 2, 9.0, (1.5, 2.5))])
    end, last = log.elite_at_end(better, 6)  # generation 6 has no update: the end adds nothing
    assert (end.fitness[0, 1, 2], last) == (5.0, 8)
    end, last = log.elite_at_end(better, 7)
    assert (end.fitness[0, 1, 2], last) == (9.0, 28)
    assert log.elite.fitness[0, 1, 2] == 5.0  # the log itself is unchanged


# ---------------------------------------------------------------------- the eog cell: start-position normaliser
def test_a_robot_whose_start_and_end_fall_in_different_distance_bins():
    """Start at the centre (D = 500), end at the rim (D = 980): distance 480 is bin 13 by the start, 7 by the end."""
    ev = Evolution(EvoConfig(), treatment("EDQD-M3"), 1, 2, 0)
    tokens, max_dist = np.array([[3, 1]]), np.array([480.0])
    start, end = np.array([[500.0, 500.0]]), np.array([[500.0, 980.0]])
    cells = ar.eog_cells(tokens, max_dist, start, ev.descriptor)
    assert cells.tolist() == [[10, 13]]  # ratio 0.75 -> floor(10.875); 480/500 * 14.5 = 13.92
    b = ev.behaviours(tokens, np.zeros(1), max_dist, np.ones(1, bool), end, start)
    assert b.cell.tolist() == [[10, 7]]  # the insert's cell, end-normalised (Q1): 480/980 * 14.5 = 7.10
    from edqd.analysis import eog_n_occ, n_occ
    two = np.vstack([cells, [[10, 7]]])
    assert eog_n_occ(two, np.array([True, True])) == 2
    assert n_occ(np.vstack([b.cell, b.cell]), np.array([True, True])) == 1


# ---------------------------------------------------------------------- in a run
def test_splitting_a_lifetime_before_its_last_iteration_keeps_the_bytes():
    genomes = Evolution(EvoConfig(dist_norm_radius=60.0), treatment("EDQD-M3"), 6, SIM.n_weights, 3).initial_genomes(
        6, SIM.n_weights)
    a, b = Swarm(SIM, 3, genomes=genomes.copy()), Swarm(SIM, 3, genomes=genomes.copy())
    a.step(40)
    b.step(39)
    b.step(1)
    for f in SimState.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(a.state, f), getattr(b.state, f), err_msg=f)
    assert a.iteration == b.iteration
    assert a.rng_order.bit_generator.state == b.rng_order.bit_generator.state
    assert a.rng_tokens.bit_generator.state == b.rng_tokens.bit_generator.state


def test_the_eog_cells_are_those_before_the_lifetimes_last_iteration_with_the_start_normaliser():
    cfg = tiny(lifetime=30, generations=1)
    r = Run(cfg, "EDQD-M3", 5)
    r.step_generation()
    ref = Run(RunConfig(sim=SIM, evo=EvoConfig(dist_norm_radius=60.0, dist_norm_from_end_position=False),
                        lifetime=30, generations=1), "EDQD-M3", 5)
    ref.boundary()
    ref.swarm.step(29)  # iteration 29's pre-step: 29 iterations done
    st = ref.swarm.state
    b = ref.evolution.behaviours(st.tokens, st.fitness, st.max_dist, st.active, ref.swarm.robot_pos, st.start)
    np.testing.assert_array_equal(r.authors.eog_cell, b.cell)
    assert r.authors.columns["n_occ_eog"] == [len({tuple(c) for c in b.cell[st.active]})]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("authors")
    snaps: dict[int, np.ndarray] = {}
    real = ar.AuthorsLog.after_boundary

    def spy(self, g, maps):
        snaps[g] = maps.fitness.max(axis=0).copy()
        real(self, g, maps)

    ar.AuthorsLog.after_boundary = spy
    try:
        run(tiny(), "EDQD-R", 2, out)
    finally:
        ar.AuthorsLog.after_boundary = real
    return out, snaps


def test_a_run_records_the_elite_map_at_the_authors_points(uninterrupted):
    out, snaps = uninterrupted
    rec = ar.read_authors(out)
    want = [ar.elite_update_iteration(g, L) for g in range(GENS)]
    assert rec.elite_update_iteration.tolist() == want
    assert want[6] == -1
    assert rec.elite_changed[6] == -1
    assert rec.elite_filled_cells[6] == -1
    # the elite map is the running best of the maps at the update points and the end (generation 9 has one)
    from edqd.record import read_run
    final = read_run(out / RUN_FILE)
    seen = [snaps[g] for g in range(1, GENS) if want[g] != -1] + [final.localmap_fitness.max(axis=0)]
    np.testing.assert_array_equal(rec.elite_fitness, np.maximum.reduce(seen))
    assert rec.elite_last_update_iteration == ar.elite_update_iteration(GENS, L) == 38
    assert np.all(rec.elite_fitness >= final.swarm_map_fitness)
    assert rec.eog_generation == GENS - 1
    assert rec.recorded_from == 0
    assert rec.n_occ_eog.min() >= 1
    assert rec.elite_map().fitness.shape == (1, 15, 15)


def test_a_resumed_run_writes_the_same_authors_bytes(uninterrupted, tmp_path, monkeypatch):
    out, _ = uninterrupted
    real = Run.step_generation

    def killed(self):
        if self.generation == 5:
            raise KeyboardInterrupt
        real(self)

    monkeypatch.setattr(Run, "step_generation", killed)
    with pytest.raises(KeyboardInterrupt):
        run(tiny(), "EDQD-R", 2, tmp_path)
    monkeypatch.setattr(Run, "step_generation", real)
    run(tiny(), "EDQD-R", 2, tmp_path)
    for name in (ar.AUTHORS_FILE, ar.AUTHORS_HISTORY_FILE, RUN_FILE, HISTORY_FILE):
        assert md5(tmp_path / name) == md5(out / name), name


def test_a_run_without_its_authors_files_is_not_complete(uninterrupted, tmp_path):
    out, _ = uninterrupted
    run(tiny(), "EDQD-R", 2, tmp_path)
    (tmp_path / ar.AUTHORS_FILE).unlink()
    run(tiny(), "EDQD-R", 2, tmp_path)
    for name in (ar.AUTHORS_FILE, RUN_FILE, FINAL_STATE_FILE):
        assert md5(tmp_path / name) == md5(out / name), name


def test_a_state_of_an_older_edqd_records_from_where_it_resumes(caplog):
    r = Run(tiny(), "EDQD-R", 2)
    for _ in range(3):
        r.step_generation()
    d = r.state_dict()
    assert set(d["authors"]["elite"]) == {"fitness", "position", "genome", "sigma", "robot", "birth"}
    for v in d["authors"].values():  # arrays and plain ints only (the state's serializer's contract)
        assert isinstance(v, (np.ndarray, int, dict))
    del d["authors"]
    r2 = Run(tiny(), "EDQD-R", 2)
    r2.load_state_dict(d)
    assert "without the authors' measurements" in caplog.text
    r2.step_generation()
    rows = r2.authors.history_rows(4)
    assert rows["n_occ_eog"][:3].tolist() == [-1, -1, -1]
    assert rows["n_occ_eog"][3] >= 1
    assert r2.authors.recorded_from == 3


def test_read_authors_names_a_missing_or_damaged_file(uninterrupted, tmp_path):
    out, _ = uninterrupted
    with pytest.raises(RunFileError, match=r"authors\.npz"):
        ar.read_authors(tmp_path)
    (tmp_path / ar.AUTHORS_FILE).write_bytes((out / ar.AUTHORS_FILE).read_bytes())
    with pytest.raises(RunFileError, match=r"authors_history\.csv: missing"):
        ar.read_authors(tmp_path)
    lines = (out / ar.AUTHORS_HISTORY_FILE).read_text().splitlines()
    (tmp_path / ar.AUTHORS_HISTORY_FILE).write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(RunFileError, match="one row per generation"):
        ar.read_authors(tmp_path)
    rec = ar.read_authors(out)
    rec.write(tmp_path)  # the reader's record writes the same bytes
    for name in (ar.AUTHORS_FILE, ar.AUTHORS_HISTORY_FILE):
        assert md5(tmp_path / name) == md5(out / name)
    assert (out / ar.AUTHORS_HISTORY_FILE).read_text().splitlines()[0] == ",".join(ar.AUTHORS_HISTORY_COLUMNS)
    assert lines[1] == f"0,{rec.n_occ_eog[0]},,,"  # no update in generation 0: empty fields


def test_the_update_sees_the_maps_after_the_boundarys_selection_and_moves(monkeypatch):
    """The authors' post-step update: after generation g's inserts, selection and moves, at iteration L g + 1."""
    seen = []
    real = ar.AuthorsLog.after_boundary

    def spy(self, g, maps):
        seen.append((g, r.swarm.iteration, r.generation))
        real(self, g, maps)

    monkeypatch.setattr(ar.AuthorsLog, "after_boundary", spy)
    r = Run(tiny(), "EDQD-M3", 1)
    for _ in range(4):
        r.step_generation()
    assert seen == [(g, L * g + 1, g + 1) for g in (1, 2, 3)]
    filled = r.authors.history_rows(4)["elite_filled_cells"]
    assert filled.tolist()[:2] == [-1, -1]
    assert filled[3] >= filled[2] >= 1  # a running best never loses a cell
