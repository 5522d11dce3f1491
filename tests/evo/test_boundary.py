"""Tests of the generation boundary's selection kernels: a uniform pick among a map's filled cells (§13.2), and the
kernel of each selection method, chosen once from the treatment with its switches in one EvoParams."""

from dataclasses import replace

import numpy as np
import pytest

from edqd.evo import (
    BOUNDS_CLIP,
    BOUNDS_REFLECT,
    INIT_DISCRETE_800,
    INIT_UNIFORM,
    MEM_NONE,
    MEM_PAPER_M3,
    MEM_PERSISTENT,
    TREATMENTS,
    EvoConfig,
    Evolution,
    EvoParams,
    contacts_from_pairs,
    evo_params,
    select_filled_cell,
    treatment,
)
from edqd.maps import EMPTY, TIE_BREAK_MODES, LocalMaps, insert_single

G = 3


def genome_of(k: float) -> np.ndarray:
    return np.full(G, k, dtype=np.float32)


def test_select_from_empty_map_returns_minus_one_without_drawing():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert select_filled_cell(LocalMaps.empty(1, G).fitness[0], rng) == (-1, -1)
    assert rng.bit_generator.state == state


def test_select_matches_authors_rejection_draws():
    maps = LocalMaps.empty(1, G)
    for p in [(0.5, 0.5), (7.25, 3.5), (14.5, 14.5)]:
        insert_single(maps, 0, 1.0, p, genome_of(1.0), 0.1, 0, 0)
    fit = maps.fitness[0]
    rng, ref = np.random.default_rng(42), np.random.default_rng(42)
    for _ in range(50):
        while True:  # i = trunc(U x 15), j = trunc(U x 15), until filled
            i, j = int(ref.random() * 15), int(ref.random() * 15)
            if fit[i, j] != EMPTY:
                break
        assert select_filled_cell(fit, rng) == (i, j)


def test_select_is_uniform_over_filled_cells():
    maps = LocalMaps.empty(1, G)
    cells = [(0.5, 0.5), (7.25, 3.5), (14.5, 14.5)]
    for p in cells:
        insert_single(maps, 0, 1.0, p, genome_of(1.0), 0.1, 0, 0)
    rng = np.random.default_rng(1)
    picks = [select_filled_cell(maps.fitness[0], rng) for _ in range(3000)]
    counts = {c: picks.count(c) for c in [(0, 0), (7, 3), (14, 14)]}
    assert sum(counts.values()) == 3000
    for n in counts.values():
        assert abs(n - 1000) < 100  # sd = sqrt(3000 * 1/3 * 2/3) = 26


def test_select_same_seed_same_cells():
    maps = LocalMaps.empty(1, G)
    for k in range(10):
        insert_single(maps, 0, 1.0, (k + 0.5, 14 - k), genome_of(1.0), 0.1, 0, 0)
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    assert [select_filled_cell(maps.fitness[0], a) for _ in range(20)] == [
        select_filled_cell(maps.fitness[0], b) for _ in range(20)]


# ------------------------------------------------------------------ one kernel per method, chosen once
KERNEL_OF = {"EDQD-R": "select_random_map", "EDQD-M1": "select_merged_map", "EDQD-M2": "select_merged_map",
             "EDQD-M3": "select_merged_map", "mEDEA-fps": "select_fps"}


@pytest.mark.parametrize("name", list(TREATMENTS))
def test_each_treatment_runs_the_kernel_of_its_selection_method(monkeypatch, name):
    import edqd.evo._boundary as boundary  # the module whose names Evolution.select calls: an internal spy

    called = []
    for kernel in set(KERNEL_OF.values()):
        real = getattr(boundary, kernel)

        def spy(*args, _real=real, _name=kernel):
            called.append(_name)
            return _real(*args)

        monkeypatch.setattr(boundary, kernel, spy)
    n = 3
    ev = Evolution(EvoConfig(), treatment(name), n, G, 0)
    ev.select(np.arange(n), 800, contacts_from_pairs(n, [(0, 1)]), np.zeros((n, G)), np.ones(n, bool),
              np.zeros((n, 2)), np.ones((n, 2)), np.zeros(n))
    assert called == [KERNEL_OF[name]]


def test_an_unknown_selection_method_is_refused_when_the_evolution_is_made():
    odd = replace(treatment("EDQD-M1"), name="odd", selection_method=5)
    with pytest.raises(ValueError, match="selection_method 5"):
        Evolution(EvoConfig(), odd, 3, G, 0)


def test_evo_params_carry_the_config_and_the_treatment():
    cfg = EvoConfig(include_local_map_in_select=True, memory_map_requires_contact=False, fps_all_zero="uniform",
                    merge_fit_epsilon=0.25, merge_tie_break=False, tie_break="cell_centre", sigma_update_prob=0.05,
                    sigma_update_step=0.2, sigma_min=0.002, sigma_max=0.4, sigma_ref=0.003, mutation_bounds="clip",
                    init_weights="uniform", inactive_keep_sigma=False, inactive_stale_distance=False)
    p = evo_params(cfg, treatment("EDQD-M2"))
    assert isinstance(p, EvoParams)
    assert (p.include_local, p.memory_requires_contact, p.fps_uniform) == (True, False, True)
    assert (p.merge_eps, p.merge_tie_break, p.tie_mode) == (0.25, False, TIE_BREAK_MODES["cell_centre"])
    assert (p.sigma_update_prob, p.sigma_update_step, p.sigma_min, p.sigma_max, p.sigma_ref) == (
        0.05, 0.2, 0.002, 0.4, 0.003)
    assert (p.bounds_mode, p.init_mode) == (BOUNDS_CLIP, INIT_UNIFORM)
    assert (p.keep_sigma, p.stale_distance) == (False, False)
    d = evo_params(EvoConfig(), treatment("EDQD-M2"))  # the authors' switches
    assert (d.include_local, d.memory_requires_contact, d.fps_uniform, d.merge_tie_break) == (False, True, False, True)
    assert (d.bounds_mode, d.init_mode, d.keep_sigma, d.stale_distance) == (BOUNDS_REFLECT, INIT_DISCRETE_800, True,
                                                                            True)


@pytest.mark.parametrize(("name", "m3_mode", "memory", "into_local", "memory_rows"), [
    ("EDQD-R", "memory_into_local", MEM_NONE, False, 1),
    ("EDQD-M1", "memory_into_local", MEM_NONE, False, 1),
    ("EDQD-M2", "memory_into_local", MEM_PERSISTENT, False, 5),
    ("EDQD-M3", "memory_into_local", MEM_PERSISTENT, True, 5),
    ("EDQD-M3", "paper", MEM_PAPER_M3, False, 1),
    ("mEDEA-fps", "memory_into_local", MEM_NONE, False, 1),
])
def test_the_memory_mode_follows_the_treatment(name, m3_mode, memory, into_local, memory_rows):
    ev = Evolution(EvoConfig(m3_mode=m3_mode), treatment(name), 5, G, 0)
    assert (ev.params.memory, ev.params.m3_into_local) == (memory, into_local)
    assert ev.memory.n_robots == memory_rows  # a MemoryMap per robot only where it persists
