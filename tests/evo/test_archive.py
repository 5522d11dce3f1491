"""Tests of the map archive: descriptor and binning (authors-code §10), insert (§11), merge (§12), select (§13.2)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from edqd.evo import (
    EMPTY,
    FIELDS,
    TIE_CELL_CENTRE,
    TIE_MISSCALED,
    LocalMaps,
    cell_of,
    cells_of,
    coverage,
    descriptor_position,
    descriptor_positions,
    insert_all,
    insert_entry,
    insert_one,
    merge_row,
    qd_score,
    select_filled_cell,
    swarm_map,
    tie_mode_code,
    tiebreak,
    token_ratio,
)
from edqd.evo._archive import _c_round

G = 3  # genome length used by the small hand-made maps
HALF_STEP = 1.0 / 28.0  # the largest mis-scaled distance per dimension: half of 1/14
PROPERTY = settings(max_examples=60, deadline=None)


# --------------------------------------------------------------------------------------------------
# factories
# --------------------------------------------------------------------------------------------------


def genome_of(k: float) -> np.ndarray:
    """A recognisable genome: every gene is k."""
    return np.full(G, k, dtype=np.float32)


def maps_with_one_elite(tie_mode: int = TIE_MISSCALED) -> tuple[LocalMaps, tuple[int, int, int]]:
    """Two empty maps except robot 0's cell (7, 1): fitness 5 at (7.25, 1.5), genome 1, sigma 0.1.

    Under the mis-scaled tie-break (7.25, 1.5) is worth (1/28)^2 (7.25 = 101.5 / 14 is halfway
    between multiples of 1/14, 1.5 = 21 / 14 is one); under cell_centre it is 0.25^2 = 0.0625.
    """
    maps = LocalMaps.empty(2, G)
    assert insert_one(maps, 0, 5.0, (7.25, 1.5), genome_of(1.0), 0.1, 0, 800, tie_mode=tie_mode)
    return maps, (0, 7, 1)


def insert_via(how: str, maps: LocalMaps, r: int, f: float, p: tuple[float, float], genome: np.ndarray,
               sigma: float, rid: int, bd: int, eps: float = 1.0, tie_mode: int = TIE_MISSCALED) -> bool:
    """Insert through one of the three insert paths (the twins must agree)."""
    if how == "one":
        return insert_one(maps, r, f, p, genome, sigma, rid, bd, eps, tie_mode)
    if how == "entry":
        return bool(insert_entry(*maps.arrays(), r, float(f), float(p[0]), float(p[1]),
                                 np.asarray(genome, np.float32), float(sigma), rid, bd, float(eps), tie_mode))
    n = maps.n_robots
    mask = np.arange(n) == r
    stored = insert_all(maps, np.full(n, f), np.tile(p, (n, 1)), np.tile(genome, (n, 1)), np.full(n, sigma),
                        np.full(n, rid), np.full(n, bd), eps, tie_mode, mask=mask)
    assert not stored[~mask].any()
    return bool(stored[r])


@pytest.fixture(params=["one", "entry", "all"])
def how(request) -> str:
    """Run each insert test through insert_one, insert_entry and insert_all."""
    return request.param


def entry_at(maps: LocalMaps, cell: tuple[int, int, int]) -> dict:
    return {name: np.array(arr[cell]) for name, arr in maps.as_dict().items()}


# --------------------------------------------------------------------------------------------------
# the authors' arithmetic, emulated in plain Python (authors-code §10.3, §11, §12)
# --------------------------------------------------------------------------------------------------
# Independent of edqd.evo: Python floats are the C++ doubles, numpy.float32 scalars its floats. A map
# is a dict cell -> (fitness, (p0, p1)); the position is never rounded to float32.


def spec_position(n0: int, n1: int, d: int, norm: float) -> tuple[float, float]:
    """(p0, p1) in double: p0 = 14.5 r, p1 = (d / D) x 14.5, p1 < 0 -> 0, p1 > 14 -> 14.5, d = 0 -> 0 (§10)."""
    r = 0.5
    if n1 > 0:
        r = n0 / (n0 + n1)
    elif n0 > 0:
        r = 1.0
    p1 = 0.0
    if d > 0:
        p1 = (d / norm) * 14.5
        if p1 < 0.0:
            p1 = 0.0
        if p1 > 14.0:
            p1 = 14.5
    return 14.5 * r, p1


def spec_cell(p: tuple[float, float]) -> tuple[int, int]:
    """The C++ integer cast of each double coordinate (§10.3); it truncates, = floor for p >= 0."""
    assert type(p[0]) is float
    assert type(p[1]) is float
    return int(p[0]), int(p[1])


def spec_c_round(y: float) -> float:
    """C round for y >= 0, halves away from zero; y - floor(y) is exact in double, so the half test is too."""
    k = math.floor(y)
    return float(k + 1) if y - k >= 0.5 else float(k)


def spec_tiebreak(p: tuple[float, float]) -> float:
    """Σ_d (p_d - round(14 p_d) / 14)^2: rounded value and divisor float32, the rest double (§11, Q3)."""
    total = 0.0
    for x in p:
        q = np.float32(spec_c_round(14.0 * x)) / np.float32(14.0)
        assert type(q) is np.float32  # a float quotient, as in the C++
        diff = x - float(q)
        total += diff * diff
    return total


def spec_insert(cells: dict, f: int, p: tuple[float, float], eps: float = 1.0) -> bool:
    """§11: store if the cell is empty, f - g > eps, or |f - g| <= eps and tiebreak(p) < tiebreak(q)."""
    c = spec_cell(p)
    store = c not in cells
    if not store:
        g, q = cells[c]
        diff = float(f) - float(g)
        store = diff > eps or (abs(diff) <= eps and spec_tiebreak(p) < spec_tiebreak(q))
    if store:
        cells[c] = (f, p)
    return store


def spec_swarm_map(maps: list[dict]) -> dict:
    """§12: merge every map in ascending order into an empty one; a ranks below b if a.f < b.f, or equal
    fitness and tiebreak(a) > tiebreak(b)."""
    out: dict = {}
    for m in maps:
        for c, (f, p) in m.items():
            if c not in out or out[c][0] < f or (out[c][0] == f and spec_tiebreak(out[c][1]) > spec_tiebreak(p)):
                out[c] = (f, p)
    return out


def as_spec_map(maps: LocalMaps, r: int) -> dict:
    """Row ``r`` of real maps in the emulation's form: cell -> (fitness, position as Python floats)."""
    return {(int(i), int(j)): (float(maps.fitness[r, i, j]), (float(maps.position[r, i, j, 0]),
                                                            float(maps.position[r, i, j, 1])))
            for i, j in np.argwhere(maps.fitness[r] != EMPTY)}


# --------------------------------------------------------------------------------------------------
# LocalMaps
# --------------------------------------------------------------------------------------------------


def test_empty_maps_have_sentinel_fitness_and_field_shapes():
    maps = LocalMaps.empty(4, 126)
    assert (maps.n_robots, maps.n_bins, maps.n_weights) == (4, 15, 126)
    np.testing.assert_array_equal(maps.fitness, np.full((4, 15, 15), EMPTY, np.float32))
    assert maps.position.shape == (4, 15, 15, 2)
    assert maps.genome.shape == (4, 15, 15, 126)
    assert {k: v.dtype for k, v in maps.as_dict().items()} == {
        "fitness": np.float32, "position": np.float64, "genome": np.float32,
        "sigma": np.float32, "robot": np.int32, "birth": np.int32}
    assert tuple(maps.as_dict()) == FIELDS


def test_from_dict_round_trips_and_names_missing_field():
    maps, _ = maps_with_one_elite()
    again = LocalMaps.from_dict(maps.as_dict())
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(again, name), getattr(maps, name))
    data = maps.as_dict()
    del data["birth"]
    with pytest.raises(KeyError, match="birth"):
        LocalMaps.from_dict(data)


def test_localmaps_rejects_wrong_dtype_and_shape():
    maps = LocalMaps.empty(2, G)
    with pytest.raises(TypeError, match="LocalMaps.robot must be a int32"):
        LocalMaps(*maps.arrays()[:4], maps.robot.astype(np.int64), maps.birth)
    with pytest.raises(TypeError, match="LocalMaps.position must be a float64"):  # double, authors-code §10.3
        LocalMaps(maps.fitness, maps.position.astype(np.float32), *maps.arrays()[2:])
    with pytest.raises(ValueError, match=r"LocalMaps.sigma must have shape \(2, 15, 15\)"):
        LocalMaps(*maps.arrays()[:3], maps.sigma[:1], maps.robot, maps.birth)
    with pytest.raises(ValueError, match="n_robots must be >= 1"):
        LocalMaps.empty(0, G)


def test_row_is_a_writable_view():
    maps = LocalMaps.empty(3, G)
    one = maps.row(2)
    assert one.n_robots == 1
    insert_one(one, 0, 3.0, (0.5, 0.5), genome_of(2.0), 0.1, 2, 0)
    assert maps.fitness[2, 0, 0] == 3.0
    with pytest.raises(IndexError, match=r"r must be in \[0, 3\)"):
        maps.row(3)


def test_copy_is_independent():
    maps, cell = maps_with_one_elite()
    other = maps.copy()
    other.fitness[cell] = 9.0
    assert maps.fitness[cell] == 5.0


# --------------------------------------------------------------------------------------------------
# behaviour descriptor and binning (authors-code §10, Q19, Q20)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("n0", "n1", "expected"), [(0, 0, 0.5), (0, 3, 0.0), (3, 0, 1.0), (1, 3, 0.25)])
def test_token_ratio_is_fraction_of_group0(n0, n1, expected):
    assert token_ratio(n0, n1) == expected


def test_no_tokens_gives_ratio_half_and_bin_7():
    p0, p1 = descriptor_position(0, 0, 0, 900.0)
    assert (p0, p1) == (7.25, 0.0)
    assert cell_of(p0, p1) == (7, 0)
    assert descriptor_position(0, 0, 0, 900.0, bin_scale=15.0)[0] == 7.5
    assert descriptor_position(0, 0, 0, 900.0, ratio_when_no_tokens=0.0)[0] == 0.0


def test_ratio_one_is_bin_14():
    p0, _ = descriptor_position(4, 0, 0, 900.0)
    assert p0 == 14.5
    assert cell_of(p0, 0.0) == (14, 0)


def test_bin_14_is_half_width_under_14_5_scale():
    # bin k covers r in [k / 14.5, (k + 1) / 14.5); bin 14 only [14 / 14.5, 1]
    tiny = 1e-9
    assert cell_of(14.5 * (13 / 14.5 - tiny), 0.0)[0] == 12
    assert cell_of(14.5 * (13 / 14.5 + tiny), 0.0)[0] == 13
    assert cell_of(14.5 * (14 / 14.5 - tiny), 0.0)[0] == 13
    assert cell_of(14.5 * (14 / 14.5 + tiny), 0.0)[0] == 14
    r = np.linspace(0.0, 1.0, 29_001)
    counts = np.bincount([cell_of(14.5 * x, 0.0)[0] for x in r], minlength=15)
    assert counts[14] == pytest.approx(counts[13] / 2, rel=0.01)


def test_ratio_counts_near_top_edge():
    assert cell_of(*descriptor_position(27, 1, 0, 900.0))[0] == 13  # r = 0.9643 < 14 / 14.5
    assert cell_of(*descriptor_position(29, 1, 0, 900.0))[0] == 14  # r = 0.9667


def test_distance_zero_gives_zero():
    assert descriptor_position(1, 1, 0, 900.0)[1] == 0.0


def test_distance_is_scaled_by_14_5():
    assert descriptor_position(1, 1, 100, 1000.0)[1] == pytest.approx(1.45)
    assert cell_of(*descriptor_position(1, 1, 100, 1000.0))[1] == 1


def test_distance_above_14_is_moved_to_14_5_still_bin_14():
    kept = descriptor_position(1, 1, 965, 1000.0)[1]  # 13.9925: below the clamp, bin 13
    assert kept == pytest.approx(13.9925)
    assert cell_of(0.0, kept)[1] == 13
    moved = descriptor_position(1, 1, 966, 1000.0)[1]  # 14.007 > 14 -> 14.5
    assert moved == 14.5
    assert cell_of(0.0, moved)[1] == 14


def test_distance_ratio_above_one_clamps_to_bin_14():
    # end-position normaliser: start at the rim, end at the centre (authors-code §10.2)
    _, p1 = descriptor_position(1, 1, 959, 500.0)
    assert p1 == 14.5
    assert cell_of(0.0, p1)[1] == 14


def test_fifteen_scale_gives_equal_bins_and_clamps_to_bin_14():
    p0, p1 = descriptor_position(4, 0, 966, 1000.0, bin_scale=15.0)
    assert p0 == 15.0  # ratio 1 sits on the top edge ...
    assert p1 == pytest.approx(14.49)  # ... and the distance is not moved to the edge
    assert cell_of(p0, p1) == (14, 14)
    assert descriptor_position(1, 1, 1918, 1000.0, bin_scale=15.0)[1] == 15.0  # d / D > 1 -> 1
    # 15 equal bins in r: bin 14 covers [14 / 15, 1]
    assert cell_of(15.0 * (14 / 15 - 1e-9), 0.0)[0] == 13
    assert cell_of(15.0 * (14 / 15 + 1e-9), 0.0)[0] == 14


def test_cell_of_clamps_to_grid():
    assert cell_of(-0.5, 99.0) == (0, 14)
    assert cell_of(2.0, 3.0, 5) == (2, 3)
    assert cell_of(5.0, 4.99, 5) == (4, 4)


def test_descriptor_rejects_bad_arguments():
    with pytest.raises(ValueError, match="bin_scale must be n_bins - 0.5"):
        descriptor_position(0, 0, 0, 900.0, bin_scale=10.0)
    with pytest.raises(ValueError, match="norm must be > 0"):
        descriptor_position(0, 0, 1, 0.0)
    with pytest.raises(ValueError, match="ratio_when_no_tokens must be in"):
        descriptor_position(0, 0, 0, 900.0, ratio_when_no_tokens=1.5)
    with pytest.raises(ValueError, match=r"max_dist must have shape \(n_robots,\) = \(2,\)"):
        descriptor_positions(np.zeros(2), np.zeros(2), np.zeros(3), np.ones(2))


@given(st.lists(st.tuples(st.integers(0, 30), st.integers(0, 30), st.integers(0, 1500),
                          st.floats(400.0, 1000.0)), min_size=1, max_size=8),
       st.sampled_from([14.5, 15.0]))
@PROPERTY
def test_descriptor_positions_match_scalar_and_stay_in_range(rows, scale):
    n0, n1, d, norm = (np.array(c) for c in zip(*rows, strict=True))
    batch = descriptor_positions(n0, n1, d, norm, bin_scale=scale)
    for k, row in enumerate(rows):
        np.testing.assert_array_equal(batch[k], descriptor_position(*row, bin_scale=scale))
    assert np.all((batch >= 0) & (batch <= scale))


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
    assert tie_mode_code("misscaled") == TIE_MISSCALED


def test_tiebreak_cell_centre_measures_distance_to_cell_centre():
    assert tiebreak(7.5, 1.5, TIE_CELL_CENTRE) == 0.0
    assert tiebreak(7.25, 1.5, TIE_CELL_CENTRE) == 0.0625
    assert tiebreak(14.5, 14.5, TIE_CELL_CENTRE) == 0.0
    assert tiebreak(15.0, 15.0, TIE_CELL_CENTRE) == 0.5  # 15-scale: clamped into cell 14
    assert tie_mode_code("cell_centre") == TIE_CELL_CENTRE
    with pytest.raises(ValueError, match="tie_break must be one of"):
        tie_mode_code("centre")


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


def test_insert_one_validates_arguments():
    maps = LocalMaps.empty(2, G)
    with pytest.raises(IndexError, match=r"r must be in \[0, 2\)"):
        insert_one(maps, 2, 1.0, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0)
    with pytest.raises(ValueError, match="fitness must be >= 0"):
        insert_one(maps, 0, EMPTY, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0)
    with pytest.raises(ValueError, match=r"genome must have shape \(n_weights,\) = \(3,\)"):
        insert_one(maps, 0, 1.0, (0.0, 0.0), np.zeros(4), 0.1, 0, 0)
    with pytest.raises(ValueError, match="eps must be >= 0"):
        insert_one(maps, 0, 1.0, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0, eps=-1.0)
    with pytest.raises(ValueError, match="tie_mode must be one of"):
        insert_one(maps, 0, 1.0, (0.0, 0.0), genome_of(1.0), 0.1, 0, 0, tie_mode=2)


def test_insert_all_validates_arguments():
    maps = LocalMaps.empty(2, G)
    ok = {"fitness": np.ones(2), "position": np.zeros((2, 2)), "genome": np.zeros((2, G)),
          "sigma": np.ones(2), "robot": np.arange(2), "birth": np.zeros(2)}
    with pytest.raises(ValueError, match=r"position must have shape \(2, 2\), got \(2, 3\)"):
        insert_all(maps, **{**ok, "position": np.zeros((2, 3))})
    with pytest.raises(ValueError, match=r"mask must have shape \(2,\)"):
        insert_all(maps, **ok, mask=np.ones(3, bool))
    with pytest.raises(ValueError, match="fitness must be >= 0"):
        insert_all(maps, **{**ok, "fitness": np.array([1.0, -1.0])})
    np.testing.assert_array_equal(insert_all(maps, **ok), [True, True])


def test_insert_all_puts_each_candidate_in_its_own_map():
    maps = LocalMaps.empty(3, G)
    stored = insert_all(maps, np.array([1.0, 2.0, 3.0]), np.array([[0.5, 0.5], [7.25, 0.0], [14.5, 14.5]]),
                        np.repeat(np.arange(3.0)[:, None], G, axis=1), np.full(3, 0.1), np.arange(3),
                        np.full(3, 800), mask=np.array([True, True, False]))
    np.testing.assert_array_equal(stored, [True, True, False])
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
            assert insert_one(maps, r, f, p, genome_of(k), 0.1 * (r + 1), rid, 800 * r)
    return maps


def merge(maps: LocalMaps, **kwargs) -> int:
    return merge_row(*maps.arrays(), 0, *maps.arrays(), 1, **kwargs)


def test_merge_into_empty_copies_whole_entry():
    maps = two_maps(None, (3.0, (2.5, 4.5), 9.0, 7))
    assert merge(maps) == 1
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name)[0], getattr(maps, name)[1], err_msg=name)


def test_merge_never_copies_an_empty_cell():
    maps = two_maps((3.0, (2.5, 4.5), 9.0, 7), None)
    before = maps.copy()
    assert merge(maps) == 0
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name), getattr(before, name), err_msg=name)
    both_empty = LocalMaps.empty(2, G)
    assert merge(both_empty) == 0
    np.testing.assert_array_equal(both_empty.fitness, LocalMaps.empty(2, G).fitness)


def test_merge_strictly_higher_fitness_replaces_and_lower_never():
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (6.0, (7.25, 1.5 + HALF_STEP), 2.0, 1))
    assert merge(maps) == 1
    assert maps.fitness[0, 7, 1] == 6.0
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (4.0, (7.0, 1.5), 2.0, 1))
    assert merge(maps) == 0  # no epsilon in merge (Q5), unlike insert
    assert maps.fitness[0, 7, 1] == 5.0


def test_merge_equal_fitness_tiebreak_decides():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.0, 1.5), 2.0, 1))
    assert merge(maps) == 1  # target ranks below: its tie-break value is larger
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(2.0))
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (5.0, (7.25, 1.5), 2.0, 1))
    assert merge(maps) == 0
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(1.0))


def test_merge_full_tie_keeps_target():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.25, 1.5), 2.0, 1))
    assert merge(maps) == 0
    np.testing.assert_array_equal(maps.genome[0, 7, 1], genome_of(1.0))
    assert maps.robot[0, 7, 1] == 0


def test_merge_without_tie_break_keeps_target_on_equal_fitness():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (5.0, (7.0, 1.5), 2.0, 1))
    assert merge(maps, tie_break=False) == 0
    assert maps.robot[0, 7, 1] == 0


def test_merge_with_positive_eps_uses_the_insert_rule():
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (4.0, (7.0, 1.5), 2.0, 1))
    assert merge(maps, fit_eps=1.0) == 1  # g - 1 beats g on the tie-break, as insert (Q4)
    maps = two_maps((5.0, (7.25, 1.5), 1.0, 0), (6.0, (7.0, 1.5), 2.0, 1))
    assert merge(maps, fit_eps=1.0, tie_break=False) == 0  # must be better by more than eps


def test_merge_cell_centre_tiebreak():
    maps = two_maps((5.0, (7.0, 1.5), 1.0, 0), (5.0, (7.5, 1.5), 2.0, 1))
    assert merge(maps, tie_mode=TIE_CELL_CENTRE) == 1
    assert tuple(maps.position[0, 7, 1]) == (7.5, 1.5)


def test_merge_between_different_arrays_counts_changed_cells():
    src = LocalMaps.empty(3, G)
    for k, p in enumerate([(0.5, 0.5), (1.5, 0.5), (2.5, 0.5)]):
        insert_one(src, 2, float(k), p, genome_of(k), 0.1, 2, 0)
    dst = LocalMaps.empty(1, G)
    insert_one(dst, 0, 9.0, (0.5, 0.5), genome_of(9.0), 0.1, 5, 0)
    assert merge_row(*dst.arrays(), 0, *src.arrays(), 2) == 2
    np.testing.assert_array_equal(dst.fitness[0, :3, 0], [9.0, 1.0, 2.0])


def test_swarm_map_merges_in_ascending_robot_order():
    maps = LocalMaps.empty(3, G)
    insert_one(maps, 0, 2.0, (0.5, 0.5), genome_of(0.0), 0.1, 0, 0)
    insert_one(maps, 1, 2.0, (0.5, 0.5), genome_of(1.0), 0.1, 1, 0)  # full tie: robot 0 kept
    insert_one(maps, 2, 3.0, (1.5, 0.5), genome_of(2.0), 0.1, 2, 0)
    insert_one(maps, 1, 4.0, (1.5, 0.5), genome_of(1.0), 0.1, 1, 0)  # higher: robot 1 kept
    sm = swarm_map(maps)
    assert sm.n_robots == 1
    np.testing.assert_array_equal(sm.fitness[0, :2, 0], [2.0, 4.0])
    np.testing.assert_array_equal(sm.robot[0, :2, 0], [0, 1])
    assert coverage(sm.fitness[0]) == 2
    assert qd_score(sm.fitness[0]) == 6.0


def test_coverage_and_qd_score_per_map():
    maps = LocalMaps.empty(2, G)
    insert_one(maps, 0, 0.0, (0.5, 0.5), genome_of(0.0), 0.1, 0, 0)  # fitness 0 is a filled cell
    insert_one(maps, 0, 3.0, (1.5, 0.5), genome_of(0.0), 0.1, 0, 0)
    np.testing.assert_array_equal(coverage(maps.fitness), [2, 0])
    np.testing.assert_array_equal(qd_score(maps.fitness), [3.0, 0.0])
    assert coverage(maps.fitness[1]) == 0


# --------------------------------------------------------------------------------------------------
# selection (authors-code §13.2)
# --------------------------------------------------------------------------------------------------


def test_select_from_empty_map_returns_minus_one_without_drawing():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert select_filled_cell(LocalMaps.empty(1, G).fitness[0], rng) == (-1, -1)
    assert rng.bit_generator.state == state


def test_select_matches_authors_rejection_draws():
    maps = LocalMaps.empty(1, G)
    for p in [(0.5, 0.5), (7.25, 3.5), (14.5, 14.5)]:
        insert_one(maps, 0, 1.0, p, genome_of(1.0), 0.1, 0, 0)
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
        insert_one(maps, 0, 1.0, p, genome_of(1.0), 0.1, 0, 0)
    rng = np.random.default_rng(1)
    picks = [select_filled_cell(maps.fitness[0], rng) for _ in range(3000)]
    counts = {c: picks.count(c) for c in [(0, 0), (7, 3), (14, 14)]}
    assert sum(counts.values()) == 3000
    for n in counts.values():
        assert abs(n - 1000) < 100  # sd = sqrt(3000 * 1/3 * 2/3) = 26


def test_select_same_seed_same_cells():
    maps = LocalMaps.empty(1, G)
    for k in range(10):
        insert_one(maps, 0, 1.0, (k + 0.5, 14 - k), genome_of(1.0), 0.1, 0, 0)
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    assert [select_filled_cell(maps.fitness[0], a) for _ in range(20)] == [
        select_filled_cell(maps.fitness[0], b) for _ in range(20)]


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
        insert_entry(*maps.arrays(), r % n_robots, float(f), p0, p1, genome_of(k), 0.1, r, k, eps, tie_mode)
    return maps


@given(candidates, eps_values, tie_modes)
@PROPERTY
def test_insert_one_and_kernel_agree(cands, eps, tie_mode):
    a, b = LocalMaps.empty(3, G), LocalMaps.empty(3, G)
    for k, (r, f, p0, p1) in enumerate(cands):
        sa = insert_one(a, r, f, (p0, p1), genome_of(k), 0.1, r, k, eps, tie_mode)
        sb = insert_entry(*b.arrays(), r, float(f), p0, p1, genome_of(k), 0.1, r, k, eps, tie_mode)
        assert sa == sb
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@given(candidates, candidate, eps_values, tie_modes)
@PROPERTY
def test_insert_never_lowers_a_cell_by_more_than_eps_nor_shrinks_coverage(cands, new, eps, tie_mode):
    maps = filled(cands, eps=eps, tie_mode=tie_mode)
    before = maps.copy()
    r, f, p0, p1 = new
    insert_entry(*maps.arrays(), r, float(f), p0, p1, genome_of(99), 0.1, r, 99, eps, tie_mode)
    occupied = before.fitness != EMPTY
    assert np.all(maps.fitness[occupied] >= before.fitness[occupied] - eps)
    assert np.all(coverage(maps.fitness) >= coverage(before.fitness))
    assert coverage(maps.fitness).sum() - coverage(before.fitness).sum() in (0, 1)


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
    merge_row(*maps.arrays(), 0, *maps.arrays(), 1, 0.0, tie_break, tie_mode)
    once = maps.copy()
    assert merge_row(*maps.arrays(), 0, *maps.arrays(), 1, 0.0, tie_break, tie_mode) == 0
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(maps, name), getattr(once, name), err_msg=name)


@given(candidates, tie_modes, st.booleans())
@PROPERTY
def test_merge_never_lowers_fitness_and_takes_the_cellwise_max(cands, tie_mode, tie_break):
    maps = filled(cands, tie_mode=tie_mode)
    before = maps.copy()
    changed = merge_row(*maps.arrays(), 0, *maps.arrays(), 1, 0.0, tie_break, tie_mode)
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
    merge_row(*maps.arrays(), 0, *maps.arrays(), 1, eps, True, tie_mode)
    occupied = before.fitness[0] != EMPTY
    assert np.all(maps.fitness[0][occupied] >= before.fitness[0][occupied] - eps)
    assert coverage(maps.fitness[0]) == coverage(np.maximum(before.fitness[0], before.fitness[1]))


@given(st.lists(st.one_of(st.tuples(st.just("insert"), candidate), st.tuples(st.just("merge"), candidate)),
                max_size=30))
@PROPERTY
def test_coverage_never_shrinks_under_inserts_and_merges(ops):
    maps = LocalMaps.empty(3, G)
    last = coverage(maps.fitness)
    for k, (op, (r, f, p0, p1)) in enumerate(ops):
        if op == "insert":
            insert_entry(*maps.arrays(), r, float(f), p0, p1, genome_of(k), 0.1, r, k, 1.0, TIE_MISSCALED)
        else:
            merge_row(*maps.arrays(), r, *maps.arrays(), f % 3)
        now = coverage(maps.fitness)
        assert np.all(now >= last)
        last = now


@given(candidates)
@PROPERTY
def test_swarm_map_is_the_cellwise_max_of_all_maps(cands):
    maps = filled(cands)
    sm = swarm_map(maps)
    np.testing.assert_array_equal(sm.fitness[0], maps.fitness.max(axis=0))
    assert coverage(sm.fitness[0]) == np.count_nonzero((maps.fitness != EMPTY).any(axis=0))
    best = maps.fitness.max(axis=0)
    assert math.isclose(qd_score(sm.fitness[0]), float(best[best != EMPTY].sum()))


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
    """10,000 inserts into 4 LocalMaps (insert_all, as the boundary does), then the swarm-map, against §11-§12."""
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
        stored = insert_all(maps, fit.astype(float), pos, np.tile(genome_of(step), (n_robots, 1)),
                            np.full(n_robots, 0.1), np.arange(n_robots), np.full(n_robots, step), eps)
        for r, desc in enumerate(descs):
            p = spec_position(*desc)
            c = spec_cell(p)
            tie = c in spec[r] and abs(float(fit[r]) - spec[r][c][0]) <= eps
            expected = spec_insert(spec[r], int(fit[r]), p, eps)
            assert stored[r] == expected, (step, r, desc)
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
        stored = insert_entry(*maps.arrays(), r, float(f), p0, p1, genome_of(k), 0.1, r, k, eps, TIE_MISSCALED)
        assert stored == spec_insert(spec[r], f, spec_position(*desc), eps)
    for r in range(3):
        assert as_spec_map(maps, r) == spec[r]
    assert as_spec_map(swarm_map(maps), 0) == spec_swarm_map(spec)

