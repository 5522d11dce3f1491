"""Fibonacci hashing for the open-addressing tables keyed by robot pairs.

The radio's contacts (``edqd.sim._radio``) and the merges each MemoryMap has made (``edqd.evo._boundary``):
tables of a power-of-two size that grow with the pairs seen, not with n^2.
"""

from __future__ import annotations

import numpy as np
from numba import njit

HASH_MUL = np.uint64(0x9E3779B97F4A7C15)  # the top bits of key * 2^64 / phi


@njit(cache=True, inline="always", _nrt=False)
def slot(key, shift):
    """The home slot of ``key`` in a table of 2^(64 - shift) slots."""
    return np.int64((np.uint64(key) * HASH_MUL) >> np.uint64(shift))


@njit(cache=True, _nrt=False)
def table_shift(cap):
    """64 - log2(cap) for a power-of-two capacity."""
    b = 0
    while (1 << b) < cap:
        b += 1
    return 64 - b
