"""Per-run metrics of the paper's Results section: the expressed map, optimum, precision (paper §5).

Every function is pure and reads the stored arrays of a run (run.npz; README, "One run"): a map is a fitness
array of shape ``(..., n_bins, n_bins)`` where an empty cell holds ``EMPTY`` (-1.0) and a filled cell holds
its elite's fitness (a token count, >= 0). The map library (``edqd.maps``) holds what any map scores (n_occ,
coverage, QD-score, :func:`edqd.maps.map_metrics`), the swarm-map and the input checks used here.
Interpretations of the paper are listed in docs/metrics.md.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from edqd.maps import EMPTY, N_BINS, check_cells, check_maps, check_mask, check_n_bins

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
    n_bins = check_n_bins(n_bins)
    c, mask = check_cells(cells, active, n_bins)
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
    n_bins = check_n_bins(n_bins)
    if isinstance(maps, np.ndarray):
        maps = [maps]
    best = np.full((n_bins, n_bins), EMPTY, dtype=np.float64)
    count = 0
    for k, m in enumerate(maps):
        arr = check_maps(f"maps[{k}]", m, n_bins)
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
    n_bins = check_n_bins(n_bins)
    m = check_maps("map_fitness", map_fitness, n_bins).astype(np.float64)
    opt = check_maps("optimum", optimum, n_bins, single=True).astype(np.float64)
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
    n_bins = check_n_bins(n_bins)
    lm = np.asarray(localmaps_fitness)
    if lm.ndim != 3 or lm.shape[1:] != (n_bins, n_bins):
        raise ValueError(f"localmaps_fitness must have shape (n_robots, {n_bins}, {n_bins}), got {lm.shape}")
    per_robot = np.asarray(precision(lm, optimum, n_bins=n_bins), dtype=np.float64)
    if active is not None:
        per_robot = per_robot[check_mask("active", active, lm.shape[0])]
    per_robot = per_robot[~np.isnan(per_robot)]
    return float(np.median(per_robot)) if per_robot.size else float("nan")
