"""The behaviour colour key (edqd.viz.colours): one colour per cell, hue from the ratio, lightness from the distance."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.viz.colours import cell_colours, colour_of_cells, colour_of_ratio


def test_every_cell_has_its_own_colour_deterministically():
    key = cell_colours()
    assert key.shape == (15, 15, 3)
    assert key.min() >= 0
    assert key.max() <= 1
    flat = key.reshape(-1, 3)
    assert len(np.unique(flat, axis=0)) == 225
    assert len(np.unique(np.round(flat * 255).astype(int), axis=0)) == 225  # distinct in 8-bit colour too
    np.testing.assert_array_equal(cell_colours(), key)
    key[0, 0] = 0.0  # a copy: the key itself is unchanged
    assert cell_colours()[0, 0].max() > 0
    cells = np.array([[0, 0], [14, 14], [7, 0], [7, 0], [0, 14], [14, 0]])
    c = colour_of_cells(cells)
    np.testing.assert_array_equal(c, colour_of_cells(cells.copy()))
    np.testing.assert_array_equal(c[2], c[3])  # same cell, same colour
    assert len(np.unique(c, axis=0)) == 5
    np.testing.assert_array_equal(c, cell_colours()[cells[:, 0], cells[:, 1]])
    assert cell_colours(5).shape == (5, 5, 3)


def test_hue_follows_the_ratio_and_lightness_the_distance():
    key = cell_colours()
    red, green = key[0, 7], key[14, 7]
    assert red[0] > red[1]
    assert green[1] > green[0]
    light = key.mean(axis=2)  # grey level
    assert np.all(np.diff(light, axis=1) < 0)  # further is darker, for every ratio bin


def test_colour_of_ratio_uses_the_token_ratio_and_its_no_token_value():
    tokens = np.array([[0, 5], [5, 0], [2, 2], [0, 0], [3, 1]])
    c = colour_of_ratio(tokens)
    assert c.shape == (5, 3)
    np.testing.assert_allclose(c[2], c[3])  # no tokens: ratio 0.5, as half of each
    assert len(np.unique(np.round(c[[0, 1, 2, 4]], 6), axis=0)) == 4
    assert not np.allclose(colour_of_ratio(tokens, ratio_when_no_tokens=0.0)[3], c[3])


def test_bad_cells_are_refused():
    with pytest.raises(ValueError, match="lie in"):
        colour_of_cells(np.array([[0, 15]]))
    with pytest.raises(ValueError, match="lie in"):
        colour_of_cells(np.array([[-1, 0]]))
    with pytest.raises(ValueError, match="integer"):
        colour_of_cells(np.array([[0.5, 1.0]]))
    with pytest.raises(ValueError, match="n_bins"):
        cell_colours(1)
