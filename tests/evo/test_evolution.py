"""The five treatments at the generation boundary (edqd.evo.Evolution, evo/_evolution.py; authors-code §9, §13-§15;
quirks Q1, Q9, Q11, Q12, Q14-Q16).

Most tests drive ``Evolution.select`` directly on hand-made contact matrices and maps. Every
parent genome is a constant vector (all genes equal to a label value) and mutation is tiny
(sigma 0.001), so the parent of a child is the label nearest to the child's mean gene. A few tests
run the real boundary (``Run`` on a hand-made arena) to check what the simulator and the driver add:
inactive robots stand still, the insert of inactive robots (Q9) and the distance normaliser (Q1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from edqd.config import RunConfig
from edqd.evo import EvoConfig, Evolution, contacts_from_pairs, treatment
from edqd.maps import EMPTY, LocalMaps, insert_single
from edqd.run import Run
from edqd.sim import SimConfig, Swarm

G = 6  # genome length of the hand-made maps (Evolution does not care about the simulator's 126)
TINY_SIGMA = {"sigma_ref": 0.001, "sigma_min": 0.001}
EDQD = ("EDQD-R", "EDQD-M1", "EDQD-M2", "EDQD-M3")
ALL = (*EDQD, "mEDEA-fps")
IT = 1600  # the boundary iteration handed to select (generation 2 with lifetime 800)

# labels: the constant gene value of each hand-made parent genome
A, A2, B, B2, B3, C = 0.1, 0.2, 0.5, 0.6, 0.7, -0.4


# --------------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------------


def make_evo(name: str, n: int = 3, seed: int = 0, **evo) -> Evolution:
    cfg = EvoConfig(**{**TINY_SIGMA, **evo})
    return Evolution(cfg, treatment(name), n, G, seed)


def put(maps: LocalMaps, r: int, cell: tuple[int, int], value: float, fitness: float = 1.0, rid: int | None = None):
    """Store in row r of ``maps`` an entry at ``cell`` whose genome is all ``value``."""
    p = (cell[0] + 0.5, cell[1] + 0.5)
    stored = insert_single(maps, r, fitness, p, np.full(G, value, np.float32), 0.001, r if rid is None else rid, 0)
    assert stored


@dataclass
class Outcome:
    genome: np.ndarray
    active: np.ndarray
    start: np.ndarray
    position: np.ndarray
    max_dist: np.ndarray


def select(ev: Evolution, n: int, contacts=(), *, fit=None, genome=None, active=None, order=None, it: int = IT,
           max_dist: float = 7.0) -> Outcome:
    """One boundary's selection: ``contacts`` are (sender, receiver) pairs, ``fit`` {(receiver, sender): f}."""
    genome = np.zeros((n, G)) if genome is None else np.array(genome, float)
    active = np.ones(n, bool) if active is None else np.array(active, bool)
    order = np.arange(n, dtype=np.int64) if order is None else np.asarray(order, np.int64)
    start = np.zeros((n, 2))
    position = 100.0 + np.arange(2 * n, dtype=float).reshape(n, 2)
    md = np.full(n, max_dist)
    ev.select(order, it, contacts_from_pairs(n, contacts, fit), genome, active, start, position, md)
    return Outcome(genome, active, start, position, md)


def parent_of(child: np.ndarray, labels=(A, A2, B, B2, B3, C)) -> float:
    """The label whose constant genome the child is a small mutation of."""
    d = [float(np.max(np.abs(child - v))) for v in labels]
    k = int(np.argmin(d))
    assert d[k] < 0.01, f"child {child} is no small mutation of any of {labels}"
    return labels[k]


def draws(make, run, n_seeds: int = 300) -> list[float]:
    """Parents of robot 2's child over many seeds: ``make(seed)`` -> Evolution, ``run(ev)`` -> Outcome."""
    out = []
    for seed in range(n_seeds):
        ev = make(seed)
        o = run(ev)
        assert o.active[2]
        out.append(parent_of(o.genome[2]))
    return out


def frac(xs, value) -> float:
    return float(np.mean([x == value for x in xs]))


# --------------------------------------------------------------------------------------------------
# EDQD-R: one received map, then one of its filled cells (authors-code §13.2)
# --------------------------------------------------------------------------------------------------


def _one_vs_three(name: str, seed: int) -> Evolution:
    """Sender 0's map holds one cell (A); sender 1's map three others (B, B2, B3); receiver 2."""
    ev = make_evo(name, seed=seed)
    put(ev.maps, 0, (1, 1), A)
    put(ev.maps, 1, (3, 3), B)
    put(ev.maps, 1, (4, 4), B2)
    put(ev.maps, 1, (5, 5), B3)
    return ev


def test_r_picks_one_received_map_uniformly_then_one_of_its_cells():
    parents = draws(lambda s: _one_vs_three("EDQD-R", s), lambda ev: select(ev, 3, [(0, 2), (1, 2)]), 400)
    assert set(parents) <= {A, B, B2, B3}  # every parent is an entry of exactly one sender's map
    # a map first, uniformly: the single entry of map 0 wins half the time (a merge would give 1/4)
    assert frac(parents, A) == pytest.approx(0.5, abs=0.08)
    for b in (B, B2, B3):
        assert frac(parents, b) == pytest.approx(1 / 6, abs=0.06)


def test_r_can_pick_an_entry_that_a_merge_would_hide():
    """Both maps hold the same cell: R takes either sender's entry, M1 only the fitter one."""

    def make(name):
        def f(seed):
            ev = make_evo(name, seed=seed)
            put(ev.maps, 0, (2, 2), A, fitness=1.0)
            put(ev.maps, 1, (2, 2), B, fitness=5.0)
            return ev
        return f

    r = draws(make("EDQD-R"), lambda ev: select(ev, 3, [(0, 2), (1, 2)]), 200)
    assert 0.35 < frac(r, A) < 0.65
    m1 = draws(make("EDQD-M1"), lambda ev: select(ev, 3, [(0, 2), (1, 2)]), 50)
    assert set(m1) == {B}


# --------------------------------------------------------------------------------------------------
# EDQD-M1: a fresh merged map every generation (authors-code §13.3)
# --------------------------------------------------------------------------------------------------


def test_m1_selects_uniformly_from_the_merge_of_all_received_maps():
    parents = draws(lambda s: _one_vs_three("EDQD-M1", s), lambda ev: select(ev, 3, [(0, 2), (1, 2)]), 400)
    assert set(parents) == {A, B, B2, B3}  # the one cell only sender 0 has is selectable
    for v in (A, B, B2, B3):
        assert frac(parents, v) == pytest.approx(0.25, abs=0.07)


def test_m1_merge_keeps_the_fitter_entry_per_cell_and_cells_of_either_sender():
    def make(seed):
        ev = make_evo("EDQD-M1", seed=seed)
        put(ev.maps, 0, (2, 2), A, fitness=2.0)  # beaten by sender 1 in the merge
        put(ev.maps, 0, (6, 1), A2)  # only sender 0 has this cell
        put(ev.maps, 1, (2, 2), B, fitness=5.0)
        put(ev.maps, 1, (9, 3), B2)  # only sender 1 has this cell
        return ev

    parents = draws(make, lambda ev: select(ev, 3, [(0, 2), (1, 2)]), 200)
    assert set(parents) == {A2, B, B2}


def _two_generations(name: str, seed: int, **evo) -> tuple[Evolution, Outcome]:
    """Generation g: robot 2 hears only sender 0 (cell A); generation g+1: only sender 1 (cell B)."""
    ev = make_evo(name, seed=seed, **evo)
    put(ev.maps, 0, (1, 1), A)
    put(ev.maps, 1, (3, 3), B)
    select(ev, 3, [(0, 2)], it=800)
    return ev, select(ev, 3, [(1, 2)], it=1600)


def test_m1_keeps_no_map_between_generations():
    for seed in range(60):
        ev, o = _two_generations("EDQD-M1", seed)
        assert parent_of(o.genome[2]) == B  # what came from sender 0 a generation ago is gone
    assert np.all(ev.memory.fitness == EMPTY)  # nothing accumulates anywhere


# --------------------------------------------------------------------------------------------------
# EDQD-M2: the persistent MemoryMap (authors-code §13.4, Q14)
# --------------------------------------------------------------------------------------------------


def test_m2_memory_map_persists_across_generations():
    parents = []
    for seed in range(200):
        ev, o = _two_generations("EDQD-M2", seed)
        parents.append(parent_of(o.genome[2]))
        mem = ev.memory.fitness[2]
        assert mem[1, 1] != EMPTY
        assert mem[3, 3] != EMPTY
        assert ev.memory.genome[2, 1, 1, 0] == np.float32(A)  # a copy of sender 0's entry
    # entries received in generation g are still selected in g + 1, when only sender 1 was heard
    assert set(parents) == {A, B}
    assert frac(parents, A) == pytest.approx(0.5, abs=0.1)


def test_m2_memory_map_holds_copies_not_views_of_the_senders_maps():
    ev, _ = _two_generations("EDQD-M2", 0)
    ev.maps.genome[0, 1, 1, :] = 0.9  # sender 0's LocalMap changes later
    assert ev.memory.genome[2, 1, 1, 0] == np.float32(A)


def test_m2_memory_map_survives_a_robot_going_inactive():
    parents = []
    for seed in range(120):
        ev = make_evo("EDQD-M2", seed=seed)
        put(ev.maps, 0, (1, 1), A)
        put(ev.maps, 1, (3, 3), B)
        o1 = select(ev, 3, [(0, 2)], it=800)
        o2 = select(ev, 3, [], genome=o1.genome, active=o1.active, it=1600)  # nothing received
        assert not o2.active[2]  # Q14: inactive although its MemoryMap is not empty
        assert ev.memory.fitness[2, 1, 1] != EMPTY  # ... and the MemoryMap is kept
        o3 = select(ev, 3, [(1, 2)], genome=o2.genome, active=[True, True, False], it=2400)
        assert o3.active[2]
        assert ev.birth[2] == 2400
        parents.append(parent_of(o3.genome[2]))
    assert A in parents  # an entry from before the inactive generation is still selectable
    assert B in parents


@pytest.mark.parametrize("name", ["EDQD-M2", "EDQD-M3"])
def test_memory_map_without_contact_keeps_the_robot_active_when_contact_is_not_required(name):
    """Q14 = False: a robot that heard nobody selects from its MemoryMap and stays active."""
    for seed in range(20):
        ev = make_evo(name, seed=seed, memory_map_requires_contact=False)
        put(ev.maps, 0, (1, 1), A)
        o1 = select(ev, 3, [(0, 2)], it=800)
        o2 = select(ev, 3, [], genome=o1.genome, active=[True, True, o1.active[2]], it=1600)
        assert o2.active[2]
        assert ev.birth[2] == 1600
        assert parent_of(o2.genome[2]) == A
        assert np.array_equal(o2.position[2], o2.start[2])  # a loaded genome restarts the lifetime
        # robots 0 and 1 heard nobody and their MemoryMaps are empty: they still go inactive
        assert not o2.active[0]
        assert not o2.active[1]


@pytest.mark.parametrize("name", ["EDQD-M2", "EDQD-M3"])
def test_memory_map_requires_contact_by_default(name):
    ev = make_evo(name)
    put(ev.maps, 0, (1, 1), A)
    o1 = select(ev, 3, [(0, 2)], it=800)
    o2 = select(ev, 3, [], genome=o1.genome, active=o1.active, it=1600)
    assert not o2.active[2]
    assert ev.birth[2] == 800


def test_paper_m3_has_no_memory_map_to_keep_a_robot_active():
    """m3_mode = "paper" (Q15) has no MemoryMap, so Q14 = False cannot keep a silent robot active."""
    ev = make_evo("EDQD-M3", m3_mode="paper", memory_map_requires_contact=False)
    put(ev.maps, 0, (1, 1), A)
    o1 = select(ev, 3, [(0, 2)], it=800)
    assert o1.active[2]
    o2 = select(ev, 3, [], genome=o1.genome, active=o1.active, it=1600)
    assert not o2.active[2]


# --------------------------------------------------------------------------------------------------
# EDQD-M3: the MemoryMap joins the LocalMap after selection (authors-code §13.5, Q15, Q16)
# --------------------------------------------------------------------------------------------------


def _three_maps(name: str, seed: int = 0, **evo) -> Evolution:
    """Sender 0: cell (1, 1) = A; sender 1: cell (3, 3) = B; receiver 2's own LocalMap: (5, 5) = C."""
    ev = make_evo(name, seed=seed, **evo)
    put(ev.maps, 0, (1, 1), A)
    put(ev.maps, 1, (3, 3), B)
    put(ev.maps, 2, (5, 5), C)
    return ev


@pytest.mark.parametrize(("name", "evo"), [("EDQD-M3", {}), ("EDQD-M3", {"m3_mode": "paper"})])
def test_m3_localmap_holds_the_others_elites_after_selection(name, evo):
    ev = _three_maps(name, **evo)
    select(ev, 3, [(0, 2), (1, 2)], order=[2, 0, 1])
    mine = ev.maps
    assert mine.fitness[2, 1, 1] != EMPTY
    assert mine.robot[2, 1, 1] == 0
    assert mine.fitness[2, 3, 3] != EMPTY
    assert mine.robot[2, 3, 3] == 1
    assert mine.fitness[2, 5, 5] != EMPTY
    assert mine.genome[2, 5, 5, 0] == np.float32(C)
    assert mine.genome[2, 1, 1, 0] == np.float32(A)
    assert mine.genome[2, 3, 3, 0] == np.float32(B)


@pytest.mark.parametrize("name", ["EDQD-R", "EDQD-M1", "EDQD-M2"])
def test_other_treatments_leave_the_localmap_to_the_robot_itself(name):
    ev = _three_maps(name)
    before = ev.maps.copy()
    select(ev, 3, [(0, 2), (1, 2)], order=[2, 0, 1])
    for a, b in zip(before.arrays(), ev.maps.arrays(), strict=True):
        assert np.array_equal(a, b)


def test_m3_default_never_selects_from_its_own_localmap():
    parents = draws(lambda s: _three_maps("EDQD-M3", s), lambda ev: select(ev, 3, [(0, 2), (1, 2)], order=[2, 0, 1]),
                    150)
    assert set(parents) == {A, B}  # include_local_map_in_select = False: C is never the parent


def test_paper_m3_selects_from_the_received_maps_merged_with_its_own_localmap():
    parents = draws(lambda s: _three_maps("EDQD-M3", s, m3_mode="paper"),
                    lambda ev: select(ev, 3, [(0, 2), (1, 2)], order=[2, 0, 1]), 300)
    assert set(parents) == {A, B, C}
    for v in (A, B, C):
        assert frac(parents, v) == pytest.approx(1 / 3, abs=0.09)


@pytest.mark.parametrize(("order", "can_get_b"), [([0, 2, 1], True), ([2, 0, 1], False)])
def test_m3_selection_is_sequential_in_the_update_order(order, can_get_b):
    """Q16: robot 0 hears 1 (cell B), robot 2 hears 0 (cell A). Robot 2 reads robot 0's live LocalMap,
    which holds B only if robot 0 selected (and absorbed its MemoryMap) earlier in the order."""
    parents = []
    for seed in range(80):
        ev = make_evo("EDQD-M3", seed=seed)
        put(ev.maps, 0, (1, 1), A)
        put(ev.maps, 1, (3, 3), B)
        o = select(ev, 3, [(1, 0), (0, 2)], order=order)
        parents.append(parent_of(o.genome[2]))
    assert (B in parents) == can_get_b
    assert A in parents


# --------------------------------------------------------------------------------------------------
# mEDEA-fps: fitness-proportionate choice among the received genomes (authors-code §13.7, Q12)
# --------------------------------------------------------------------------------------------------


def _sender_genomes(n: int, values: dict[int, float]) -> np.ndarray:
    g = np.zeros((n, G))
    for r, v in values.items():
        g[r] = v
    return g


def test_fps_prefers_fitter_senders():
    ev = make_evo("mEDEA-fps")
    put(ev.maps, 0, (1, 1), C)  # a LocalMap entry of sender 0: mEDEA does not select from maps
    parents = []
    for _ in range(2000):
        o = select(ev, 3, [(0, 2), (1, 2)], fit={(2, 0): 1.0, (2, 1): 9.0}, genome=_sender_genomes(3, {0: A, 1: B}))
        parents.append(parent_of(o.genome[2], (A, B, C)))
    assert C not in parents
    assert frac(parents, A) == pytest.approx(0.1, abs=0.025)


@pytest.mark.parametrize(("mode", "expected_low"), [("lowest_id", 1.0), ("uniform", 0.5)])
def test_fps_with_all_zero_fitness(mode, expected_low):
    """Q12: all fitness 0 picks the lowest sender id (authors) or uniformly (paper's reading)."""
    ev = make_evo("mEDEA-fps", n=5, fps_all_zero=mode)
    parents = []
    for _ in range(400):
        # senders 1 and 3 reach receiver 0; sender 3 comes first in the update order, 1 is the lower id
        o = select(ev, 5, [(3, 0), (1, 0)], genome=_sender_genomes(5, {1: A, 3: B}), order=[3, 0, 4, 2, 1])
        parents.append(parent_of(o.genome[0], (A, B)))
    assert frac(parents, A) == pytest.approx(expected_low, abs=0.08)


def test_fps_zero_fitness_sender_is_not_chosen_beside_a_fit_one():
    ev = make_evo("mEDEA-fps", n=4)
    for _ in range(300):
        o = select(ev, 4, [(1, 0), (2, 0)], fit={(0, 1): 0.0, (0, 2): 3.0}, genome=_sender_genomes(4, {1: A, 2: B}))
        assert parent_of(o.genome[0], (A, B)) == B


def test_fps_receivers_get_the_genome_the_sender_ran_not_its_new_one():
    """Robots 0 and 1 hear each other; 0 selects first and loads 1's genome; 1 still gets 0's old one."""
    ev = make_evo("mEDEA-fps", n=2)
    o = select(ev, 2, [(0, 1), (1, 0)], fit={(0, 1): 1.0, (1, 0): 1.0}, genome=_sender_genomes(2, {0: A, 1: B}),
               order=[0, 1])
    assert parent_of(o.genome[0], (A, B)) == B
    assert parent_of(o.genome[1], (A, B)) == A


def test_fps_child_sigma_comes_from_the_chosen_sender():
    ev = make_evo("mEDEA-fps", n=3, sigma_update_prob=0.0)
    ev.sigma[:] = [0.01, 0.3, 0.2]
    o = select(ev, 3, [(1, 0)], fit={(0, 1): 2.0}, genome=_sender_genomes(3, {1: A}))
    assert o.active[0]
    assert ev.sigma[0] == pytest.approx(0.3)  # sigma travels with the genome (authors-code §14)


# --------------------------------------------------------------------------------------------------
# inactive robots and re-activation (authors-code §9 step 4, §15, Q9, Q11)
# --------------------------------------------------------------------------------------------------


def _on_init_grid(g: np.ndarray) -> bool:
    """Values of the authors' initial weights: k / 400 - 1, k in 0..799 (authors-code §14)."""
    k = (g + 1.0) * 400.0
    return bool(np.all(np.abs(k - np.round(k)) < 1e-9) and np.all(g >= -1.0) and np.all(g < 1.0))


@pytest.mark.parametrize("name", ALL)
def test_robot_that_receives_nothing_goes_inactive_with_a_fresh_genome_and_keeps_its_sigma(name):
    ev = make_evo(name)
    put(ev.maps, 0, (1, 1), A)
    ev.sigma[:] = [0.01, 0.02, 0.25]
    ev.birth[:] = [800, 800, 800]
    o = select(ev, 3, [(0, 1)], fit={(1, 0): 1.0}, genome=_sender_genomes(3, {0: A, 1: A, 2: B}), max_dist=7.0)
    assert o.active[1]
    assert not o.active[2]
    assert not o.active[0]
    g = o.genome[2]
    assert not np.allclose(g, B)
    assert _on_init_grid(g)
    assert np.unique(g).size > 1
    assert ev.sigma[2] == 0.25  # Q11: sigma is kept
    assert o.max_dist[2] == 7.0  # Q9: the distance is stale, reset only by a successful load
    assert ev.birth[2] == 800  # the birth date changes only when a genome is loaded
    assert ev.birth[1] == IT


def test_going_inactive_with_the_alternative_switches():
    ev = make_evo("EDQD-M1", inactive_keep_sigma=False, inactive_stale_distance=False, sigma_ref=0.002)
    ev.sigma[:] = 0.25
    o = select(ev, 3, [], max_dist=7.0)
    assert not o.active.any()
    assert np.all(ev.sigma == 0.002)
    assert np.all(o.max_dist == 0.0)


@pytest.mark.parametrize("name", ALL)
def test_inactive_robot_that_receives_nothing_is_left_alone(name):
    ev = make_evo(name)
    ev.sigma[:] = 0.25
    genome = _sender_genomes(3, {0: A, 1: A2, 2: B})
    o = select(ev, 3, [], genome=genome, active=[False, False, False], max_dist=7.0)
    assert not o.active.any()
    assert np.array_equal(o.genome, genome)  # no second random genome
    assert np.all(ev.sigma == 0.25)
    assert np.all(o.max_dist == 7.0)
    assert np.all(ev.birth == 0)


@pytest.mark.parametrize("name", ALL)
def test_contact_reactivates_an_inactive_robot_with_birth_at_the_boundary(name):
    ev = make_evo(name)
    put(ev.maps, 0, (1, 1), A)
    o = select(ev, 3, [(0, 2)], fit={(2, 0): 1.0}, genome=_sender_genomes(3, {0: A, 2: C}),
               active=[True, True, False], it=2400, max_dist=7.0)
    assert o.active[2]
    assert ev.birth[2] == 2400
    assert parent_of(o.genome[2]) == A
    assert np.array_equal(o.start[2], o.position[2])
    assert o.max_dist[2] == 0.0


def test_received_map_that_is_empty_gives_nothing_to_select():
    """A contact whose map holds nothing cannot be selected from: the receiver goes inactive."""
    for name in EDQD:
        ev = make_evo(name)
        o = select(ev, 3, [(0, 2)])
        assert not o.active[2], name


# --------------------------------------------------------------------------------------------------
# the LocalMap insert at the boundary (authors-code §9 step 3, §11, Q9)
# --------------------------------------------------------------------------------------------------


def _behaviours(ev: Evolution, n: int = 4):
    tokens = np.array([[3, 1], [0, 0], [0, 2], [5, 0]])[:n]
    fitness = tokens.sum(axis=1).astype(float)
    max_dist = np.array([10.0, 20.0, 30.0, 40.0])[:n]
    active = np.array([True, False, True, False])[:n]
    pos = np.tile([500.0, 500.0], (n, 1))
    return ev.behaviours(tokens, fitness, max_dist, active, pos, pos.copy())


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("inactive_insert", [True, False])
def test_every_robot_inserts_into_its_own_localmap(name, inactive_insert):
    ev = Evolution(EvoConfig(inactive_insert_into_localmap=inactive_insert), treatment(name), 4, G, 0)
    b = _behaviours(ev)
    genome = np.array([np.full(G, v) for v in (A, A2, B, C)])
    ev.insert(b, genome)
    for r in range(4):
        filled = np.argwhere(ev.maps.fitness[r] != EMPTY)
        if b.active[r] or inactive_insert:
            assert filled.tolist() == [b.cell[r].tolist()]  # exactly one entry, in its own cell
            i, j = b.cell[r]
            assert ev.maps.genome[r, i, j, 0] == np.float32(genome[r, 0])
            assert ev.maps.robot[r, i, j] == r
            assert ev.maps.fitness[r, i, j] == b.fitness[r]
        else:
            assert filled.size == 0  # Q9 = False: an inactive robot inserts nothing


def test_descriptor_normaliser_end_versus_start_position():
    """Q1: start at the rim, end at the centre; D = |P - c| + radius with P = end (authors) or start."""
    tokens = np.zeros((1, 2), np.int64)
    start = np.array([[550.0, 500.0]])
    end = np.array([[500.0, 500.0]])
    cells = {}
    for from_end in (True, False):
        ev = Evolution(EvoConfig(dist_norm_radius=60.0, dist_norm_from_end_position=from_end), treatment("EDQD-R"),
                       1, G, 0)
        b = ev.behaviours(tokens, np.zeros(1), np.array([48.0]), np.ones(1, bool), end, start)
        cells[from_end] = tuple(b.cell[0])
    assert cells[True] == (7, math.floor(48 / 60 * 14.5))  # 11
    assert cells[False] == (7, math.floor(48 / 110 * 14.5))  # 6


# --------------------------------------------------------------------------------------------------
# the real boundary: simulator and driver (Run on a hand-made arena)
# --------------------------------------------------------------------------------------------------

STRAIGHT = np.zeros(126)
STRAIGHT[[120, 122, 124]] = 1.0  # full speed from the empty-ground inputs, no rotation


def _scene_run(name: str, robots, genomes, lifetime: int = 20, **evo) -> Run:
    sim = SimConfig(n_robots=len(robots), token_counts=(0, 0), arena_radius=60.0, robot_init_area=(460, 460, 80, 80))
    cfg = RunConfig(sim=sim, evo=EvoConfig(dist_norm_radius=60.0, **{**TINY_SIGMA, **evo}), lifetime=lifetime,
                    generations=10)
    r = Run(cfg, name, 0)
    r.swarm = Swarm.scene(sim, robots, np.zeros((0, 3)), genomes=np.array(genomes, float))
    return r


def test_inactive_robot_stands_still_and_does_not_broadcast():
    sim = SimConfig(n_robots=2, token_counts=(0, 0), arena_radius=60.0)
    moved = {}
    for inactive in (False, True):
        sw = Swarm.scene(sim, [(480.0, 500.0, 180.0), (490.0, 500.0, 0.0)], np.zeros((0, 3)),
                         genomes=[STRAIGHT, STRAIGHT])
        sw.state.active[1] = not inactive
        before = sw.robot_pos[1].copy()
        sw.step(15)
        moved[inactive] = float(np.hypot(*(sw.robot_pos[1] - before)))
        reached, _ = sw.contact_matrix()
        assert reached[0, 1]  # the active robot reached it at the start
        assert reached[1, 0] == (not inactive)
    assert moved[False] > 10.0
    assert moved[True] == 0.0


@pytest.mark.parametrize("insert_inactive", [True, False])
def test_isolated_robot_goes_inactive_stands_still_and_inserts_its_random_genome(insert_inactive):
    """Robots 0 and 1 hear each other; robot 2 is alone. Through three boundaries of the real driver."""
    robots = [(470.0, 500.0, 0.0), (480.0, 500.0, 180.0), (520.0, 500.0, 0.0)]
    r = _scene_run("EDQD-M1", robots, [np.zeros(126), np.zeros(126), STRAIGHT],
                   inactive_insert_into_localmap=insert_inactive)
    st, ev = r.swarm.state, r.evolution
    ev.sigma[2] = 0.003
    r.step_generation()  # generation 0: robot 2 drives to the wall
    pos0 = r.swarm.robot_pos[2].copy()
    d0 = st.max_dist[2]
    assert d0 > 10
    assert not r.swarm.contact_matrix()[0][:, 2].any()
    r.step_generation()  # boundary 1: nothing received -> inactive; then a lifetime standing still
    assert not st.active[2]
    assert st.active[0]
    assert st.active[1]
    fresh = st.genome[2].copy()
    assert not np.allclose(fresh, STRAIGHT)
    assert _on_init_grid(fresh)
    assert ev.sigma[2] == 0.003  # Q11
    assert np.array_equal(r.swarm.robot_pos[2], pos0)
    assert not r.swarm.contact_matrix()[0][2].any()  # an inactive robot sends nothing
    assert st.max_dist[2] == d0  # stale
    first = np.argwhere(ev.maps.fitness[2] != EMPTY).tolist()
    assert len(first) == 1  # the genome it ran in generation 0
    # the random genome's behaviour would equal generation 0's (same place, same stale distance), and an
    # equal entry never replaces the occupant: empty robot 2's LocalMap to see what boundary 2 inserts
    ev.maps.fitness[2] = EMPTY
    r.step_generation()  # boundary 2: still nobody in reach; the random genome is inserted (Q9)
    assert not st.active[2]
    assert np.array_equal(st.genome[2], fresh)  # nothing done to an already inactive robot
    assert np.array_equal(r.swarm.robot_pos[2], pos0)
    norm = math.hypot(pos0[0] - 500.0, pos0[1] - 500.0) + 60.0
    cell = (7, min(math.floor(d0 / norm * 14.5), 14))  # ratio 0.5 (no token), the stale distance
    entries = np.argwhere(ev.maps.fitness[2] != EMPTY).tolist()
    if insert_inactive:
        assert list(cell) in entries
        assert ev.maps.fitness[2][cell] == 0.0
        np.testing.assert_array_equal(ev.maps.genome[2][cell], fresh.astype(np.float32))
        assert entries == [list(cell)]
        assert first == [list(cell)]  # generation 0's entry was in the same cell
    else:
        assert entries == []  # Q9 = False: an inactive robot inserts nothing


@pytest.mark.parametrize("from_end", [True, False])
def test_driver_normalises_the_distance_from_the_end_or_the_start_position(from_end):
    """A robot drives from the rim (x = 550) to the centre in one lifetime (Q1)."""
    r = _scene_run("EDQD-R", [(550.0, 500.0, 180.0)], [STRAIGHT], lifetime=25, dist_norm_from_end_position=from_end)
    r.step_generation()
    st = r.swarm.state
    d, end = st.max_dist[0], r.swarm.robot_pos[0].copy()
    b = r.collect_and_insert()
    assert abs(end[0] - 500.0) < 3.0
    assert d > 40
    by_end = math.floor(d / (math.hypot(end[0] - 500.0, end[1] - 500.0) + 60.0) * 14.5)
    by_start = math.floor(d / (50.0 + 60.0) * 14.5)
    assert by_end != by_start
    assert b.cell[0, 1] == (by_end if from_end else by_start)
    assert r.evolution.maps.fitness[0, 7, b.cell[0, 1]] != EMPTY


# --------------------------------------------------------------------------------------------------
# the one initialiser of genomes (authors-code §14, Q33)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("init", ["discrete_800", "uniform"])
def test_random_genomes_are_the_genomes_a_run_of_that_seed_starts_with(init):
    from edqd.evo import random_genomes

    cfg = RunConfig.from_dict({"sim": {"n_robots": 12}, "evo": {"init_weights": init},
                               "run": {"lifetime": 10, "generations": 2}})
    r = Run(cfg, "EDQD-M3", 7)
    g = random_genomes(12, cfg.sim.n_weights, 7, init)
    np.testing.assert_array_equal(r.swarm.state.genome, g)
    assert not np.array_equal(g, random_genomes(12, cfg.sim.n_weights, 8, init))  # another seed, other genomes
    on_grid = np.all(np.isclose((g + 1.0) * 400.0, np.round((g + 1.0) * 400.0)))
    assert on_grid == (init == "discrete_800")  # the authors' 800 values, or uniform in [-1, 1)
    assert g.min() >= -1.0
    assert g.max() < 1.0


def test_random_genomes_refuse_an_unknown_initialiser():
    from edqd.evo import random_genomes

    with pytest.raises(ValueError, match=r"init_weights: got 'normal', allowed: \['discrete_800', 'uniform'\]"):
        random_genomes(3, 126, 0, "normal")
