"""Tests of the elite rule applied: tie-break (Q3), insert (§11, Q4), merge (§12, Q5), the swarm-map."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from edqd.maps import (
    EMPTY,
    FIELDS,
    IMPROVED,
    NEW_CELL,
    NOT_ADDED,
    TIE_CELL_CENTRE,
    TIE_MISSCALED,
    AddStatus,
    EliteRule,
    LocalMaps,
    Merged,
    cell_of,
    cells_of,
    descriptor_position,
    descriptor_positions,
    filled_cells,
    insert,
    insert_single,
    merge,
    merge_all,
    qd_score,
    swarm_map,
    swarm_map_fitness,
    tiebreak,
)
from edqd.maps._elites import _c_round

from ._spec import (  # the factories and the plain-Python emulation of the authors' arithmetic
    HALF_STEP,
    PROPERTY,
    G,
    as_spec_map,
    entry_at,
    genome_of,
    insert_via,
    kernel_insert,
    kernel_merge,
    maps_with_one_elite,
    ruled,
    spec_c_round,
    spec_cell,
    spec_insert,
    spec_position,
    spec_status,
    spec_swarm_map,
    spec_tiebreak,
)

# --------------------------------------------------------------------------------------------------
# tie-break (authors-code §11, Q3)
# --------------------------------------------------------------------------------------------------


def misscaled_reference(p: float) -> float:
    """One dimension of the authors' tie-break, written with NumPy scalars (C round: spec_c_round)."""
    q = np.float32(spec_c_round(14.0 * float(p))) / np.float32(14.0)
    assert q.dtype == np.float32
    diff = float(p) - float(q)
    return diff * diff  # a product, as the kernels square: pow(x, 2) (Python's **) may differ from x * x by an ulp


def test_tiebreak_misscaled_measures_distance_to_multiples_of_one_fourteenth():
    assert tiebreak(7.0, 1.5) == 0.0  # 98 / 14 and 21 / 14
    assert tiebreak(7.25, 1.5) == pytest.approx(HALF_STEP**2, rel=1e-4)
    # the float32 quotient 102 / 14 shows in the 6th digit: exact value with it, not with float64
    assert tiebreak(7.25, 1.5) == (7.25 - float(np.float32(102.0) / np.float32(14.0))) ** 2
    assert tiebreak(7.25, 1.5) != (7.25 - 102.0 / 14.0) ** 2
    assert tiebreak(7.25, 1.5 + HALF_STEP) == pytest.approx(2 * HALF_STEP**2, rel=1e-4)
    assert tiebreak(7.5, 7.5) == tiebreak(7.0, 7.0)  # the cell centre is not special


def test_tiebreak_cell_centre_measures_distance_to_cell_centre():
    assert tiebreak(7.5, 1.5, TIE_CELL_CENTRE) == 0.0
    assert tiebreak(7.25, 1.5, TIE_CELL_CENTRE) == 0.0625
    assert tiebreak(14.5, 14.5, TIE_CELL_CENTRE) == 0.0
    assert tiebreak(15.0, 15.0, TIE_CELL_CENTRE) == 0.5  # 15-scale: clamped into cell 14


@given(st.floats(0.0, 14.5), st.floats(0.0, 14.5))
@PROPERTY
def test_tiebreak_matches_single_precision_reference(p0, p1):
    assert tiebreak(p0, p1) == misscaled_reference(p0) + misscaled_reference(p1)
    assert 0.0 <= tiebreak(p0, p1) <= 2 * HALF_STEP**2 * (1 + 1e-4)


# --------------------------------------------------------------------------------------------------
# insert (authors-code §11, Q4), each rule through all three insert paths
# --------------------------------------------------------------------------------------------------


def test_insert_into_empty_cell_writes_whole_entry(how):
    maps = LocalMaps.empty(2, G)
    assert insert_via(how, maps, 1, 4.0, (3.5, 14.5), genome_of(0.25), 0.2, 7, 1600)
    expected = LocalMaps.empty(2, G)
    expected.fitness[1, 3, 14] = 4.0
    expected.position[1, 3, 14] = (3.5, 14.5)
    expected.genome[1, 3, 14] = 0.25
    expected.sigma[1, 3, 14] = np.float32(0.2)
    expected.robot[1, 3, 14] = 7
    expected.birth[1, 3, 14] = 1600
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name), getattr(expected, name), err_msg=name)


def test_insert_better_by_more_than_eps_replaces_whatever_the_tiebreak(how):
    maps, cell = maps_with_one_elite()
    assert insert_via(how, maps, 0, 7.0, (7.25, 1.5 + HALF_STEP), genome_of(2.0), 0.3, 1, 1600)
    assert entry_at(maps, cell)["fitness"] == 7.0
    np.testing.assert_array_equal(maps.genome[cell], genome_of(2.0))
    assert (maps.robot[cell], maps.birth[cell]) == (1, 1600)


@pytest.mark.parametrize("f", [4.0, 5.0, 6.0])  # |f - 5| <= eps = 1
def test_insert_within_eps_wins_on_strictly_smaller_tiebreak(how, f):
    maps, cell = maps_with_one_elite()
    assert insert_via(how, maps, 0, f, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600)  # tiebreak 0 < 1/28^2
    assert maps.fitness[cell] == f


@pytest.mark.parametrize("f", [4.0, 5.0, 6.0])
def test_insert_within_eps_loses_on_larger_tiebreak(how, f):
    maps, cell = maps_with_one_elite()
    before = entry_at(maps, cell)
    assert not insert_via(how, maps, 0, f, (7.25, 1.5 + HALF_STEP), genome_of(2.0), 0.1, 1, 1600)
    np.testing.assert_equal(entry_at(maps, cell), before)


@pytest.mark.parametrize("f", [4.0, 5.0, 6.0])
def test_insert_within_eps_loses_on_equal_tiebreak(how, f):
    maps, cell = maps_with_one_elite()
    assert not insert_via(how, maps, 0, f, (7.25, 1.5), genome_of(2.0), 0.1, 1, 1600)  # strict <
    assert maps.fitness[cell] == 5.0


def test_insert_fitness_g_minus_1_replaces_g_under_eps_1(how):
    """Quirk Q4: with eps = 1 a worse genome takes the cell on a smaller tie-break value."""
    maps, cell = maps_with_one_elite()
    assert insert_via(how, maps, 0, 4.0, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600)
    assert maps.fitness[cell] == 4.0


def test_insert_worse_by_more_than_eps_never_replaces(how):
    maps, cell = maps_with_one_elite()
    assert not insert_via(how, maps, 0, 3.0, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600)
    assert maps.fitness[cell] == 5.0


def test_insert_eps_zero_is_strict_with_tie_rule_on_equal_fitness(how):
    maps, cell = maps_with_one_elite()
    assert not insert_via(how, maps, 0, 4.0, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600, eps=0.0)
    assert not insert_via(how, maps, 0, 5.0, (7.25, 1.5), genome_of(2.0), 0.1, 1, 1600, eps=0.0)
    assert insert_via(how, maps, 0, 5.0, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600, eps=0.0)
    assert insert_via(how, maps, 0, 6.0, (7.25, 1.5 + HALF_STEP), genome_of(3.0), 0.1, 1, 2400, eps=0.0)
    assert maps.fitness[cell] == 6.0


def test_insert_cell_centre_tiebreak(how):
    maps, cell = maps_with_one_elite(TIE_CELL_CENTRE)  # stored (7.25, 1.5): 0.0625 from (7.5, 1.5)
    assert not insert_via(how, maps, 0, 5.0, (7.0, 1.5), genome_of(2.0), 0.1, 1, 1600,
                          tie_mode=TIE_CELL_CENTRE)  # 0.25 from the centre
    assert insert_via(how, maps, 0, 5.0, (7.5, 1.5), genome_of(2.0), 0.1, 1, 1600, tie_mode=TIE_CELL_CENTRE)
    assert tuple(maps.position[cell]) == (7.5, 1.5)


def test_insert_only_writes_its_own_row_and_cell(how):
    maps, _ = maps_with_one_elite()
    before = maps.copy()
    assert insert_via(how, maps, 1, 2.0, (0.5, 0.5), genome_of(2.0), 0.1, 1, 0)
    changed = np.argwhere(maps.fitness != before.fitness)
    np.testing.assert_array_equal(changed, [[1, 0, 0]])


def test_insert_stores_and_bins_the_double_position(how):
    """authors-code §10.3: the position is kept in double and binned from it; float32(7 - 1e-9) would be 7."""
    maps = LocalMaps.empty(1, G)
    insert_via(how, maps, 0, 1.0, (7.0 - 1e-9, 2.0), genome_of(1.0), 0.1, 0, 0)
    assert maps.fitness[0, 6, 2] == 1.0
    assert maps.fitness[0, 7, 2] == EMPTY
    assert maps.position.dtype == np.float64
    assert maps.position[0, 6, 2, 0] == 7.0 - 1e-9


# what an insert reports (pyribs' add status), through all three insert paths, on the map of maps_with_one_elite:
# fitness 5 at (7.25, 1.5) in cell (7, 1), mis-scaled tie-break (1/28)^2; eps = 1 unless given
@pytest.mark.parametrize(("f", "p", "eps", "want"), [
    (3.0, (0.5, 0.5), 1.0, NEW_CELL),  # an empty cell, whatever the fitness
    (0.0, (7.5, 1.6), 1.0, NOT_ADDED),  # worse by more than eps
    (7.0, (7.25, 1.5 + HALF_STEP), 1.0, IMPROVED),  # better by more than eps, a larger tie-break
    (5.0, (7.25, 1.5), 1.0, NOT_ADDED),  # the same fitness and position: a full tie keeps the occupant
    (5.0, (7.0, 1.5), 1.0, IMPROVED),  # equal fitness, a strictly smaller tie-break
    (4.0, (7.0, 1.5), 1.0, IMPROVED),  # Q4: g - 1 replaces g on a smaller tie-break, counted as IMPROVED
    (6.0, (7.25, 1.5 + HALF_STEP), 1.0, NOT_ADDED),  # better, but within eps and a larger tie-break
    (6.0, (7.25, 1.5), 0.0, IMPROVED),  # eps 0: any higher fitness
    (4.0, (7.0, 1.5), 0.0, NOT_ADDED),  # eps 0: lower never, whatever the tie-break
])
def test_insert_reports_its_status(how, f, p, eps, want):
    maps, cell = maps_with_one_elite()
    before = maps.copy()
    status = insert_via(how, maps, 0, f, p, genome_of(2.0), 0.1, 1, 1600, eps=eps)
    assert status == want
    assert isinstance(status, AddStatus)
    changed = np.argwhere(np.any(maps.genome != before.genome, axis=-1))
    assert len(changed) == (status != NOT_ADDED)  # stored exactly when it says so
    if status == IMPROVED:
        assert tuple(changed[0]) == cell
    if status == NEW_CELL:
        assert before.fitness[(0, *changed[0][1:])] == EMPTY


def test_insert_status_counts_the_new_cells_of_a_batch():
    """The boundary's insert of every robot: NEW_CELL per robot is the number of cells the generation filled."""
    maps = LocalMaps.empty(4, G)
    pos = np.array([[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [3.5, 0.5]])
    first = insert(maps, np.ones(4), pos, np.zeros((4, G)), np.ones(4), np.arange(4), np.zeros(4))
    assert (first == NEW_CELL).sum() == 4
    again = insert(maps, np.array([5.0, 1.0, 1.0, 0.0]), np.array([[0.5, 0.5], [1.5, 0.5], [9.5, 9.5], [3.5, 0.5]]),
                   np.zeros((4, G)), np.ones(4), np.arange(4), np.zeros(4))
    np.testing.assert_array_equal(again, [IMPROVED, NOT_ADDED, NEW_CELL, NOT_ADDED])
    assert (again == NEW_CELL).sum() == filled_cells(maps.fitness).sum() - 4 == 1


def test_add_status_is_pyribs_order_and_truthy_when_stored():
    assert [s.name for s in AddStatus] == ["NOT_ADDED", "IMPROVED", "NEW_CELL"]
    assert (NOT_ADDED, IMPROVED, NEW_CELL) == (0, 1, 2)  # pyribs: NOT_ADDED 0, IMPROVE_EXISTING 1, NEW 2
    assert [bool(s) for s in AddStatus] == [False, True, True]  # "if insert(...)": stored


def test_insert_single_validates_arguments():
    maps = LocalMaps.empty(2, G)
    with pytest.raises(IndexError, match=r"r must be in \[0, 2\)"):
        insert_single(maps, 2, 1.0, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0)
    with pytest.raises(ValueError, match="fitness must be >= 0"):
        insert_single(maps, 0, EMPTY, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0)
    with pytest.raises(ValueError, match=r"genome must have shape \(n_weights,\) = \(3,\)"):
        insert_single(maps, 0, 1.0, (0.0, 0.0), np.zeros(4), 0.1, 0, 0)


def test_insert_validates_arguments():
    maps = LocalMaps.empty(2, G)
    ok = {"fitness": np.ones(2), "position": np.zeros((2, 2)), "genome": np.zeros((2, G)),
          "sigma": np.ones(2), "robot": np.arange(2), "birth": np.zeros(2)}
    with pytest.raises(ValueError, match=r"position must have shape \(2, 2\), got \(2, 3\)"):
        insert(maps, **{**ok, "position": np.zeros((2, 3))})
    with pytest.raises(ValueError, match=r"mask must have shape \(2,\)"):
        insert(maps, **ok, mask=np.ones(3, bool))
    with pytest.raises(ValueError, match="fitness must be >= 0"):
        insert(maps, **{**ok, "fitness": np.array([1.0, -1.0])})
    np.testing.assert_array_equal(insert(maps, **ok), [NEW_CELL, NEW_CELL])


def test_insert_puts_each_candidate_in_its_own_map():
    maps = LocalMaps.empty(3, G)
    stored = insert(maps, np.array([1.0, 2.0, 3.0]), np.array([[0.5, 0.5], [7.25, 0.0], [14.5, 14.5]]),
                        np.repeat(np.arange(3.0)[:, None], G, axis=1), np.full(3, 0.1), np.arange(3),
                        np.full(3, 800), mask=np.array([True, True, False]))
    np.testing.assert_array_equal(stored, [NEW_CELL, NEW_CELL, NOT_ADDED])
    np.testing.assert_array_equal(np.argwhere(maps.fitness != EMPTY), [[0, 0, 0], [1, 7, 0]])
    np.testing.assert_array_equal(maps.robot[[0, 1], [0, 7], [0, 0]], [0, 1])


# --------------------------------------------------------------------------------------------------
# merge (authors-code §12, Q5)
# --------------------------------------------------------------------------------------------------


def two_maps(dst: tuple | None, src: tuple | None) -> LocalMaps:
    """Row 0 = target, row 1 = source; each None or (fitness, position, genome value, robot)."""
    maps = LocalMaps.empty(2, G)
    for r, spec in enumerate((dst, src)):
        if spec is not None:
            f, p, k, rid = spec
            assert insert_single(maps, r, f, p, genome_of(k), 0.1 * (r + 1), rid, 800 * r)
    return maps


def merge_1_into_0(maps: LocalMaps, fit_eps: float = 0.0, tie_break: bool = True,
                   tie_mode: int = TIE_MISSCALED) -> Merged:
    """Row 1 merged into row 0 through the public twin, under the given merge rule: (cells filled, replaced)."""
    m = ruled(maps, tie_mode=tie_mode, merge_eps=fit_eps, merge_tie_break=tie_break)
    return merge(m, 0, m, 1)


def test_merge_into_empty_copies_whole_entry():
    maps = two_maps(None, (3.0, (2.5, 4.5), 9.0, 7))
    assert merge_1_into_0(maps) == (1, 0)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name)[0], getattr(maps, name)[1], err_msg=name)


def test_merge_never_copies_an_empty_cell():
    maps = two_maps((3.0, (2.5, 4.5), 9.0, 7), None)
    before = maps.copy()
    assert merge_1_into_0(maps) == (0, 0)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name), getattr(before, name), err_msg=name)
    both_empty = LocalMaps.empty(2, G)
    assert merge_1_into_0(both_empty) == (0, 0)
    np.testing.assert_array_equal(both_empty.fitness, LocalMaps.empty(2, G).fitness)


def test_merge_strictly_higher_fitness_replaces_and_lower_never():
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (6.0, (7.25, 1.5 + HALF_STEP), 2.0, 1))
    assert merge_1_into_0(maps) == (0, 1)
    assert maps.fitness[0, 7, 1] == 6.0
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (4.0, (7.0, 1.5), 2.0, 1))
    assert merge_1_into_0(maps) == (0, 0)  # no epsilon in merge (Q5), unlike insert
    assert maps.fitness[0, 7, 1] == 5.0


def test_merge_equal_fitness_tiebreak_decides():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.0, 1.5), 2.0, 1))
    assert merge_1_into_0(maps) == (0, 1)  # target ranks below: its tie-break value is larger
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(2.0))
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (5.0, (7.25, 1.5), 2.0, 1))
    assert merge_1_into_0(maps) == (0, 0)
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(1.0))


def test_merge_full_tie_keeps_target():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.25, 1.5), 2.0, 1))
    assert merge_1_into_0(maps) == (0, 0)
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(1.0))
    assert maps.robot[0, 7, 1] == 0


def test_merge_without_tie_break_keeps_target_on_equal_fitness():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.0, 1.5), 2.0, 1))
    assert merge_1_into_0(maps, tie_break=False) == (0, 0)
    assert maps.robot[0, 7, 1] == 0


def test_merge_with_positive_eps_uses_the_insert_rule():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (4.0, (7.0, 1.5), 2.0, 1))
    assert merge_1_into_0(maps, fit_eps=1.0) == (0, 1)  # g - 1 beats g on the tie-break, as insert (Q4)
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (6.0, (7.0, 1.5), 2.0, 1))
    assert merge_1_into_0(maps, fit_eps=1.0, tie_break=False) == (0, 0)  # must be better by more than eps


def test_merge_cell_centre_tiebreak():
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (5.0, (7.5, 1.5), 2.0, 1))
    assert merge_1_into_0(maps, tie_mode=TIE_CELL_CENTRE) == (0, 1)
    assert tuple(maps.position[0, 7, 1]) == (7.5, 1.5)


def test_merge_between_different_arrays_counts_changed_cells():
    src = LocalMaps.empty(3, G)
    for k, p in enumerate([(0.5, 0.5), (1.5, 0.5), (2.5, 0.5)]):
        insert_single(src, 2, float(k), p, genome_of(k), 0.1, 2, 0)
    dst = LocalMaps.empty(1, G)
    insert_single(dst, 0, 9.0, (0.5, 0.5), genome_of(9.0), 0.1, 5, 0)
    assert merge(dst, 0, src, 2) == (2, 0)  # cells (1, 0) and (2, 0) filled
    np.testing.assert_array_equal(dst.fitness[0, :3, 0], [9.0, 1.0, 2.0])


def test_merge_reports_cells_filled_and_replaced_and_merge_all_their_sum():
    src = LocalMaps.empty(1, G)
    dst = LocalMaps.empty(1, G)
    for k, (f, p) in enumerate([(1.0, (0.5, 0.5)), (2.0, (1.5, 0.5)), (3.0, (2.5, 0.5)), (4.0, (3.0, 0.5))]):
        insert_single(src, 0, f, p, genome_of(k), 0.1, 1, 0)
    insert_single(dst, 0, 9.0, (0.5, 0.5), genome_of(9.0), 0.1, 5, 0)  # higher: kept
    insert_single(dst, 0, 1.0, (1.5, 0.5), genome_of(9.0), 0.1, 5, 0)  # lower: replaced
    insert_single(dst, 0, 3.0, (2.5, 0.5), genome_of(9.0), 0.1, 5, 0)  # a full tie: kept
    elite = dst.copy()
    got = merge(dst, 0, src, 0)
    assert isinstance(got, Merged)
    assert got == Merged(new_cells=1, improved=1)  # cell (3, 0) filled, (1, 0) replaced
    assert got.changed == 2
    assert merge(dst, 0, src, 0) == (0, 0)
    assert merge_all(elite, src) == 2  # the run-global elite map's count (authors_record): filled + replaced


def test_swarm_map_merges_in_ascending_robot_order():
    maps = LocalMaps.empty(3, G)
    insert_single(maps, 0, 2.0, (0.5, 0.5), genome_of(0.0), 0.1, 0, 0)
    insert_single(maps, 1, 2.0, (0.5, 0.5), genome_of(1.0), 0.1, 1, 0)  # full tie: robot 0 kept
    insert_single(maps, 2, 3.0, (1.5, 0.5), genome_of(2.0), 0.1, 2, 0)
    insert_single(maps, 1, 4.0, (1.5, 0.5), genome_of(1.0), 0.1, 1, 0)  # higher: robot 1 kept
    sm = swarm_map(maps)
    assert sm.n_robots == 1
    np.testing.assert_array_equal(sm.fitness[0, :2, 0], [2.0, 4.0])
    np.testing.assert_array_equal(sm.robot[0, :2, 0], [0, 1])
    assert filled_cells(sm.fitness[0]) == 2
    assert qd_score(sm.fitness[0]) == 6.0


# --------------------------------------------------------------------------------------------------
# properties (hypothesis)
# --------------------------------------------------------------------------------------------------

# positions in cells 0..2 x 0..2 with many exact repeats, so that cells and tie-breaks collide
coord = st.one_of(st.sampled_from([0.0, 0.5, 1.0, 1.25, 1.5, 2.0, 2.25, 2.5, 1 / 14, 15 / 28]),
                  st.floats(0.0, 2.99, allow_nan=False))
candidate = st.tuples(st.integers(0, 2), st.integers(0, 4), coord, coord)  # (row, fitness, p0, p1)
candidates = st.lists(candidate, max_size=25)
eps_values = st.sampled_from([0.0, 1.0, 2.5])
tie_modes = st.sampled_from([TIE_MISSCALED, TIE_CELL_CENTRE])


def filled(cands, n_robots: int = 3, eps: float = 1.0, tie_mode: int = TIE_MISSCALED) -> LocalMaps:
    maps = LocalMaps.empty(n_robots, G)
    for k, (r, f, p0, p1) in enumerate(cands):
        kernel_insert(maps, r % n_robots, float(f), (p0, p1), genome_of(k), 0.1, r, k, eps, tie_mode)
    return maps


@given(candidates, eps_values, tie_modes)
@PROPERTY
def test_insert_single_and_kernel_agree(cands, eps, tie_mode):
    a, b = LocalMaps.empty(3, G), LocalMaps.empty(3, G)
    for k, (r, f, p0, p1) in enumerate(cands):
        sa = insert_single(ruled(a, eps, tie_mode), r, f, (p0, p1), genome_of(k), 0.1, r, k)
        sb = kernel_insert(b, r, float(f), (p0, p1), genome_of(k), 0.1, r, k, eps, tie_mode)
        assert sa == sb
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@given(candidates, candidate, eps_values, tie_modes)
@PROPERTY
def test_insert_never_lowers_a_cell_by_more_than_eps_nor_shrinks_filled_cells(cands, new, eps, tie_mode):
    maps = filled(cands, eps=eps, tie_mode=tie_mode)
    before = maps.copy()
    r, f, p0, p1 = new
    kernel_insert(maps, r, float(f), (p0, p1), genome_of(99), 0.1, r, 99, eps, tie_mode)
    occupied = before.fitness != EMPTY
    assert np.all(maps.fitness[occupied] >= before.fitness[occupied] - eps)
    assert np.all(filled_cells(maps.fitness) >= filled_cells(before.fitness))
    assert filled_cells(maps.fitness).sum() - filled_cells(before.fitness).sum() in (0, 1)


@given(candidates)
@PROPERTY
def test_every_entry_sits_in_the_cell_of_its_stored_position(cands):
    maps = filled(cands)
    for r, i, j in np.argwhere(maps.fitness != EMPTY):
        assert cell_of(*maps.position[r, i, j]) == (i, j)


@given(candidates, tie_modes, st.booleans())
@PROPERTY
def test_merge_is_idempotent(cands, tie_mode, tie_break):
    maps = filled(cands, tie_mode=tie_mode)
    kernel_merge(maps, 0, maps, 1, 0.0, tie_break, tie_mode)
    once = maps.copy()
    assert sum(kernel_merge(maps, 0, maps, 1, 0.0, tie_break, tie_mode)) == 0
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name), getattr(once, name), err_msg=name)


@given(candidates, tie_modes, st.booleans())
@PROPERTY
def test_merge_never_lowers_fitness_and_takes_the_cellwise_max(cands, tie_mode, tie_break):
    maps = filled(cands, tie_mode=tie_mode)
    before = maps.copy()
    changed = sum(kernel_merge(maps, 0, maps, 1, 0.0, tie_break, tie_mode))
    np.testing.assert_array_equal(maps.fitness[0], np.maximum(before.fitness[0], before.fitness[1]))
    differs = (np.any(maps.genome[0] != before.genome[0], axis=-1)
               | (maps.robot[0] != before.robot[0]) | (maps.birth[0] != before.birth[0]))
    assert changed == np.count_nonzero(differs)
    for name in FIELDS:  # the source is read only
        np.testing.assert_array_equal(getattr(maps, name)[1:], getattr(before, name)[1:], err_msg=name)


@given(candidates, st.sampled_from([0.5, 1.0, 2.0]), tie_modes)
@PROPERTY
def test_merge_with_eps_never_lowers_by_more_than_eps(cands, eps, tie_mode):
    maps = filled(cands, tie_mode=tie_mode)
    before = maps.copy()
    kernel_merge(maps, 0, maps, 1, eps, True, tie_mode)
    occupied = before.fitness[0] != EMPTY
    assert np.all(maps.fitness[0][occupied] >= before.fitness[0][occupied] - eps)
    assert filled_cells(maps.fitness[0]) == filled_cells(np.maximum(before.fitness[0], before.fitness[1]))


@given(st.lists(st.one_of(st.tuples(st.just("insert"), candidate), st.tuples(st.just("merge"), candidate)),
                max_size=30))
@PROPERTY
def test_coverage_never_shrinks_under_inserts_and_merges(ops):
    maps = LocalMaps.empty(3, G)
    last = filled_cells(maps.fitness)
    for k, (op, (r, f, p0, p1)) in enumerate(ops):
        if op == "insert":
            kernel_insert(maps, r, float(f), (p0, p1), genome_of(k), 0.1, r, k, 1.0, TIE_MISSCALED)
        else:
            kernel_merge(maps, r, maps, f % 3)
        now = filled_cells(maps.fitness)
        assert np.all(now >= last)
        last = now


@given(candidates)
@PROPERTY
def test_swarm_map_is_the_cellwise_max_of_all_maps(cands):
    maps = filled(cands)
    sm = swarm_map(maps)
    np.testing.assert_array_equal(sm.fitness[0], maps.fitness.max(axis=0))
    np.testing.assert_array_equal(swarm_map_fitness(maps), sm.fitness[0])  # the history's shortcut
    assert filled_cells(sm.fitness[0]) == np.count_nonzero((maps.fitness != EMPTY).any(axis=0))
    best = maps.fitness.max(axis=0)
    assert math.isclose(qd_score(sm.fitness[0]), float(best[best != EMPTY].sum()))


@given(candidates, eps_values, st.booleans())
@PROPERTY
def test_merge_with_origin_records_the_source_instead_of_copying_the_genome(cands, eps, tie_break):
    maps = filled(cands)
    plain, tagged = LocalMaps.empty(1, G), LocalMaps.empty(1, G)
    origin = np.full((maps.n_bins, maps.n_bins), -1, np.int64)
    for r in range(3):  # rows 0, 1, 2 in turn, as M1's merged map takes its senders' maps
        before = plain.fitness[0].copy(), plain.position[0].copy()
        kernel_merge(plain, 0, maps, r, eps, tie_break)
        kernel_merge(tagged, 0, maps, r, eps, tie_break, TIE_MISSCALED, origin, 10 + r)
        taken = (plain.fitness[0] != before[0]) | (plain.position[0] != before[1]).any(axis=-1)
        assert (origin[taken] == 10 + r).all()
    for name in ("fitness", "position", "sigma", "robot", "birth"):
        np.testing.assert_array_equal(getattr(tagged, name), getattr(plain, name))
    assert (tagged.genome == 0).all()  # never copied
    full = plain.fitness[0] != EMPTY
    assert ((origin >= 10) == full).all()
    for i, j in zip(*np.nonzero(full), strict=True):  # each cell's genome is its recorded source's
        np.testing.assert_array_equal(plain.genome[0, i, j], maps.genome[origin[i, j] - 10, i, j])


def test_swarm_map_fitness_under_a_merge_epsilon_is_the_merged_one_not_the_max():
    maps = LocalMaps.empty(2, G, rule=EliteRule(merge_eps=1.0))
    kernel_insert(maps, 0, 2.0, (0.53, 0.53), genome_of(0), 0.1, 0, 0, 1.0, TIE_MISSCALED)
    kernel_insert(maps, 1, 1.5, (0.5, 0.5), genome_of(1), 0.1, 1, 0, 1.0, TIE_MISSCALED)  # tie-break 0
    got = swarm_map_fitness(maps)
    assert got[0, 0] == 1.5  # within merge_eps and a smaller tie-break: the lower fitness is kept
    np.testing.assert_array_equal(got, swarm_map(maps).fitness[0])


# --------------------------------------------------------------------------------------------------
# positions in double (authors-code §10.3) against the plain-Python emulation of the spec
# --------------------------------------------------------------------------------------------------


def test_issue_15_case_a_double_just_below_a_bin_edge_stays_in_the_lower_cell(how):
    """n0 = 3, n1 = 4, d = 35, D = 507.5000000000001: p1 = 0.9999999999999998 is bin 0 (float32 rounds it to 1)."""
    p = descriptor_position(3, 4, 35, 507.5000000000001)
    assert p == spec_position(3, 4, 35, 507.5000000000001)
    assert p[1] == 0.9999999999999998
    assert np.float32(p[1]) == 1.0
    assert cells_of(np.array([p])).tolist() == [[6, 0]] == [list(spec_cell(p))]
    maps = LocalMaps.empty(1, G)
    assert insert_via(how, maps, 0, 3.0, p, genome_of(1.0), 0.1, 0, 800)
    assert maps.fitness[0, 6, 0] == 3.0
    assert maps.fitness[0, 6, 1] == EMPTY
    assert tuple(maps.position[0, 6, 0]) == p


def test_issue_15_case_b_the_double_position_decides_a_tie_that_float32_hid(how):
    """Occupant (8, 20, 700, 700) fitness 28, candidate (9, 20, 700, 700) fitness 29, both cell (4, 14).

    In double the candidate's tie-break is 0 (p = (4.5, 14.5)) and the occupant's 14.5 x 8/28 misses
    58/14 in float32 by ~7e-8, so the candidate wins; with float32 positions both were 0 and it lost.
    """
    old, new = descriptor_position(8, 20, 700, 700.0), descriptor_position(9, 20, 700, 700.0)
    assert cells_of(np.array([old, new])).tolist() == [[4, 14], [4, 14]]
    assert tiebreak(*new) == 0.0 < tiebreak(*old) == spec_tiebreak(old)
    assert tiebreak(np.float32(old[0]), np.float32(old[1])) == 0.0  # what float32 storage gave
    maps = LocalMaps.empty(1, G)
    assert insert_via(how, maps, 0, 28.0, old, genome_of(1.0), 0.1, 0, 800)
    assert insert_via(how, maps, 0, 29.0, new, genome_of(2.0), 0.1, 1, 800)
    assert maps.fitness[0, 4, 14] == 29.0
    assert maps.robot[0, 4, 14] == 1
    cells, cells_f32 = {}, {}
    assert spec_insert(cells, 28, old)
    assert spec_insert(cells, 29, new)
    f32 = [(float(np.float32(p[0])), float(np.float32(p[1]))) for p in (old, new)]
    assert spec_insert(cells_f32, 28, f32[0])
    assert not spec_insert(cells_f32, 29, f32[1])  # the decision the float32 positions made


def test_c_round_rounds_halves_up_and_just_below_half_down():
    below = math.nextafter(0.5, 0.0)  # 0.5 - 2^-54: floor(below + 0.5) would give 1
    assert _c_round(below) == spec_c_round(below) == 0.0
    assert math.floor(below + 0.5) == 1
    for k in range(0, 204):
        for y in (k + 0.5, math.nextafter(k + 0.5, 0.0), float(k)):
            assert _c_round(y) == spec_c_round(y), y
        assert spec_c_round(k + 0.5) == k + 1
        for p in (nudged((k + 0.5) / 14.0, s) for s in range(-3, 4)):
            assert tiebreak(p, 0.0) == spec_tiebreak((p, 0.0)), p


def nudged(x: float, steps: int) -> float:
    """x moved by ``steps`` ulps (negative: down)."""
    for _ in range(abs(steps)):
        x = math.nextafter(x, math.inf if steps > 0 else -math.inf)
    return x


def edge_norm(d: int, target: float, steps: int) -> float:
    """A normaliser D that puts (d / D) x 14.5 within a few ulps of ``target`` (a bin edge or half-step)."""
    return nudged(d * 14.5 / target, steps)


# the targets near which a coordinate is adversarial: bin edges k and the tie-break's half-steps (m + 0.5) / 14
EDGES = [float(k) for k in range(1, 15)] + [(m + 0.5) / 14.0 for m in range(203)]
TOTALS = [29, 58, 87, 203, 406, 812]  # token totals that put 14.5 n0 / (n0 + n1) on, or next to, the same targets


def random_descriptors(rng: np.random.Generator, n: int) -> list[tuple[int, int, int, float]]:
    """``n`` descriptors (n0, n1, d, D) as Python ints and floats: half ordinary, half adversarial."""
    out = []
    for _ in range(n):
        total = int(rng.choice(TOTALS)) if rng.random() < 0.3 else int(rng.integers(0, 40))
        n0 = int(rng.integers(0, total + 1))
        n1 = total - n0 if rng.random() < 0.9 else 0
        d = 0 if rng.random() < 0.05 else int(rng.integers(1, 1000))
        if d > 0 and rng.random() < 0.5:
            norm = edge_norm(d, EDGES[int(rng.integers(len(EDGES)))], int(rng.integers(-4, 5)))
        else:
            norm = float(rng.uniform(500.0, 1000.0))
        out.append((n0, n1, d, norm))
    return out


def real_positions(descs: list[tuple[int, int, int, float]]) -> np.ndarray:
    n0, n1, d, norm = (np.array(col) for col in zip(*descs, strict=True))
    return descriptor_positions(n0, n1, d, norm)


def test_sweep_positions_and_cells_match_the_spec_emulation():
    descs = random_descriptors(np.random.default_rng(15), 20_000)
    pos = real_positions(descs)
    cells = cells_of(pos)
    float32_moves_a_cell = 0
    for k, desc in enumerate(descs):
        p = spec_position(*desc)
        assert (pos[k, 0], pos[k, 1]) == p, desc  # bit for bit, in double
        assert tuple(cells[k]) == spec_cell(p), desc
        f32 = (float(np.float32(p[0])), float(np.float32(p[1])))
        float32_moves_a_cell += spec_cell(f32) != spec_cell(p)
    assert float32_moves_a_cell > 100  # the sweep is adversarial enough to see float32 binning


@pytest.mark.parametrize("eps", [1.0, 0.0])
def test_sweep_insert_and_merge_decisions_match_the_spec_emulation(eps):
    """10,000 inserts into 4 LocalMaps (the batch insert, as the boundary), then the swarm-map, against §11-§12."""
    rng = np.random.default_rng(150 + int(eps))
    n_robots, steps = 4, 2_500
    maps = LocalMaps.empty(n_robots, G)
    spec = [{} for _ in range(n_robots)]
    spec_f32 = [{} for _ in range(n_robots)]  # the same emulation fed float32 positions: the old code
    by_tiebreak = {True: 0, False: 0}
    differs_from_f32 = 0
    for step in range(steps):
        descs = random_descriptors(rng, n_robots)
        pos = real_positions(descs)
        fit = rng.integers(0, 7, n_robots)
        stored = insert(ruled(maps, eps), fit.astype(float), pos, np.tile(genome_of(step), (n_robots, 1)),
                        np.full(n_robots, 0.1), np.arange(n_robots), np.full(n_robots, step))
        for r, desc in enumerate(descs):
            p = spec_position(*desc)
            c = spec_cell(p)
            tie = c in spec[r] and abs(float(fit[r]) - spec[r][c][0]) <= eps
            occupied = c in spec[r]
            expected = spec_insert(spec[r], int(fit[r]), p, eps)
            assert stored[r] == spec_status(expected, occupied), (step, r, desc)
            if tie:
                by_tiebreak[expected] += 1
            f32 = (float(np.float32(p[0])), float(np.float32(p[1])))
            differs_from_f32 += spec_insert(spec_f32[r], int(fit[r]), f32, eps) != expected
    for r in range(n_robots):
        assert as_spec_map(maps, r) == spec[r]
    assert as_spec_map(swarm_map(maps), 0) == spec_swarm_map(spec)
    assert min(by_tiebreak.values()) > 100  # the tie-break decided many inserts, both ways
    assert differs_from_f32 > 0  # and float32 positions would have decided some differently


norms = st.one_of(st.floats(500.0, 1000.0),
                  st.tuples(st.sampled_from(EDGES), st.integers(-4, 4)))


@st.composite
def descriptor(draw) -> tuple[int, int, int, float]:
    """(n0, n1, d, D), D either ordinary or a few ulps from putting p1 on a bin edge or tie-break half-step."""
    total = draw(st.one_of(st.integers(0, 40), st.sampled_from(TOTALS)))
    n0 = draw(st.integers(0, total))
    d = draw(st.integers(0, 999))
    norm = draw(norms)
    if isinstance(norm, tuple):
        norm = edge_norm(d, *norm) if d > 0 else 700.0
    return n0, total - n0, d, norm


@given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 6), descriptor()), max_size=40),
       st.sampled_from([0.0, 1.0]))
@PROPERTY
def test_insert_and_swarm_map_match_the_spec_emulation(cands, eps):
    maps = LocalMaps.empty(3, G)
    spec = [{}, {}, {}]
    for k, (r, f, desc) in enumerate(cands):
        p0, p1 = descriptor_position(*desc)
        status = kernel_insert(maps, r, float(f), (p0, p1), genome_of(k), 0.1, r, k, eps, TIE_MISSCALED)
        occupied = spec_cell(spec_position(*desc)) in spec[r]
        assert status == spec_status(spec_insert(spec[r], f, spec_position(*desc), eps), occupied)
    for r in range(3):
        assert as_spec_map(maps, r) == spec[r]
    assert as_spec_map(swarm_map(maps), 0) == spec_swarm_map(spec)


def _maps_sharing_entries(rng: np.random.Generator, n_bins: int = 15) -> LocalMaps:
    """Two rows as EDQD-M3's maps are: many cells hold the same entry on both sides, the rest empty on one
    side, equal in fitness with another position (a tie), higher, lower, or -0.0 against +0.0."""
    maps = LocalMaps.empty(2, G, n_bins)
    shape = (n_bins, n_bins)
    for r in range(2):
        maps.fitness[r] = rng.integers(0, 4, shape)
        maps.position[r] = rng.integers(0, 4, (*shape, 2)) / 4.0
        maps.genome[r] = rng.standard_normal((*shape, G))
        maps.sigma[r] = rng.random(shape)
        maps.robot[r] = rng.integers(0, 200, shape)
        maps.birth[r] = rng.integers(0, 1000, shape)
    same = rng.random(shape) < 0.6
    for name in FIELDS:
        getattr(maps, name)[1][same] = getattr(maps, name)[0][same]
    for r in range(2):
        maps.fitness[r][rng.random(shape) < 0.15] = EMPTY
    zero = rng.random(shape) < 0.05
    maps.fitness[0][zero], maps.fitness[1][zero] = 0.0, -0.0
    return maps


def _merge_reference(maps: LocalMaps, d: int, s: int, eps: float, tie_break: bool, tie_mode: int) -> tuple[int, int]:
    """The merge rule of authors-code §12 cell by cell in plain Python (merge_row's docstring states it): the cells
    filled and the cells replaced."""
    new_cells = improved = 0
    for i, j in np.ndindex(maps.fitness.shape[1:]):
        sf, df = float(maps.fitness[s, i, j]), float(maps.fitness[d, i, j])
        if sf == EMPTY:
            continue
        take = df == EMPTY or sf - df > eps or (tie_break and abs(sf - df) <= eps and tiebreak(
            *maps.position[d, i, j], tie_mode) > tiebreak(*maps.position[s, i, j], tie_mode))
        if take:
            new_cells += df == EMPTY
            improved += df != EMPTY
            for name in FIELDS:
                getattr(maps, name)[d, i, j] = getattr(maps, name)[s, i, j]
    return new_cells, improved


@pytest.mark.parametrize("eps", [0.0, 1.0])
@pytest.mark.parametrize("tie_break", [True, False])
@pytest.mark.parametrize("tie_mode", [TIE_MISSCALED, TIE_CELL_CENTRE])
def test_merge_row_first_pass_skips_only_cells_the_rule_would_keep(eps, tie_break, tie_mode):
    """merge_row sends only the filled source cells whose entry differs from the target's through the rule; on
    maps that share most entries (as EDQD-M3's do) it gives the maps and counts (cells filled, cells replaced) of
    the rule applied to every cell: a cell skipped wrongly would show."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        maps = _maps_sharing_entries(rng)
        ref = maps.copy()
        got = [kernel_merge(maps, 1, maps, 0, eps, tie_break, tie_mode),
               kernel_merge(maps, 0, maps, 1, eps, tie_break, tie_mode)]
        want = [_merge_reference(ref, 1, 0, eps, tie_break, tie_mode),
                _merge_reference(ref, 0, 1, eps, tie_break, tie_mode)]
        assert got == want
        assert sum(got[0]) > 0  # the first pass had cells to pass on
        for name in FIELDS:
            np.testing.assert_array_equal(getattr(maps, name), getattr(ref, name), err_msg=name)


def test_localmaps_refuse_arrays_that_are_not_c_contiguous():
    """The merge kernel reads a row as one flat run of cells, so LocalMaps takes only C-contiguous arrays."""
    maps = LocalMaps.empty(2, G)
    arrays = list(maps.arrays())
    arrays[1] = np.zeros((2, 15, 16, 2))[:, :, :15]  # position, a view with gaps
    with pytest.raises(ValueError, match="position must be C-contiguous"):
        LocalMaps(*arrays)
