"""The behaviour colour key: one colour per MAP-Elites cell, so that a robot's colour names its cell.

Hue from the token-ratio bin (red for a robot that collected only red tokens, through magenta, blue
and cyan to green for only green ones), lightness from the distance bin (light: stayed near its start,
dark: went far). The animation colours its robots with it and draws it beside the arena.
"""

from __future__ import annotations

import colorsys
import functools

import numpy as np

from edqd.maps import N_BINS  # the default size of the key; a run's own is its evo.n_bins

# the colour key (HLS): hue of ratio 0 (only red tokens) and of ratio 1 (only green), going the long way
# round through magenta, blue (ratio 0.5, and no token yet) and cyan, so mixed collectors differ from both
_HUE_RED, _HUE_GREEN = 360.0, 120.0
_LIGHT_NEAR, _LIGHT_FAR = 0.80, 0.22  # lightness of distance bin 0 (stayed near its start) and of the last
_SATURATION = 0.78
RATIO_LIGHTNESS = 0.50  # lightness when robots are coloured by token ratio only


def hls_to_rgb(hue: np.ndarray, lightness: np.ndarray) -> np.ndarray:
    """(..., 3) sRGB in [0, 1] of hues in degrees and lightnesses in [0, 1] at the key's saturation."""
    hue, lightness = np.broadcast_arrays(np.asarray(hue, float), np.asarray(lightness, float))
    rgb = [colorsys.hls_to_rgb((h / 360.0) % 1.0, li, _SATURATION)
           for h, li in zip(hue.flat, lightness.flat, strict=True)]
    return np.array(rgb, dtype=float).reshape(*hue.shape, 3)


def ratio_hue(ratio: np.ndarray) -> np.ndarray:
    """The key's hue (degrees) of token ratios in [0, 1]."""
    return _HUE_RED + (_HUE_GREEN - _HUE_RED) * np.asarray(ratio, float)


def cell_colours(n_bins: int = N_BINS) -> np.ndarray:
    """The colour key: ``key[i, j]`` is the RGB (in [0, 1]) of ratio bin ``i`` and distance bin ``j``.

    Every cell has its own colour (hue from the ratio bin, lightness from the distance bin), so a
    robot's colour names its cell; the same key is drawn beside the arena.
    """
    return _key(n_bins).copy()


def _key(n_bins: int) -> np.ndarray:
    """The key, computed once per size (read only)."""
    if isinstance(n_bins, bool) or not isinstance(n_bins, int) or n_bins < 2:
        raise ValueError(f"n_bins: got {n_bins!r}, allowed: an integer >= 2")
    return _key_of(n_bins)


@functools.cache
def _key_of(n_bins: int) -> np.ndarray:
    t = np.arange(n_bins) / (n_bins - 1)
    key = hls_to_rgb(ratio_hue(t)[:, None], (_LIGHT_NEAR + (_LIGHT_FAR - _LIGHT_NEAR) * t)[None, :])
    key.setflags(write=False)
    return key


def colour_of_cells(cells: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """(N, 3) RGB of cells given as (N, 2) integer (ratio bin, distance bin) rows; see :func:`cell_colours`."""
    key = _key(n_bins)
    cells = np.asarray(cells)
    if cells.ndim != 2 or cells.shape[1] != 2 or not np.issubdtype(cells.dtype, np.integer):
        raise ValueError(f"cells must be an (N, 2) integer array, got shape {cells.shape} of {cells.dtype}")
    if len(cells) and (cells.min() < 0 or cells.max() >= n_bins):
        raise ValueError(f"cells must lie in [0, {n_bins - 1}], got {cells.min()}..{cells.max()}")
    return key[cells[:, 0], cells[:, 1]]


def colour_of_ratio(tokens: np.ndarray, ratio_when_no_tokens: float = 0.5) -> np.ndarray:
    """(N, 3) RGB of each robot's token ratio n0 / (n0 + n1) alone (no tokens: ``ratio_when_no_tokens``)."""
    tokens = np.asarray(tokens)
    total = tokens.sum(axis=1)
    ratio = np.where(total > 0, tokens[:, 0] / np.maximum(total, 1), ratio_when_no_tokens)
    return hls_to_rgb(ratio_hue(ratio), RATIO_LIGHTNESS)


__all__ = ["RATIO_LIGHTNESS", "cell_colours", "colour_of_cells", "colour_of_ratio", "hls_to_rgb", "ratio_hue"]
