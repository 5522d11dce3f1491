"""The simulator's Numba kernels on their own (sim/_kernels.py), where a test needs a kernel rather than the Swarm:
draw_below, the stand-in for rng.integers inside the kernels."""

from __future__ import annotations

import numpy as np


def test_draw_below_is_rng_integers_draw_for_draw():
    """The kernels' stand-in for rng.integers(0, n) (which needs Numba's reference counting) gives the same
    numbers and leaves the stream where integers leaves it, for bounds small and large, 1 included."""
    from numba import njit

    from edqd.sim._kernels import draw_below

    @njit(_nrt=False)
    def draws(rng, n, out):
        for k in range(out.shape[0]):
            out[k] = draw_below(rng, n)

    for n in (1, 2, 3, 7, 1000, 65537, 2**31 + 11, 2**32 - 1):
        a = np.random.Generator(np.random.PCG64(n))
        b = np.random.Generator(np.random.PCG64(n))
        got = np.empty(500, np.int64)
        draws(a, n, got)
        np.testing.assert_array_equal(got, b.integers(0, n, size=500))
        assert a.random() == b.random()  # the same state after the draws
        if n > 1:
            assert len(np.unique(got)) > 1
