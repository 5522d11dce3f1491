"""Tests of the map storage: LocalMaps, its fields, views, copies and its checkpoint form."""


import numpy as np
import pytest

from edqd.maps import (
    EMPTY,
    FIELDS,
    TIE_CELL_CENTRE,
    EliteRule,
    LocalMaps,
    cells_of_flat,
    flat_cells,
    insert_single,
)

from ._spec import (  # the factories and the plain-Python emulation of the authors' arithmetic
    G,
    genome_of,
    maps_with_one_elite,
)

# --------------------------------------------------------------------------------------------------
# flat cell indices
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("n_bins", [15, 7])
def test_a_flat_cell_is_its_index_in_the_map_stored_row_major_and_back(n_bins):
    i, j = np.meshgrid(np.arange(n_bins), np.arange(n_bins), indexing="ij")
    cells = np.stack([i.reshape(-1), j.reshape(-1)], axis=1).astype(np.int16)
    flat = flat_cells(cells, n_bins)
    grid = np.arange(n_bins * n_bins).reshape(n_bins, n_bins)
    np.testing.assert_array_equal(flat, grid[cells[:, 0], cells[:, 1]])
    assert flat.dtype == np.int16  # the cells' own dtype, as the expression it replaces gave
    ri, di = cells_of_flat(flat, n_bins)
    np.testing.assert_array_equal(np.stack([ri, di], axis=1), cells)
    assert cells_of_flat(2 * n_bins + 3, n_bins) == (2, 3)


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
    with pytest.raises(TypeError, match=r"LocalMaps\.robot must be a int32"):
        LocalMaps(*maps.arrays()[:4], maps.robot.astype(np.int64), maps.birth)
    with pytest.raises(TypeError, match=r"LocalMaps\.position must be a float64"):  # double, authors-code §10.3
        LocalMaps(maps.fitness, maps.position.astype(np.float32), *maps.arrays()[2:])
    with pytest.raises(ValueError, match=r"LocalMaps.sigma must have shape \(2, 15, 15\)"):
        LocalMaps(*maps.arrays()[:3], maps.sigma[:1], maps.robot, maps.birth)
    with pytest.raises(ValueError, match="n_robots must be >= 1"):
        LocalMaps.empty(0, G)


def test_row_is_a_writable_view():
    maps = LocalMaps.empty(3, G)
    one = maps.row(2)
    assert one.n_robots == 1
    insert_single(one, 0, 3.0, (0.5, 0.5), genome_of(2.0), 0.1, 2, 0)
    assert maps.fitness[2, 0, 0] == 3.0
    with pytest.raises(IndexError, match=r"r must be in \[0, 3\)"):
        maps.row(3)


def test_copy_is_independent():
    maps, cell = maps_with_one_elite()
    other = maps.copy()
    other.fitness[cell] = 9.0
    assert maps.fitness[cell] == 5.0


def test_maps_carry_their_rule_through_copies_views_and_rebuilds():
    rule = EliteRule(insert_eps=0.0, merge_eps=0.5, merge_tie_break=False, tie_mode=TIE_CELL_CENTRE)
    maps = LocalMaps.empty(2, G, rule=rule)
    assert maps.rule is rule
    assert maps.copy().rule is rule
    assert maps.row(1).rule is rule
    assert LocalMaps.from_dict(maps.as_dict(), rule).rule is rule
    assert LocalMaps.empty(1, G).rule == EliteRule()  # the authors' rule by default
    with pytest.raises(TypeError, match=r"LocalMaps\.rule must be an EliteRule"):
        LocalMaps(*maps.arrays(), rule="authors")


def test_compact_round_trips_exactly_and_stores_shared_entries_once():
    maps = LocalMaps.empty(3, G)
    for r in range(3):  # the same entry in every map, as copies spread it
        insert_single(maps, r, 4.0, (7.25, 1.5), genome_of(1.0), 0.1, 0, 800)
    insert_single(maps, 2, 2.0, (0.5, 14.5), genome_of(2.0), 0.2, 2, 1600)
    c = maps.compact()
    assert len(c["index"]) == 4
    assert len(c["entries"]) == 2
    back = LocalMaps.empty(3, G)
    back.load_compact(c)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(back, name), getattr(maps, name), err_msg=name)
    with pytest.raises(ValueError, match="stored positions in float32"):
        LocalMaps.empty(3, G).load_compact({**c, "entries": np.delete(c["entries"], [1, 3], axis=1)})


def test_compact_and_load_compact_need_no_copy_of_the_genomes_beside_their_output():
    """A checkpoint of EDQD-M2's LocalMaps, whose entries are all distinct, set a run's peak RSS (255 MiB).

    Its rows were gathered through a temporary as large as the genome block, and loaded back through one as
    large as every filled cell's row; both are now written in place. tracemalloc sees NumPy's allocations.
    """
    import tracemalloc

    rng = np.random.default_rng(5)
    n_robots, n_weights = 40, 126
    maps = LocalMaps.empty(n_robots, n_weights)
    maps.fitness[...] = rng.integers(0, 50, maps.fitness.shape)
    maps.position[...] = rng.uniform(0, 15, maps.position.shape)
    maps.genome[...] = rng.normal(size=maps.genome.shape)
    maps.sigma[...], maps.robot[...], maps.birth[...] = 0.5, 3, 800
    maps.compact()  # compile the kernels outside the traced part
    tracemalloc.start()
    try:
        c = maps.compact()
        _, peak = tracemalloc.get_traced_memory()
        out = sum(a.nbytes for a in c.values())
        n_cells = maps.fitness.size
        assert len(c["entries"]) == n_cells  # all distinct: the output is as large as the maps' filled part
        assert peak <= out + 96 * n_cells, (peak, out)  # the output and index arrays (a genome is 504 bytes)
        back = LocalMaps.empty(n_robots, n_weights)
        tracemalloc.reset_peak()
        base, _ = tracemalloc.get_traced_memory()
        back.load_compact(c)
        _, peak = tracemalloc.get_traced_memory()
        assert peak - base <= 32 * n_cells, (peak - base, c["entries"].nbytes)  # index arrays only
    finally:
        tracemalloc.stop()
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(back, name), getattr(maps, name), err_msg=name)
