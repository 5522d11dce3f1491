"""What a map scores: filled cells, coverage, QD-score, n_occ, and the one metrics function over a map.

A map here is a fitness array of shape ``(..., B, B)`` (one map or a stack, e.g. a run's LocalMaps)
where an empty cell holds ``EMPTY`` (-1.0) and a filled one its elite's fitness (a token count, >= 0).
The run's history (history.csv) and the analysis (runs.csv) both take a map's numbers from
:func:`map_metrics`, so the two cannot disagree. The validators are the one input check of every map
function, the analysis' included.

``coverage`` is the *fraction* of the map's cells that are filled (Mouret & Clune 2015, as the paper's
"fill the entire archive" and QDax's ``coverage`` read it); the *count* is :func:`filled_cells`.
"""

from __future__ import annotations

import numpy as np

from edqd.maps._descriptor import N_BINS
from edqd.maps._store import EMPTY, flat_cells

__all__ = [
    "check_cells",
    "check_mask",
    "check_maps",
    "check_n_bins",
    "coverage",
    "filled_cells",
    "map_metrics",
    "n_occ",
    "qd_score",
]


# --------------------------------------------------------------------------------------------------------
# validation (errors name the argument, the expected shape and what was given)
# --------------------------------------------------------------------------------------------------------


def check_n_bins(n_bins: int) -> int:
    """``n_bins`` as an int; ValueError unless it is a positive integer."""
    if isinstance(n_bins, bool) or not isinstance(n_bins, int | np.integer) or n_bins < 1:
        raise ValueError(f"n_bins must be a positive integer, got {n_bins!r}")
    return int(n_bins)


def check_maps(name: str, value: object, n_bins: int | None = None, *, single: bool = False) -> np.ndarray:
    """``value`` as an array of maps ``(..., n_bins, n_bins)`` (one ``(n_bins, n_bins)`` map if ``single``).

    ``n_bins`` None takes it from the array (its last two axes must be equal).

    Raises:
        ValueError: a wrong shape, a cell neither EMPTY nor >= 0, or an infinite cell.
        TypeError: the values are not real numbers.
    """
    arr = np.asarray(value)
    b = "B" if n_bins is None else str(n_bins)
    expected = f"({b}, {b})" if single else f"(..., {b}, {b})"
    square = arr.ndim >= 2 and arr.shape[-1] == arr.shape[-2] and (n_bins is None or arr.shape[-1] == n_bins)
    if not square or (single and arr.ndim != 2):
        raise ValueError(f"{name} must have shape {expected}, got {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)):
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    bad = ~((arr == EMPTY) | (arr >= 0))  # NaN fails both comparisons
    if np.any(bad):
        first = tuple(int(k) for k in np.argwhere(bad)[0])
        raise ValueError(
            f"{name} cells must be EMPTY ({EMPTY}) or a fitness >= 0, got {arr[first]!r} at index {first} "
            f"({int(bad.sum())} bad cells)"
        )
    if np.any(np.isinf(arr)):
        raise ValueError(f"{name} must be finite, got {int(np.isinf(arr).sum())} infinite cells")
    return arr


def check_mask(name: str, value: object, n_robots: int) -> np.ndarray:
    """``value`` as an ``(n_robots,)`` boolean mask (ValueError for the shape, TypeError for the dtype)."""
    arr = np.asarray(value)
    if arr.shape != (n_robots,):
        raise ValueError(f"{name} must have shape (n_robots,) = ({n_robots},), got {arr.shape}")
    if arr.dtype != np.bool_:
        raise TypeError(f"{name} must be a boolean mask, got dtype {arr.dtype}")
    return arr


def check_cells(cells: object, active: object, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Check ``cells`` (n_robots, 2) integer and ``active`` (n_robots,) bool; return both (cells as int64).

    Raises:
        ValueError: a wrong shape, or an active robot's cell outside ``[0, n_bins)``.
        TypeError: ``cells`` is not integer or ``active`` not boolean.
    """
    c = np.asarray(cells)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"cells must have shape (n_robots, 2), got {c.shape}")
    if c.size and not np.issubdtype(c.dtype, np.integer):
        raise TypeError(f"cells must hold integer cell indices (i, j), got dtype {c.dtype}")
    c = c.astype(np.int64, copy=False)
    mask = check_mask("active", active, c.shape[0])
    used = c[mask]
    out = (used < 0) | (used >= n_bins)
    if np.any(out):
        robot = int(np.flatnonzero(mask)[np.argwhere(out)[0, 0]])
        raise ValueError(
            f"cells of active robots must lie in [0, {n_bins}), "
            f"got {tuple(c[robot].tolist())} for robot {robot}"
        )
    return c, mask


# --------------------------------------------------------------------------------------------------------
# scores
# --------------------------------------------------------------------------------------------------------


def filled_cells(map_fitness: np.ndarray, n_bins: int | None = None) -> int | np.ndarray:
    """Number of filled cells of one ``(B, B)`` map (an int), or per map of a ``(..., B, B)`` stack.

    Raises:
        ValueError, TypeError: as :func:`check_maps`.
    """
    return _filled_cells(check_maps("map_fitness", map_fitness, n_bins))


def coverage(map_fitness: np.ndarray, n_bins: int | None = None) -> float | np.ndarray:
    """Coverage: the fraction of the map's cells that are filled, in [0, 1] (Mouret & Clune 2015; paper §5.3).

    The paper notes that every EDQD swarm-map "fill[s] the entire archive" (coverage 1.0); the number of
    filled cells is :func:`filled_cells`. A float for one map, a float64 array for a stack.

    Raises:
        ValueError, TypeError: as :func:`check_maps`.
    """
    return _coverage(check_maps("map_fitness", map_fitness, n_bins))


def qd_score(map_fitness: np.ndarray, n_bins: int | None = None) -> float | np.ndarray:
    """QD-score: the sum of fitness over the map's filled cells (Pugh et al. 2016; logged in history.csv).

    Not a metric of the paper; the project logs it per generation. Fitness is a token count (>= 0), so no
    offset is needed; an empty map scores 0. A float for one map, a float64 array for a stack.

    Raises:
        ValueError, TypeError: as :func:`check_maps`.
    """
    return _qd_score(check_maps("map_fitness", map_fitness, n_bins))


def n_occ(cells: np.ndarray, active: np.ndarray, n_bins: int = N_BINS) -> int:
    """Number of distinct cells occupied by the active robots' last executed behaviours (paper §5.1).

    The paper's diversity measure (Fig. 3, Tables 2-3), in history.csv per generation and in runs.csv per
    run; it equals the number of filled cells of the expressed map and does not depend on fitness.

    Args:
        cells: ``(n_robots, 2)`` integer cell ``(i, j)`` per robot; only active rows are read.
        active: ``(n_robots,)`` bool, True for active robots.
        n_bins: bins per feature dimension.

    Returns:
        The count, in ``[0, min(n_active, n_bins**2)]``.

    Raises:
        ValueError: a shape is wrong or an active robot's cell is outside ``[0, n_bins)``.
        TypeError: ``cells`` is not integer or ``active`` is not boolean.
    """
    n_bins = check_n_bins(n_bins)
    c, mask = check_cells(cells, active, n_bins)
    used = c[mask]
    return int(np.unique(flat_cells(used, n_bins)).size)


def map_metrics(map_fitness: np.ndarray) -> dict[str, float | int]:
    """The numbers of one ``(B, B)`` map: ``filled_cells``, ``coverage`` (fraction) and ``qd_score``.

    The one metrics function over a map (QDax's ``default_qd_metrics``): the run's history row reads the
    swarm-map's from here, and the analysis the swarm-map's and the expressed map's.

    Raises:
        ValueError, TypeError: as :func:`check_maps` for one map.
    """
    m = check_maps("map_fitness", map_fitness, single=True)  # checked once: the history calls it every generation
    return {"filled_cells": _filled_cells(m), "coverage": _coverage(m), "qd_score": _qd_score(m)}


# the arithmetic of the three scores, on checked maps (the public functions check, then call these)
def _filled_cells(m: np.ndarray) -> int | np.ndarray:
    n = np.count_nonzero(m != EMPTY, axis=(-2, -1))
    return int(n) if m.ndim == 2 else n


def _coverage(m: np.ndarray) -> float | np.ndarray:
    return _filled_cells(m) / float(m.shape[-1] * m.shape[-1])


def _qd_score(m: np.ndarray) -> float | np.ndarray:
    s = np.where(m != EMPTY, m.astype(np.float64), 0.0).sum(axis=(-2, -1))
    return float(s) if m.ndim == 2 else s
