"""Tests of what a map scores: filled cells, coverage (a fraction), QD-score, n_occ and map_metrics."""

import numpy as np
import pytest

from edqd.maps import (
    EMPTY,
    LocalMaps,
    check_maps,
    coverage,
    filled_cells,
    insert_single,
    map_metrics,
    n_occ,
    qd_score,
    swarm_map,
)

E = EMPTY
G = 3


def localmaps_of_three():
    """Three robots' 2 x 2 LocalMaps; robot 2's map is empty."""
    return np.array(
        [
            [[4, E], [1, 0]],
            [[8, 3], [E, E]],
            [[E, E], [E, E]],
        ],
        dtype=np.float32,
    )


def test_filled_cells_and_qd_score_per_map():
    maps = LocalMaps.empty(2, G)
    insert_single(maps, 0, 0.0, (0.5, 0.5), np.zeros(G, np.float32), 0.1, 0, 0)  # fitness 0 is a filled cell
    insert_single(maps, 0, 3.0, (1.5, 0.5), np.zeros(G, np.float32), 0.1, 0, 0)
    np.testing.assert_array_equal(filled_cells(maps.fitness), [2, 0])
    np.testing.assert_array_equal(qd_score(maps.fitness), [3.0, 0.0])
    assert filled_cells(maps.fitness[1]) == 0
    assert type(filled_cells(maps.fitness[0])) is int


def test_coverage_is_fraction_of_filled_cells():
    assert coverage(np.array([[4, E], [1, 0]]), n_bins=2) == 0.75
    assert coverage(np.full((15, 15), EMPTY)) == 0.0
    assert coverage(np.zeros((15, 15))) == 1.0
    np.testing.assert_allclose(coverage(localmaps_of_three(), n_bins=2), [0.75, 0.5, 0.0])
    assert coverage(localmaps_of_three()[0]) == filled_cells(localmaps_of_three()[0]) / 4


def test_qd_score_sums_fitness_of_filled_cells():
    assert qd_score(np.array([[4, E], [1, 0]]), n_bins=2) == 5.0  # EMPTY is not -1 point
    assert qd_score(np.full((15, 15), EMPTY)) == 0.0
    np.testing.assert_allclose(qd_score(localmaps_of_three(), n_bins=2), [5.0, 11.0, 0.0])


def test_map_metrics_of_one_map_is_its_filled_cells_coverage_and_qd_score():
    m = localmaps_of_three()[1]
    assert map_metrics(m) == {"filled_cells": 2, "coverage": 0.5, "qd_score": 11.0}
    with pytest.raises(ValueError, match=r"map_fitness must have shape \(B, B\), got \(3, 2, 2\)"):
        map_metrics(localmaps_of_three())


def test_map_metrics_of_the_swarm_map_as_the_history_logs_it():
    """history.csv's swarm_map_coverage and qd_score: the swarm-map's map_metrics (the authors' merge: the max)."""
    maps = LocalMaps.empty(3, G)
    for r, (f, p) in enumerate([(4.0, (0.5, 0.5)), (8.0, (0.5, 0.5)), (2.0, (14.5, 3.5))]):
        insert_single(maps, r, f, p, np.zeros(G, np.float32), 0.1, r, 0)
    got = map_metrics(swarm_map(maps).fitness[0])
    assert got == {"filled_cells": 2, "coverage": 2 / 225, "qd_score": 10.0}


@pytest.mark.parametrize("bad", [-2.0, -0.5, np.nan])
def test_scores_reject_values_that_are_neither_empty_nor_fitness(bad):
    m = np.full((15, 15), EMPTY)
    m[4, 5] = bad
    with pytest.raises(ValueError, match=r"map_fitness cells must be EMPTY \(-1.0\) or a fitness >= 0.*\(4, 5\)"):
        coverage(m)
    with pytest.raises(ValueError, match=r"maps\[0\] cells must be EMPTY"):
        check_maps("maps[0]", m)


def test_scores_reject_infinite_fitness_and_non_square_maps():
    m = np.zeros((15, 15))
    m[0, 0] = np.inf
    with pytest.raises(ValueError, match=r"map_fitness must be finite, got 1 infinite"):
        qd_score(m)
    with pytest.raises(ValueError, match=r"map_fitness must have shape \(\.\.\., B, B\), got \(15, 14\)"):
        filled_cells(np.zeros((15, 14)))
    with pytest.raises(ValueError, match=r"map_fitness must have shape \(\.\.\., 15, 15\), got \(2, 2\)"):
        coverage(np.zeros((2, 2)), n_bins=15)


def test_n_occ_counts_distinct_cells_of_active_robots():
    cells = np.array([[0, 0], [0, 0], [2, 1], [1, 1]])
    active = np.array([True, True, True, False])
    assert n_occ(cells, active, n_bins=3) == 2
    assert n_occ(cells, np.ones(4, dtype=bool), n_bins=3) == 3
    assert n_occ(cells, np.zeros(4, dtype=bool), n_bins=3) == 0


def test_n_occ_distinguishes_transposed_cells():
    # (1, 2) and (2, 1) are different cells; a wrong flat index (i + j) would merge them
    assert n_occ(np.array([[1, 2], [2, 1]]), np.array([True, True])) == 2


def test_n_occ_rejects_cells_out_of_range_and_bad_masks():
    with pytest.raises(ValueError, match=r"cells of active robots must lie in \[0, 15\), got \(-1, 0\)"):
        n_occ(np.array([[-1, 0]]), np.array([True]))
    with pytest.raises(TypeError, match=r"active must be a boolean mask"):
        n_occ(np.zeros((1, 2), dtype=int), np.array([1]))


@pytest.mark.parametrize("n_bins", [0, -3, 2.5, True])
def test_rejects_bad_n_bins(n_bins):
    with pytest.raises(ValueError, match=r"n_bins must be a positive integer"):
        n_occ(np.zeros((1, 2), dtype=int), np.array([True]), n_bins=n_bins)
