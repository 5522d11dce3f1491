"""Tests of variation: sigma update (authors-code §14, Q24), reflection (Q34), mutation, initial weights (Q33)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from edqd.evo import (
    BOUNDS_CLIP,
    BOUNDS_REFLECT,
    INIT_DISCRETE_800,
    INIT_UNIFORM,
    bounds_mode_code,
    init_mode_code,
    init_weights,
    mutate,
    reflect,
    update_sigma,
    vary,
)

PROPERTY = settings(max_examples=100, deadline=None)


def authors_sigma(sigma: float, rng: np.random.Generator) -> float:
    """The authors' dice written out: change only on dice 0 of 100, then up or down on dice2 < 50."""
    if rng.integers(0, 100) / 100 <= 0.0:
        if rng.integers(0, 100) / 100 < 0.5:
            return min(sigma * 1.35, 0.5)
        return max(sigma * 0.65, 0.001)
    return sigma


# --------------------------------------------------------------------------------------------------
# reflect (authors-code §14, Q34)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("v", "expected"),
    [
        (0.3, 0.3), (1.0, 1.0), (-1.0, -1.0),  # inside: unchanged
        (-1.5, -0.5), (1.5, 0.5),               # overflow 0.5 < 2: -1 + 0.5, 1 - 0.5
        (-2.0, 0.0), (2.0, 0.0),                # overflow 1
        (-3.0, 1.0), (3.0, -1.0),               # overflow 2: 3 - 2, -3 + 2
        (-3.5, 0.5), (3.5, -0.5),               # overflow 2.5: 3 - 2.5, -3 + 2.5
        (-5.0, -1.0), (5.0, 1.0),               # overflow 4 -> 0 after the modulo
        (-5.5, -0.5), (5.5, 0.5),               # overflow 4.5 -> 0.5
        (7.0, -1.0), (-9.25, -0.75),            # overflow 6 -> 2: -3 + 2; 8.25 -> 0.25: -1 + 0.25
    ],
)
def test_reflect_examples(v, expected):
    assert reflect(v) == expected


@given(st.floats(-1e6, 1e6, allow_nan=False))
@PROPERTY
def test_reflect_stays_in_range_is_odd_and_has_period_4(v):
    r = reflect(v)
    assert -1.0 <= r <= 1.0
    assert reflect(-v) == -r
    if abs(v) < 1e3:
        assert reflect(v + 4.0) == pytest.approx(r, abs=1e-9)
    if -1.0 <= v <= 1.0:
        assert r == v


# --------------------------------------------------------------------------------------------------
# sigma update (authors-code §14, Q24)
# --------------------------------------------------------------------------------------------------


def test_update_sigma_matches_authors_dice_draw_for_draw():
    rng, ref = np.random.default_rng(3), np.random.default_rng(3)
    s = r = 0.1
    for _ in range(3000):
        s, r = update_sigma(s, rng), authors_sigma(r, ref)
        assert s == r
    assert rng.bit_generator.state == ref.bit_generator.state


def test_update_sigma_changes_one_in_a_hundred_half_up_half_down():
    rng = np.random.default_rng(2018)
    new = np.array([update_sigma(0.1, rng) for _ in range(10_000)])
    up, down = np.count_nonzero(new > 0.1), np.count_nonzero(new < 0.1)
    assert abs(up + down - 100) < 40  # binomial(10000, 0.01): sd 10
    assert abs(up - down) < 40  # given ~100 changes, sd of up - down is 10
    np.testing.assert_allclose(np.unique(new), [0.065, 0.1, 0.135])


def test_update_sigma_probability_parameter():
    rng = np.random.default_rng(5)
    assert all(update_sigma(0.1, rng, prob=0.0) == 0.1 for _ in range(2000))
    assert all(update_sigma(0.1, rng, prob=1.0) != 0.1 for _ in range(200))
    changed = np.mean([update_sigma(0.1, rng, prob=0.25) != 0.1 for _ in range(2000)])
    assert changed == pytest.approx(0.25, abs=0.04)  # sd 0.0097


def test_update_sigma_clamps():
    rng = np.random.default_rng(0)
    high = sorted({update_sigma(0.45, rng, prob=1.0) for _ in range(200)})  # x1.35 -> 0.6075 -> 0.5
    assert high == [pytest.approx(0.45 * 0.65), 0.5]
    low = sorted({update_sigma(0.0012, rng, prob=1.0) for _ in range(200)})  # x0.65 -> 0.00078 -> 0.001
    assert low == [0.001, pytest.approx(0.0012 * 1.35)]


def test_update_sigma_draws_one_integer_when_unchanged():
    rng, ref = np.random.default_rng(11), np.random.default_rng(11)
    update_sigma(0.1, rng, prob=0.0)
    ref.integers(0, 100)
    assert rng.bit_generator.state == ref.bit_generator.state


# --------------------------------------------------------------------------------------------------
# mutation (authors-code §14, Q34)
# --------------------------------------------------------------------------------------------------


def test_mutate_adds_sigma_times_normal_then_reflects():
    genome = np.array([0.0, 0.9, -0.9, 0.5], dtype=np.float32)
    out = np.empty_like(genome)
    mutate(genome, 0.3, np.random.default_rng(8), out, BOUNDS_REFLECT)
    ref = np.random.default_rng(8)
    expected = [reflect(float(g) + 0.3 * ref.standard_normal()) for g in genome]
    np.testing.assert_array_equal(out, np.array(expected, dtype=np.float32))


def test_mutate_clip_mode_clips():
    genome = np.array([0.95, -0.95, 0.0], dtype=np.float32)
    out = np.empty_like(genome)
    mutate(genome, 5.0, np.random.default_rng(8), out, BOUNDS_CLIP)
    ref = np.random.default_rng(8)
    noise = np.array([ref.standard_normal() for _ in genome])
    expected = np.clip(genome.astype(np.float64) + 5.0 * noise, -1, 1)
    np.testing.assert_array_equal(out, expected.astype(np.float32))


def test_mutate_in_place_and_bounds():
    rng = np.random.default_rng(1)
    genome = np.zeros(126, dtype=np.float32)
    for _ in range(20):
        mutate(genome, 0.5, rng, genome, BOUNDS_REFLECT)
    assert np.all(np.abs(genome) <= 1.0)
    assert np.count_nonzero(genome) == 126


def test_vary_updates_sigma_then_mutates_with_it():
    genome = np.linspace(-1, 1, 126).astype(np.float32)
    out = np.empty_like(genome)
    s = vary(genome, 0.1, np.random.default_rng(4), out, prob=1.0)
    ref = np.random.default_rng(4)
    ref_sigma = update_sigma(0.1, ref, prob=1.0)
    ref_out = np.empty_like(genome)
    mutate(genome, ref_sigma, ref, ref_out, BOUNDS_REFLECT)
    assert s == ref_sigma != 0.1
    np.testing.assert_array_equal(out, ref_out)


def test_mode_codes():
    assert (bounds_mode_code("reflect"), bounds_mode_code("clip")) == (BOUNDS_REFLECT, BOUNDS_CLIP)
    assert (init_mode_code("discrete_800"), init_mode_code("uniform")) == (INIT_DISCRETE_800, INIT_UNIFORM)
    with pytest.raises(ValueError, match="mutation_bounds must be one of"):
        bounds_mode_code("wrap")
    with pytest.raises(ValueError, match="init_weights must be one of"):
        init_mode_code("gaussian")


# --------------------------------------------------------------------------------------------------
# initial weights (authors-code §14, Q33)
# --------------------------------------------------------------------------------------------------


def test_init_weights_discrete_grid():
    out = np.empty(100_000, dtype=np.float64)
    init_weights(np.random.default_rng(6), out.size, out, INIT_DISCRETE_800)
    grid = np.arange(800) / 400 - 1  # {-1, -0.9975, ..., 0.9975}
    np.testing.assert_array_equal(np.unique(out), grid)
    assert (grid[0], grid[1], grid[-1]) == (-1.0, -0.9975, 0.9975)


def test_init_weights_discrete_matches_integer_draws():
    out = np.empty(126, dtype=np.float32)
    init_weights(np.random.default_rng(9), 126, out, INIT_DISCRETE_800)
    ref = np.random.default_rng(9)
    expected = np.array([ref.integers(0, 800) for _ in range(126)]) / 400 - 1
    np.testing.assert_array_equal(out, expected.astype(np.float32))


def test_init_weights_writes_only_n_weights():
    out = np.full(10, 7.0, dtype=np.float32)
    init_weights(np.random.default_rng(0), 4, out, INIT_DISCRETE_800)
    np.testing.assert_array_equal(out[4:], np.full(6, 7.0, dtype=np.float32))


def test_init_weights_uniform():
    out = np.empty(50_000, dtype=np.float32)
    init_weights(np.random.default_rng(6), out.size, out, INIT_UNIFORM)
    assert out.min() >= -1.0
    assert out.max() < 1.0
    assert out.mean() == pytest.approx(0.0, abs=0.02)
    assert np.unique(out).size > 40_000  # continuous, not the 800-value grid


@pytest.mark.parametrize("mode", [INIT_DISCRETE_800, INIT_UNIFORM])
def test_same_seed_same_draws(mode):
    a, b = np.empty(126, dtype=np.float32), np.empty(126, dtype=np.float32)
    init_weights(np.random.default_rng(123), 126, a, mode)
    init_weights(np.random.default_rng(123), 126, b, mode)
    np.testing.assert_array_equal(a, b)
    ra, rb = np.random.default_rng(5), np.random.default_rng(5)
    sa, sb = vary(a, 0.1, ra, a, prob=0.5), vary(b, 0.1, rb, b, prob=0.5)
    assert sa == sb
    np.testing.assert_array_equal(a, b)
    c = np.empty_like(a)
    init_weights(np.random.default_rng(124), 126, c, mode)
    assert not np.array_equal(a, c)
