"""The inline exp of the controllers' tanh gives libm's bits (so runs keep theirs), and tanh saturates where it says."""

import math

import numpy as np
from numba import njit

from edqd.sim import _controller, _exp


@njit(cache=True, error_model="numpy")
def _mismatches(ys):
    """How many ``ys`` (inside the clamp) get other bits from ``exp_clamped`` than from ``math.exp`` (libm)."""
    n = 0
    for y in ys:
        a = math.exp(y)
        b = _exp.exp_clamped(y)
        n += a != b and not (a != a and b != b)
    return n


@njit(cache=True, error_model="numpy")
def _tanh_all(xs, out):
    for k in range(xs.shape[0]):
        out[k] = _controller._tanh(xs[k])


@njit(cache=True, error_model="numpy")
def _tanh_libm(xs, out):
    """The same formula with libm's exp (``math.exp``; numpy's own vector exp need not give libm's bits)."""
    for k in range(xs.shape[0]):
        out[k] = 1.0 - 2.0 / (math.exp(2.0 * xs[k]) + 1.0)


def _ys(seed: int) -> np.ndarray:
    """Arguments of every size the controllers give: uniform, clustered near 0, and tiny down to subnormal."""
    rng = np.random.default_rng(seed)
    tiny = np.exp(rng.uniform(-745.0, 0.0, 500_000)) * rng.choice([-1.0, 1.0], 500_000)
    special = [0.0, -0.0, 5e-324, 2.0**-54, -(2.0**-54), 2.0**-55, 1e-300, 0.5, 1.0, -1.0, 19.0, 39.999999, -39.999999]
    return np.concatenate([rng.uniform(-_exp.CLAMP, _exp.CLAMP, 2_000_000), rng.normal(0.0, 2.0, 1_000_000), tiny,
                           special])


def test_exp_clamped_has_libms_bits_inside_the_clamp():
    ys = _ys(0)
    assert _mismatches(ys) == 0


def test_the_tables_are_two_to_the_j_over_128():
    j = np.arange(_exp.N_TABLE)
    exact = 2.0 ** (j / _exp.N_TABLE)  # within an ulp: the table is the correctly rounded one
    assert np.all(np.abs(_exp.EXP_HEAD - exact) <= np.spacing(exact))
    assert np.all(np.abs(_exp.EXP_TAIL) < 2.0**-52)
    assert _exp.EXP_HEAD[0] == 1.0
    assert _exp.EXP_TAIL[0] == 0.0
    assert np.array_equal(_exp.POW2[_exp.POW2_BIAS + np.array([-58, 0, 58])], [2.0**-58, 1.0, 2.0**58])


def test_tanh_is_libm_exps_formula_everywhere_and_exactly_one_beyond_the_clamp():
    rng = np.random.default_rng(2)
    xs = np.concatenate([rng.uniform(-30.0, 30.0, 200_000), rng.uniform(-400.0, 400.0, 20_000),
                         [0.0, -0.0, 19.99, 20.0, -20.0, 20.01, -20.01, 1e300, -1e300, math.inf, -math.inf]])
    got = np.empty_like(xs)
    _tanh_all(xs, got)
    want = np.empty_like(xs)
    _tanh_libm(xs, want)  # overflow to inf included
    assert np.array_equal(got, want)
    assert np.all(got[np.abs(xs) >= _exp.CLAMP / 2] == np.sign(xs[np.abs(xs) >= _exp.CLAMP / 2]))
    nan = np.array([math.nan])
    _tanh_all(nan, nan)
    assert math.isnan(nan[0])
