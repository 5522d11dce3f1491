"""edqd._rng: a run's named random streams. Each purpose has its own stream, the same for the same seed and
independent of the others, so that drawing more for one purpose never reshuffles another; and the one seed rule
of the package (check_seed); and draw_below, rng.integers inside the Numba kernels."""

from __future__ import annotations

import numpy as np
import pytest

from edqd._rng import PURPOSES, SEED_MAX, check_seed, stream


def test_the_same_seed_and_purpose_give_the_same_numbers():
    for purpose in PURPOSES:
        np.testing.assert_array_equal(stream(7, purpose).random(50), stream(7, purpose).random(50))


def test_each_purpose_and_each_seed_has_its_own_stream():
    draws = {p: tuple(stream(7, p).random(8)) for p in PURPOSES}
    assert len(set(draws.values())) == len(PURPOSES)
    assert tuple(stream(8, "mutation").random(8)) != draws["mutation"]


def test_drawing_more_for_one_purpose_never_reshuffles_another():
    mutation = stream(3, "mutation")
    tokens = stream(3, "tokens")
    tokens.random(10_000)  # say, many token respawns
    np.testing.assert_array_equal(mutation.random(20), stream(3, "mutation").random(20))


def test_the_stream_is_derived_from_the_seed_sequence_with_the_purposes_spawn_key():
    ss = np.random.SeedSequence(11, spawn_key=(PURPOSES["selection"],))
    np.testing.assert_array_equal(stream(11, "selection").integers(0, 2**32, 16),
                                  np.random.Generator(np.random.PCG64(ss)).integers(0, 2**32, 16))


def test_an_unknown_purpose_is_refused_listing_the_purposes():
    with pytest.raises(ValueError, match=r"purpose: got 'colour', allowed: \['controller_init', "):
        stream(0, "colour")


@pytest.mark.parametrize("seed", [-1, SEED_MAX + 1, 2.0, True, "3", None])
def test_a_seed_out_of_range_or_not_an_integer_is_refused(seed):
    with pytest.raises(ValueError, match=r"^run seed: got .*, allowed: an integer >= 0 and < 2\*\*63$"):
        check_seed(seed, "run seed")


def test_the_largest_seed_and_numpy_integers_are_accepted_as_int():
    assert check_seed(SEED_MAX) == 2**63 - 1
    got = check_seed(np.int64(5))
    assert got == 5
    assert type(got) is int


def test_draw_below_is_rng_integers_draw_for_draw():
    """The kernels' stand-in for rng.integers(0, n) (which needs Numba's reference counting; the simulator's and
    the boundary's kernels compile without it) gives the same numbers and leaves the stream where integers
    leaves it, for bounds small and large, 1 included."""
    from numba import njit

    from edqd._rng import draw_below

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
