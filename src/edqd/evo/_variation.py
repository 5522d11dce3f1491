"""Variation: self-adaptive sigma, Gaussian mutation with reflection, initial weights (authors-code §14).

Every reproduction first updates sigma, then mutates every gene with the updated sigma
(:func:`vary`). All functions are Numba kernels that take their ``numpy.random.Generator`` as an
argument and write into a caller's ``out`` array; the draws are the same as the
same calls on the Generator from Python, so one seed gives one stream.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from edqd._rng import draw_below

__all__ = [
    "BOUNDS_CLIP",
    "BOUNDS_REFLECT",
    "INIT_DISCRETE_800",
    "INIT_UNIFORM",
    "INIT_WEIGHTS_MODES",
    "MUTATION_BOUNDS_MODES",
    "bounds_mode_code",
    "init_mode_code",
    "init_weights",
    "mutate",
    "reflect",
    "update_sigma",
    "vary",
]

BOUNDS_REFLECT = 0
"""Mutated genes are reflected back into [-1, 1], modulo a period of 4 (authors, quirk Q34)."""
BOUNDS_CLIP = 1
"""Mutated genes are clipped to [-1, 1] (alternative to Q34)."""
MUTATION_BOUNDS_MODES: dict[str, int] = {"reflect": BOUNDS_REFLECT, "clip": BOUNDS_CLIP}
"""Config name of the ``mutation_bounds`` switch (Q34) -> kernel code."""

INIT_DISCRETE_800 = 0
"""Initial weights (k mod 800) / 400 - 1: discrete uniform on {-1, -0.9975, ..., 0.9975} (Q33)."""
INIT_UNIFORM = 1
"""Initial weights U[-1, 1) (alternative to Q33)."""
INIT_WEIGHTS_MODES: dict[str, int] = {"discrete_800": INIT_DISCRETE_800, "uniform": INIT_UNIFORM}
"""Config name of the ``init_weights`` switch (Q33) -> kernel code."""

_BELOW_ONE_F32 = 1.0 - 2.0**-24  # largest float32 below 1; also < 1 in float64


def bounds_mode_code(name: str) -> int:
    """Return the kernel code of a ``mutation_bounds`` config value (quirk Q34).

    Raises:
        ValueError: ``name`` is not a key of :data:`MUTATION_BOUNDS_MODES`.
    """
    if name not in MUTATION_BOUNDS_MODES:
        raise ValueError(f"mutation_bounds must be one of {sorted(MUTATION_BOUNDS_MODES)}, got {name!r}")
    return MUTATION_BOUNDS_MODES[name]


def init_mode_code(name: str) -> int:
    """Return the kernel code of an ``init_weights`` config value (quirk Q33).

    Raises:
        ValueError: ``name`` is not a key of :data:`INIT_WEIGHTS_MODES`.
    """
    if name not in INIT_WEIGHTS_MODES:
        raise ValueError(f"init_weights must be one of {sorted(INIT_WEIGHTS_MODES)}, got {name!r}")
    return INIT_WEIGHTS_MODES[name]


@njit(cache=True, _nrt=False)  # called by the boundary's kernels, which compile without it
def update_sigma(
    sigma: float,
    rng: np.random.Generator,
    prob: float = 0.01,
    step: float = 0.35,
    sigma_min: float = 0.001,
    sigma_max: float = 0.5,
) -> float:
    """The authors' sigma update: rarely x (1 + step) or x (1 - step), clamped (authors-code §14, Q24).

    The code draws dice = (integer mod 100) / 100 and changes sigma if dice <= gProbaMutation = 0,
    i.e. only on dice 0: probability 1/100. Here the change happens if ``rng.integers(0, 100)`` <
    round(100 x ``prob``), so ``prob`` = 0.01 is exactly "dice == 0" (resolution 1/100, as the
    integer dice). A second draw ``rng.integers(0, 100)`` < 50 (dice2 < 0.5) gives
    min(sigma x (1 + step), sigma_max), otherwise max(sigma x (1 - step), sigma_min). One integer
    draw if sigma stays, two if it changes.

    Returns:
        The new sigma (float64).
    """
    s = np.float64(sigma)
    threshold = math.floor(prob * 100.0 + 0.5)
    if draw_below(rng, 100) < threshold:  # rng.integers(0, 100), without reference counting
        if draw_below(rng, 100) < 50:
            s = min(s * (1.0 + step), sigma_max)
        else:
            s = max(s * (1.0 - step), sigma_min)
    return s


@njit(cache=True, _nrt=False)  # called by the boundary's kernels, which compile without it
def reflect(v: float) -> float:
    """Reflect a value back into [-1, 1] at the walls +-1, modulo a period of 4 (authors-code §14, Q34).

    As the code: below -1, overflow o = -(v + 1) reduced by 4 x trunc(o / 4); o < 2 gives -1 + o,
    otherwise 3 - o. Above +1 the mirror image: o = v - 1, reduced; o < 2 gives 1 - o, otherwise
    -3 + o. A triangle wave: -1.5 -> -0.5, 1.5 -> 0.5, 3.5 -> -0.5, -3.5 -> 0.5, 5.5 -> 0.5.
    """
    if v < -1.0:
        o = -(v + 1.0)
        o -= 4.0 * math.trunc(o / 4.0)
        return -1.0 + o if o < 2.0 else 3.0 - o
    if v > 1.0:
        o = v - 1.0
        o -= 4.0 * math.trunc(o / 4.0)
        return 1.0 - o if o < 2.0 else -3.0 + o
    return v


@njit(cache=True, _nrt=False)  # called by the boundary's kernels, which compile without it
def mutate(
    genome_in: np.ndarray, sigma: float, rng: np.random.Generator, out: np.ndarray, bounds_mode: int = 0
) -> None:
    """Gaussian mutation of every gene: v = gene + sigma x N(0, 1), then bounded (authors-code §14, Q34).

    One ``rng.standard_normal()`` per gene, in gene order. ``bounds_mode`` ``BOUNDS_REFLECT``
    (authors) applies :func:`reflect`, ``BOUNDS_CLIP`` clips to [-1, 1]. ``out`` may be
    ``genome_in`` (in place).

    Args:
        genome_in: (G,) parent genome.
        sigma: mutation step, already updated by :func:`update_sigma`.
        rng: advanced by G normal draws.
        out: (G,) child genome, written.
        bounds_mode: ``BOUNDS_REFLECT`` or ``BOUNDS_CLIP``.
    """
    for k in range(genome_in.shape[0]):
        v = np.float64(genome_in[k]) + sigma * rng.standard_normal()
        if bounds_mode == BOUNDS_CLIP:
            v = min(max(v, -1.0), 1.0)
        else:
            v = reflect(v)
        out[k] = v


@njit(cache=True, _nrt=False)  # called by the boundary's kernels, which compile without it
def vary(
    genome_in: np.ndarray,
    sigma: float,
    rng: np.random.Generator,
    out: np.ndarray,
    prob: float = 0.01,
    step: float = 0.35,
    sigma_min: float = 0.001,
    sigma_max: float = 0.5,
    bounds_mode: int = 0,
) -> float:
    """One reproduction: :func:`update_sigma`, then :func:`mutate` with the new sigma (authors-code §14).

    The mutation-rate check (1.0 > U) of the code always passes, so it draws nothing here.

    Returns:
        The child's sigma; the child genome is written to ``out``.
    """
    s = update_sigma(sigma, rng, prob, step, sigma_min, sigma_max)
    mutate(genome_in, s, rng, out, bounds_mode)
    return s


@njit(cache=True, _nrt=False)  # called by the boundary's kernels, which compile without it
def init_weights(rng: np.random.Generator, n_weights: int, out: np.ndarray, mode: int = 0) -> None:
    """Random initial genome, also the fresh genome of a robot going inactive (authors-code §14, §15, Q33).

    ``INIT_DISCRETE_800`` (authors): ``rng.integers(0, 800)`` / 400 - 1, 800 values of step 1/400
    in [-1, 1). ``INIT_UNIFORM``: 2 ``rng.random()`` - 1, in [-1, 1); a value that would round to 1
    in a float32 ``out`` is stored as the largest float32 below 1.

    Args:
        rng: advanced by ``n_weights`` draws.
        n_weights: number of weights, written to ``out[:n_weights]``.
        out: (>= n_weights,) array, written.
        mode: ``INIT_DISCRETE_800`` or ``INIT_UNIFORM``.
    """
    for k in range(n_weights):
        if mode == INIT_UNIFORM:
            v = 2.0 * rng.random() - 1.0
            out[k] = v
            if out[k] >= 1.0:
                out[k] = _BELOW_ONE_F32
        else:
            out[k] = draw_below(rng, 800) / 400.0 - 1.0  # rng.integers(0, 800)
