"""Per-run metrics of the paper's Results section: n_occ, precision, swarm-map, optimum, coverage, QD-score.

Every function is pure and reads the stored arrays of a run (run.npz; README, "One run"): a map is a fitness
array of shape ``(..., n_bins, n_bins)`` where an empty cell holds ``EMPTY`` (-1.0) and a filled cell holds
its elite's fitness (a token count, >= 0). Interpretations of the paper are listed in docs/metrics.md.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from edqd.evo import EMPTY, N_BINS, n_occupied
from edqd.evo import coverage as filled_cells
from edqd.evo import qd_score as _qd_score

# --------------------------------------------------------------------------------------------------------
# validation helpers (public boundary; errors name the argument, the expected shape and what was given)
# --------------------------------------------------------------------------------------------------------


def _check_n_bins(n_bins: int) -> int:
    if isinstance(n_bins, bool) or not isinstance(n_bins, int | np.integer) or n_bins < 1:
        raise ValueError(f"n_bins must be a positive integer, got {n_bins!r}")
    return int(n_bins)


def _as_maps(name: str, value: object, n_bins: int, *, single: bool = False) -> np.ndarray:
    """Return ``value`` as a float array of maps ``(..., n_bins, n_bins)``, checking cell values."""
    arr = np.asarray(value)
    expected = f"({n_bins}, {n_bins})" if single else f"(..., {n_bins}, {n_bins})"
    if arr.ndim < 2 or arr.shape[-2:] != (n_bins, n_bins) or (single and arr.ndim != 2):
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


def _as_mask(name: str, value: object, n_robots: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.shape != (n_robots,):
        raise ValueError(f"{name} must have shape (n_robots,) = ({n_robots},), got {arr.shape}")
    if arr.dtype != np.bool_:
        raise TypeError(f"{name} must be a boolean mask, got dtype {arr.dtype}")
    return arr


def _as_cells(cells: object, active: object, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Check ``cells`` (n_robots, 2) integer and ``active`` (n_robots,) bool; return both."""
    c = np.asarray(cells)
    if c.ndim != 2 or c.shape[1] != 2:
        raise ValueError(f"cells must have shape (n_robots, 2), got {c.shape}")
    if c.size and not np.issubdtype(c.dtype, np.integer):
        raise TypeError(f"cells must hold integer cell indices (i, j), got dtype {c.dtype}")
    c = c.astype(np.int64, copy=False)
    mask = _as_mask("active", active, c.shape[0])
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
# maps
# --------------------------------------------------------------------------------------------------------


def expressed_map(
    cells: np.ndarray, fitness: np.ndarray, active: np.ndarray, n_bins: int = N_BINS
) -> np.ndarray:
    """Map of the behaviours the active robots express at the end of a run (paper §5.1, Figs. 4 and 6).

    Each active robot's last executed behaviour is placed in its cell with the paper's MAP-Elites update
    (Alg. 2: a strictly higher fitness replaces the occupant), so a cell holds the highest fitness of the
    robots in it. The authors' epsilon rule (authors-code §11, Q4) is a quirk of the simulator's LocalMap insert,
    not of the analysis. Inactive robots are left out (paper footnote: they hold no genome). The paper
    also uses this map as the "map-archive" of mEDEA-fps for precision (Figs. 7b and 9b).

    Args:
        cells: ``(n_robots, 2)`` integer cell ``(i, j)`` of each robot's last executed behaviour; only the
            rows of active robots are read.
        fitness: ``(n_robots,)`` fitness of that behaviour; active robots' values must be finite and >= 0.
        active: ``(n_robots,)`` bool, True for active robots.
        n_bins: bins per feature dimension.

    Returns:
        ``(n_bins, n_bins)`` float32 fitness map, ``EMPTY`` where no active robot is.

    Raises:
        ValueError: a shape is wrong, an active robot's cell is outside ``[0, n_bins)``, or an active robot's
            fitness is negative or not finite.
        TypeError: ``cells`` is not integer or ``active`` is not boolean.
    """
    n_bins = _check_n_bins(n_bins)
    c, mask = _as_cells(cells, active, n_bins)
    f = np.asarray(fitness)
    if f.shape != (c.shape[0],):
        raise ValueError(f"fitness must have shape (n_robots,) = ({c.shape[0]},), got {f.shape}")
    if not (np.issubdtype(f.dtype, np.floating) or np.issubdtype(f.dtype, np.integer)):
        raise TypeError(f"fitness must hold real numbers, got dtype {f.dtype}")
    f_used = f[mask].astype(np.float64)
    bad = ~(np.isfinite(f_used) & (f_used >= 0))
    if np.any(bad):
        robot = int(np.flatnonzero(mask)[np.flatnonzero(bad)[0]])
        raise ValueError(
            f"fitness of active robots must be finite and >= 0, got {f[robot]!r} for robot {robot}"
        )
    out = np.full((n_bins, n_bins), EMPTY, dtype=np.float64)
    used = c[mask]
    np.maximum.at(out, (used[:, 0], used[:, 1]), f_used)
    return out.astype(np.float32)


def n_occ(cells: np.ndarray, active: np.ndarray, n_bins: int = N_BINS) -> int:
    """Number of distinct cells occupied by the active robots' last executed behaviours (paper §5.1).

    This is the paper's diversity measure (Fig. 3, Tables 2-3); it equals the number of filled cells of
    :func:`expressed_map` and does not depend on fitness.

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
    n_bins = _check_n_bins(n_bins)
    c, mask = _as_cells(cells, active, n_bins)
    return n_occupied(c, mask, n_bins)


def swarm_map(localmaps_fitness: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Swarm-map: the merge of every robot's LocalMap, i.e. the cell-wise best fitness (paper §5.3, Fig. 8).

    Merging (paper Alg. 3; authors-code §12, no epsilon) keeps the strictly fitter entry, so the merged fitness is
    the maximum over robots. Every robot's map counts, active or not: the paper collates "the LocalMaps
    held by the 200 individual robots". Use it to check a stored swarm-map.

    Args:
        localmaps_fitness: ``(n_robots, n_bins, n_bins)`` LocalMap fitness of each robot.
        n_bins: bins per feature dimension.

    Returns:
        ``(n_bins, n_bins)`` float32 map, ``EMPTY`` where no robot filled a cell.

    Raises:
        ValueError: the shape is wrong, there are no robots, or a cell is neither EMPTY nor >= 0.
    """
    n_bins = _check_n_bins(n_bins)
    lm = np.asarray(localmaps_fitness)
    if lm.ndim != 3:
        raise ValueError(f"localmaps_fitness must have shape (n_robots, {n_bins}, {n_bins}), got {lm.shape}")
    lm = _as_maps("localmaps_fitness", lm, n_bins)
    if lm.shape[0] == 0:
        raise ValueError(f"localmaps_fitness must hold at least one robot's map, got shape {lm.shape}")
    return lm.max(axis=0).astype(np.float32)


def optimum(maps: Iterable[np.ndarray], n_bins: int = N_BINS) -> np.ndarray:
    """Estimated optimum per cell: the best fitness found in any map of any run of any treatment (paper §5.2).

    The paper follows Mouret & Clune (2015) since the true optimum is unknown. Pass every map whose
    precision will be computed (e.g. each run's swarm-map and expressed map, all treatments), so that no
    precision exceeds 1; LocalMaps add nothing beyond their swarm-map.

    Args:
        maps: arrays of shape ``(..., n_bins, n_bins)``, each one map or a stack (e.g. LocalMaps
            ``(200, 15, 15)``); a single ndarray counts as one item.
        n_bins: bins per feature dimension.

    Returns:
        ``(n_bins, n_bins)`` float32 map, ``EMPTY`` where no map ever filled the cell.

    Raises:
        ValueError: ``maps`` is empty, or an item has the wrong shape or a cell neither EMPTY nor >= 0.
    """
    n_bins = _check_n_bins(n_bins)
    if isinstance(maps, np.ndarray):
        maps = [maps]
    best = np.full((n_bins, n_bins), EMPTY, dtype=np.float64)
    count = 0
    for k, m in enumerate(maps):
        arr = _as_maps(f"maps[{k}]", m, n_bins)
        if arr.size:
            best = np.maximum(best, arr.reshape(-1, n_bins, n_bins).max(axis=0))
        count += 1
    if count == 0:
        raise ValueError("maps must hold at least one map, got an empty iterable")
    return best.astype(np.float32)


# --------------------------------------------------------------------------------------------------------
# scores of a map
# --------------------------------------------------------------------------------------------------------


def precision(map_fitness: np.ndarray, optimum: np.ndarray, n_bins: int = N_BINS) -> np.ndarray | float:
    """Precision ("opt-in reliability"): mean over a map's filled cells of fitness / optimum (paper §5.2).

    From Mouret & Clune (2015), as the paper defines it: "if (and only if) a run creates a solution in a
    cell", the ratio of that cell's best fitness to the cell's optimum, averaged over such cells. A filled
    cell whose optimum is 0 has fitness 0 and counts as a perfect match (ratio 1.0), see docs/metrics.md.

    Args:
        map_fitness: ``(..., n_bins, n_bins)`` one map or a stack of maps.
        optimum: ``(n_bins, n_bins)`` from :func:`optimum`, computed over a set that includes these maps.
        n_bins: bins per feature dimension.

    Returns:
        float64 array of shape ``map_fitness.shape[:-2]`` (a NumPy float for one map), in ``[0, 1]``;
        NaN for a map with no filled cell.

    Raises:
        ValueError: a shape is wrong, a cell is neither EMPTY nor >= 0, a map fills a cell that is EMPTY in
            ``optimum``, or a map's fitness exceeds ``optimum`` (it was not part of the optimum's input).
    """
    n_bins = _check_n_bins(n_bins)
    m = _as_maps("map_fitness", map_fitness, n_bins).astype(np.float64)
    opt = _as_maps("optimum", optimum, n_bins, single=True).astype(np.float64)
    filled = m != EMPTY
    no_opt = filled & (opt == EMPTY)
    if np.any(no_opt):
        first = tuple(int(k) for k in np.argwhere(no_opt)[0])
        raise ValueError(
            f"map_fitness fills {int(no_opt.sum())} cells that are EMPTY in optimum "
            f"(first at index {first}); "
            "the optimum must be computed over a set of maps that includes map_fitness"
        )
    above = filled & (m > opt)
    if np.any(above):
        first = tuple(int(k) for k in np.argwhere(above)[0])
        raise ValueError(
            f"map_fitness exceeds optimum in {int(above.sum())} cells (first at index {first}: "
            f"{m[first]} > {opt[first[-2:]]}); "
            "the optimum must be computed over a set that includes map_fitness"
        )
    safe_opt = np.where(opt > 0, opt, 1.0)
    ratio = np.where(opt > 0, m / safe_opt, 1.0)  # optimum 0 => fitness 0: matched perfectly
    total = np.where(filled, ratio, 0.0).sum(axis=(-2, -1))
    count = filled.sum(axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        result = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return result[()] if result.ndim == 0 else result


def median_localmap_precision(
    localmaps_fitness: np.ndarray,
    optimum: np.ndarray,
    active: np.ndarray | None = None,
    n_bins: int = N_BINS,
) -> float:
    """Median over robots of the precision of each robot's LocalMap: one value per run (paper §5.2, Fig. 7a).

    The paper takes "the median precision of the 200 local-maps", so by default every robot's LocalMap
    counts, inactive robots included (their LocalMaps still exist, authors-code §15). Pass ``active`` to restrict
    the median to active robots. A LocalMap with no filled cell has no precision and is left out.

    Args:
        localmaps_fitness: ``(n_robots, n_bins, n_bins)`` LocalMap fitness of each robot.
        optimum: ``(n_bins, n_bins)`` from :func:`optimum`.
        active: optional ``(n_robots,)`` bool mask of the robots whose maps count; None: all robots.
        n_bins: bins per feature dimension.

    Returns:
        The median, NaN if no selected robot has a filled LocalMap.

    Raises:
        ValueError: a shape is wrong, or :func:`precision` rejects a map.
        TypeError: ``active`` is not boolean.
    """
    n_bins = _check_n_bins(n_bins)
    lm = np.asarray(localmaps_fitness)
    if lm.ndim != 3 or lm.shape[1:] != (n_bins, n_bins):
        raise ValueError(f"localmaps_fitness must have shape (n_robots, {n_bins}, {n_bins}), got {lm.shape}")
    per_robot = np.asarray(precision(lm, optimum, n_bins=n_bins), dtype=np.float64)
    if active is not None:
        per_robot = per_robot[_as_mask("active", active, lm.shape[0])]
    per_robot = per_robot[~np.isnan(per_robot)]
    return float(np.median(per_robot)) if per_robot.size else float("nan")


def coverage(map_fitness: np.ndarray, n_bins: int = N_BINS) -> np.ndarray | float:
    """Coverage: the fraction of the map's cells that are filled (Mouret & Clune 2015; paper §5.3).

    The paper notes that every EDQD swarm-map "fill[s] the entire archive" (coverage 1.0); the number of
    filled cells is ``coverage * n_bins**2``.

    Args:
        map_fitness: ``(..., n_bins, n_bins)`` one map or a stack of maps.
        n_bins: bins per feature dimension.

    Returns:
        float64 array of shape ``map_fitness.shape[:-2]`` (a NumPy float for one map), in ``[0, 1]``.

    Raises:
        ValueError: the shape is wrong or a cell is neither EMPTY nor >= 0.
    """
    n_bins = _check_n_bins(n_bins)
    m = _as_maps("map_fitness", map_fitness, n_bins)
    return filled_cells(m) / float(n_bins * n_bins)


def qd_score(map_fitness: np.ndarray, n_bins: int = N_BINS) -> np.ndarray | float:
    """QD-score: the sum of fitness over the map's filled cells (Pugh et al. 2016; logged in history.csv).

    Not a metric of the paper; the project logs it per generation (history.csv). Fitness is a token count
    (>= 0), so no offset is needed; an empty map scores 0.

    Args:
        map_fitness: ``(..., n_bins, n_bins)`` one map or a stack of maps.
        n_bins: bins per feature dimension.

    Returns:
        float64 array of shape ``map_fitness.shape[:-2]`` (a NumPy float for one map).

    Raises:
        ValueError: the shape is wrong or a cell is neither EMPTY nor >= 0.
    """
    n_bins = _check_n_bins(n_bins)
    m = _as_maps("map_fitness", map_fitness, n_bins)
    return _qd_score(m)
