"""Tests of the generation boundary's selection kernels: a uniform pick among a map's filled cells (§13.2)."""

import numpy as np

from edqd.evo import select_filled_cell
from edqd.maps import EMPTY, LocalMaps, insert_single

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
