"""Named random streams: a run is a pure function of (config, seed).

Each purpose gets its own stream, derived from ``SeedSequence(seed)`` with a fixed spawn key, so that
drawing more numbers for one purpose (say, token respawns) never reshuffles another (say, mutation).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.np.random.random_methods import buffered_bounded_lemire_uint32

PURPOSES: dict[str, int] = {
    "placement": 0,  # initial robots and tokens
    "tokens": 1,  # token respawn
    "order": 2,  # per-iteration update order of the robots
    "controller_init": 3,  # initial genomes and the random genomes of robots going inactive
    "mutation": 4,  # sigma dice and Gaussian mutation
    "selection": 5,  # choice of map, cell, or fitness-proportionate target
}


SEED_MAX = 2**63 - 1
"""The largest seed: run.npz and the analysis tables store a seed as int64 (SeedSequence would take more)."""


def check_seed(seed: object, name: str = "seed") -> int:
    """Return ``seed`` as an int, or raise ValueError naming ``name``, what was given and what is allowed.

    The one seed rule of the package: the CLI's ``--seed`` flags, the runs and the analysis settings use it.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed <= SEED_MAX:
        raise ValueError(f"{name}: got {seed!r}, allowed: an integer >= 0 and < 2**63")
    return int(seed)


def stream(seed: int, purpose: str) -> np.random.Generator:
    """The generator of one purpose of the run with this seed."""
    if purpose not in PURPOSES:
        raise ValueError(f"purpose: got {purpose!r}, allowed: {sorted(PURPOSES)}")
    ss = np.random.SeedSequence(check_seed(seed), spawn_key=(PURPOSES[purpose],))
    return np.random.Generator(np.random.PCG64(ss))


@njit(cache=True, inline="always", _nrt=False)
def draw_below(rng, n):
    """``rng.integers(0, n)`` for 1 <= n < 2**32 inside a Numba kernel: the same draw, without an allocation.

    Numba's ``integers`` draws through a one-element array, which needs the reference counting that the
    simulator's and the boundary's kernels compile without (and a kernel compiled within one without it
    cannot call it). This calls the routine it fills that array with (NumPy's bounded Lemire rejection on
    32-bit draws), so the stream and the numbers are the same (tests/test_rng.py).
    """
    if n == 1:
        return np.int64(0)  # rng == 0: no draw, as integers
    return np.int64(buffered_bounded_lemire_uint32(rng.bit_generator, n - 1))


EXPERIMENT_PURPOSES: dict[str, int] = {
    "library_order": 16,  # the order in which a library's genomes fill the evaluation batches (issue 34)
    "winner_tie": 17,  # which of the library genomes tied at the best fitness is the winner (issue 34)
}
"""Purposes of the changed-world experiments' own streams; spawn keys apart from a run's PURPOSES (0-5)."""


def experiment_stream(seed: int, purpose: str, *key: int) -> np.random.Generator:
    """The generator of one purpose of a changed-world experiment (the battery, the robustness experiment).

    As ``stream``: ``SeedSequence(seed)`` with a spawn key that names the purpose, then ``key`` (say, which
    evaluation), so that a draw for one purpose never moves another's numbers. Never an unseeded generator.
    """
    if purpose not in EXPERIMENT_PURPOSES:
        raise ValueError(f"purpose: got {purpose!r}, allowed: {sorted(EXPERIMENT_PURPOSES)}")
    if any(isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0 for k in key):
        raise ValueError(f"key: got {key!r}, allowed: integers >= 0")
    ss = np.random.SeedSequence(check_seed(seed), spawn_key=(EXPERIMENT_PURPOSES[purpose], *map(int, key)))
    return np.random.Generator(np.random.PCG64(ss))
