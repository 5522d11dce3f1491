"""Metrics of edqd.analysis on hand-made maps with hand-computed answers (paper §5; docs/metrics.md)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from edqd import analysis, maps
from edqd.analysis import (
    EMPTY,
    N_BINS,
    coverage,
    expressed_map,
    median_localmap_precision,
    n_occ,
    optimum,
    precision,
    qd_score,
)

E = EMPTY


def swarm_of_four():
    """Four robots on a 3 x 3 grid: two active in (0, 0), one in (2, 1), one inactive in (1, 1).

    Expected expressed map: (0, 0) -> max(3, 5) = 5, (2, 1) -> 2, the rest EMPTY; n_occ = 2.
    """
    cells = np.array([[0, 0], [0, 0], [2, 1], [1, 1]])
    fitness = np.array([3.0, 5.0, 2.0, 7.0], dtype=np.float32)
    active = np.array([True, True, True, False])
    expected = np.array([[5, E, E], [E, E, E], [E, 2, E]], dtype=np.float32)
    return cells, fitness, active, expected


# ---------------------------------------------------------------------------------------------------------
# expressed_map, n_occ
# ---------------------------------------------------------------------------------------------------------


def test_expressed_map_keeps_best_fitness_per_cell_of_active_robots():
    cells, fitness, active, expected = swarm_of_four()
    out = expressed_map(cells, fitness, active, n_bins=3)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, expected)


def test_expressed_map_default_grid_is_15_by_15():
    cells, fitness, active, _ = swarm_of_four()
    out = expressed_map(cells, fitness, active)
    assert out.shape == (N_BINS, N_BINS) == (15, 15)
    assert out[0, 0] == 5
    assert out[2, 1] == 2
    assert (out == EMPTY).sum() == 223


def test_expressed_map_zero_fitness_fills_the_cell():
    out = expressed_map(np.array([[1, 2]]), np.array([0.0]), np.array([True]), n_bins=3)
    assert out[1, 2] == 0.0
    assert (out == EMPTY).sum() == 8


def test_expressed_map_ignores_inactive_rows_even_if_invalid():
    cells = np.array([[0, 1], [-1, 99]])
    fitness = np.array([4.0, np.nan])
    out = expressed_map(cells, fitness, np.array([True, False]), n_bins=3)
    assert out[0, 1] == 4
    assert (out == EMPTY).sum() == 8


def test_expressed_map_no_active_robot_is_all_empty():
    cells, fitness, _, _ = swarm_of_four()
    out = expressed_map(cells, fitness, np.zeros(4, dtype=bool), n_bins=3)
    np.testing.assert_array_equal(out, np.full((3, 3), EMPTY, dtype=np.float32))


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 14), st.integers(0, 14), st.integers(0, 40), st.booleans()),
        min_size=0,
        max_size=60,
    )
)
def test_n_occ_equals_filled_cells_of_expressed_map(robots):
    cells = np.array([(i, j) for i, j, _, _ in robots], dtype=np.int64).reshape(-1, 2)
    fitness = np.array([f for _, _, f, _ in robots], dtype=np.float32)
    active = np.array([a for *_, a in robots], dtype=bool)
    m = expressed_map(cells, fitness, active)
    assert n_occ(cells, active) == int((m != EMPTY).sum()) == round(float(coverage(m)) * 225)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        (
            {"cells": np.zeros((200, 3), dtype=int)},
            ValueError,
            r"cells must have shape \(n_robots, 2\), got \(200, 3\)",
        ),
        (
            {"cells": np.zeros(200, dtype=int)},
            ValueError,
            r"cells must have shape \(n_robots, 2\), got \(200,\)",
        ),
        ({"cells": np.zeros((200, 2))}, TypeError, r"cells must hold integer.*float64"),
        (
            {"fitness": np.zeros(199)},
            ValueError,
            r"fitness must have shape \(n_robots,\) = \(200,\), got \(199,\)",
        ),
        ({"active": np.ones(200, dtype=int)}, TypeError, r"active must be a boolean mask, got dtype int"),
        (
            {"active": np.ones(10, dtype=bool)},
            ValueError,
            r"active must have shape \(n_robots,\) = \(200,\), got \(10,\)",
        ),
    ],
)
def test_expressed_map_rejects_bad_arguments(kwargs, error, match):
    args = {
        "cells": np.zeros((200, 2), dtype=int),
        "fitness": np.zeros(200),
        "active": np.ones(200, dtype=bool),
    }
    args.update(kwargs)
    with pytest.raises(error, match=match):
        expressed_map(**args)


def test_expressed_map_rejects_active_cell_out_of_range():
    cells = np.array([[0, 0], [3, 1]])
    with pytest.raises(
        ValueError, match=r"cells of active robots must lie in \[0, 3\), got \(3, 1\) for robot 1"
    ):
        expressed_map(cells, np.zeros(2), np.array([True, True]), n_bins=3)
    with pytest.raises(ValueError, match=r"cells of active robots must lie in \[0, 15\), got \(-1, 0\)"):
        n_occ(np.array([[-1, 0]]), np.array([True]))


@pytest.mark.parametrize("bad", [-1.0, np.nan, np.inf])
def test_expressed_map_rejects_bad_fitness_of_active_robot(bad):
    with pytest.raises(ValueError, match=r"fitness of active robots must be finite and >= 0.*robot 1"):
        expressed_map(np.zeros((2, 2), dtype=int), np.array([1.0, bad]), np.array([True, True]))


# ---------------------------------------------------------------------------------------------------------
# optimum
# ---------------------------------------------------------------------------------------------------------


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


def test_optimum_is_cellwise_best_over_all_maps_of_all_runs():
    run_a_localmaps = localmaps_of_three()  # (3, 2, 2)
    run_b_swarm = np.array([[5, E], [9, E]], dtype=np.float32)  # (2, 2)
    run_c_expressed = np.array([[E, 2], [E, E]], dtype=np.float32)
    out = optimum([run_a_localmaps, run_b_swarm, run_c_expressed], n_bins=2)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, np.array([[8, 3], [9, 0]], dtype=np.float32))


def test_optimum_is_empty_where_no_run_filled_a_cell():
    a = np.full((15, 15), EMPTY, dtype=np.float32)
    a[0, 14] = 3
    b = np.full((15, 15), EMPTY, dtype=np.float32)
    b[0, 14], b[14, 0] = 1, 0
    out = optimum(iter([a, b]))  # any iterable, e.g. a generator over run files
    assert out[0, 14] == 3
    assert out[14, 0] == 0
    assert (out == EMPTY).sum() == 223


def test_optimum_accepts_a_single_array():
    np.testing.assert_array_equal(optimum(localmaps_of_three(), n_bins=2), np.array([[8, 3], [1, 0]], np.float32))


def test_optimum_rejects_empty_and_mismatched_input():
    with pytest.raises(ValueError, match=r"maps must hold at least one map"):
        optimum([])
    with pytest.raises(ValueError, match=r"maps\[1\] must have shape \(\.\.\., 15, 15\), got \(15, 14\)"):
        optimum([np.zeros((15, 15)), np.zeros((15, 14))])


@pytest.mark.parametrize("bad", [-2.0, -0.5, np.nan])
def test_maps_reject_values_that_are_neither_empty_nor_fitness(bad):
    m = np.full((15, 15), EMPTY)
    m[4, 5] = bad
    with pytest.raises(
        ValueError, match=r"maps\[0\] cells must be EMPTY \(-1.0\) or a fitness >= 0.*\(4, 5\)"
    ):
        optimum([m])
    with pytest.raises(ValueError, match=r"map_fitness cells must be EMPTY"):
        coverage(m)


def test_maps_reject_infinite_fitness():
    m = np.zeros((15, 15))
    m[0, 0] = np.inf
    with pytest.raises(ValueError, match=r"map_fitness must be finite, got 1 infinite"):
        qd_score(m)


# ---------------------------------------------------------------------------------------------------------
# precision
# ---------------------------------------------------------------------------------------------------------

OPT = np.array([[8, 3], [2, 0]], dtype=np.float32)


def test_precision_is_mean_ratio_over_filled_cells():
    m = np.array([[4, E], [1, 0]], dtype=np.float32)
    # filled: 4/8, 1/2, and 0 with optimum 0 -> 1.0; (0.5 + 0.5 + 1.0) / 3
    assert precision(m, OPT, n_bins=2) == pytest.approx(2 / 3)


def test_precision_counts_zero_optimum_cell_as_perfect_match():
    m = np.array([[E, E], [E, 0]], dtype=np.float32)
    assert precision(m, OPT, n_bins=2) == 1.0


def test_precision_of_map_equal_to_optimum_is_one():
    assert precision(OPT, OPT, n_bins=2) == 1.0


def test_precision_ignores_empty_cells():
    # an EMPTY cell is not a zero: only the filled cell (3 / 3) counts
    m = np.array([[E, 3], [E, E]], dtype=np.float32)
    assert precision(m, OPT, n_bins=2) == 1.0


def test_precision_of_empty_map_is_nan():
    assert np.isnan(precision(np.full((2, 2), EMPTY), OPT, n_bins=2))


def test_precision_of_a_stack_has_the_leading_shape():
    stack = np.stack([localmaps_of_three(), localmaps_of_three()[::-1]])  # (2, 3, 2, 2)
    out = precision(stack, OPT, n_bins=2)
    assert out.shape == (2, 3)
    expected = np.array([2 / 3, 1.0, np.nan])  # mean(4/8, 1/2, 1.0); mean(8/8, 3/3); empty map
    np.testing.assert_allclose(out[0], expected)
    np.testing.assert_allclose(out[1], expected[::-1])


def test_precision_rejects_cell_filled_where_optimum_is_empty():
    opt = np.array([[8, E], [2, 0]], dtype=np.float32)
    m = np.array([[E, 1], [E, E]], dtype=np.float32)
    with pytest.raises(
        ValueError, match=r"fills 1 cells that are EMPTY in optimum \(first at index \(0, 1\)\)"
    ):
        precision(m, opt, n_bins=2)


def test_precision_rejects_fitness_above_optimum():
    m = np.array([[9, E], [E, E]], dtype=np.float32)
    with pytest.raises(ValueError, match=r"map_fitness exceeds optimum in 1 cells"):
        precision(m, OPT, n_bins=2)


def test_precision_rejects_bad_optimum_shape():
    with pytest.raises(ValueError, match=r"optimum must have shape \(15, 15\), got \(2, 15, 15\)"):
        precision(np.zeros((15, 15)), np.zeros((2, 15, 15)))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_precision_lies_in_unit_interval_when_optimum_covers_the_maps(seed):
    rng = np.random.default_rng(seed)
    maps = rng.integers(-1, 6, size=(4, 15, 15)).astype(np.float32)  # -1 is EMPTY
    p = precision(maps, optimum([maps]))
    finite = p[~np.isnan(p)]
    assert np.all((finite >= 0) & (finite <= 1))


# ---------------------------------------------------------------------------------------------------------
# median_localmap_precision
# ---------------------------------------------------------------------------------------------------------


def localmaps_with_known_precisions():
    """Four 2 x 2 LocalMaps with precision 0.5, 1.0, (empty), 0.25 against OPT."""
    return np.array(
        [
            [[4, E], [E, E]],  # 4/8 = 0.5
            [[E, 3], [E, E]],  # 3/3 = 1.0
            [[E, E], [E, E]],  # empty: no precision
            [[2, E], [E, E]],  # 2/8 = 0.25
        ],
        dtype=np.float32,
    )


def test_median_localmap_precision_counts_every_robot_by_default():
    assert median_localmap_precision(localmaps_with_known_precisions(), OPT, n_bins=2) == 0.5


def test_median_localmap_precision_restricted_to_active_robots():
    active = np.array([True, False, True, True])  # 0.5, (empty), 0.25
    assert median_localmap_precision(localmaps_with_known_precisions(), OPT, active, n_bins=2) == 0.375


def test_median_localmap_precision_without_filled_maps_is_nan():
    lm = localmaps_with_known_precisions()
    assert np.isnan(median_localmap_precision(lm, OPT, np.array([False, False, True, False]), n_bins=2))


def test_median_localmap_precision_rejects_bad_arguments():
    with pytest.raises(
        ValueError, match=r"localmaps_fitness must have shape \(n_robots, 15, 15\), got \(15, 15\)"
    ):
        median_localmap_precision(np.zeros((15, 15)), np.zeros((15, 15)))
    with pytest.raises(ValueError, match=r"active must have shape \(n_robots,\) = \(4,\), got \(3,\)"):
        median_localmap_precision(localmaps_with_known_precisions(), OPT, np.ones(3, dtype=bool), n_bins=2)


# ---------------------------------------------------------------------------------------------------------
# the map library's names
# ---------------------------------------------------------------------------------------------------------


def test_the_map_scores_are_the_map_library_s_one_implementation():
    """One coverage (a fraction), one QD-score, one n_occ: analysis re-exports edqd.maps' own."""
    assert analysis.coverage is maps.coverage
    assert analysis.qd_score is maps.qd_score
    assert analysis.n_occ is maps.n_occ
    assert analysis.EMPTY == maps.EMPTY == EMPTY == -1.0
    assert not hasattr(analysis, "swarm_map")  # the swarm-map is edqd.maps.swarm_map, stored in run.npz
