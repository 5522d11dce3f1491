"""Tests of the behaviour descriptor and its binning (authors-code §10, quirks Q19, Q20)."""


import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from edqd.maps import (
    cell_of,
    descriptor_position,
    descriptor_positions,
    token_ratio,
)

from ._spec import (  # the factories and the plain-Python emulation of the authors' arithmetic
    PROPERTY,
)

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
    with pytest.raises(ValueError, match=r"bin_scale must be n_bins - 0\.5"):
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
