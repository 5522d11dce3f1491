"""Factories and the authors' arithmetic in plain Python, shared by the map library's tests."""

import math
from dataclasses import replace

import numpy as np
from hypothesis import settings

from edqd.maps import (
    EMPTY,
    TIE_MISSCALED,
    AddStatus,
    Candidate,
    EliteRule,
    KernelRule,
    LocalMaps,
    insert,
    insert_entry,
    insert_single,
    merge_row,
)

G = 3  # genome length used by the small hand-made maps
HALF_STEP = 1.0 / 28.0  # the largest mis-scaled distance per dimension: half of 1/14
PROPERTY = settings(max_examples=60, deadline=None)


# --------------------------------------------------------------------------------------------------
# factories
# --------------------------------------------------------------------------------------------------


def genome_of(k: float) -> np.ndarray:
    """A recognisable genome: every gene is k."""
    return np.full(G, k, dtype=np.float32)


def ruled(maps: LocalMaps, eps: float = 1.0, tie_mode: int = TIE_MISSCALED, merge_eps: float = 0.0,
          merge_tie_break: bool = True) -> LocalMaps:
    """The same arrays under another elite rule (the rule is fixed per maps; tests vary it per call)."""
    return replace(maps, rule=EliteRule(eps, merge_eps, merge_tie_break, tie_mode))


def maps_with_one_elite(tie_mode: int = TIE_MISSCALED) -> tuple[LocalMaps, tuple[int, int, int]]:
    """Two empty maps except robot 0's cell (7, 1): fitness 5 at (7.25, 1.5), genome 1, sigma 0.1.

    Under the mis-scaled tie-break (7.25, 1.5) is worth (1/28)^2 (7.25 = 101.5 / 14 is halfway
    between multiples of 1/14, 1.5 = 21 / 14 is one); under cell_centre it is 0.25^2 = 0.0625.
    """
    maps = LocalMaps.empty(2, G)
    assert insert_single(ruled(maps, tie_mode=tie_mode), 0, 5.0, (7.25, 1.5), genome_of(1.0), 0.1, 0, 800)
    return maps, (0, 7, 1)


def insert_via(how: str, maps: LocalMaps, r: int, f: float, p: tuple[float, float], genome: np.ndarray,
               sigma: float, rid: int, bd: int, eps: float = 1.0, tie_mode: int = TIE_MISSCALED) -> AddStatus:
    """Insert through one of the three insert paths (the twins must agree); the status it reports."""
    if how == "one":
        return insert_single(ruled(maps, eps, tie_mode), r, f, p, genome, sigma, rid, bd)
    if how == "entry":
        return kernel_insert(maps, r, f, p, genome, sigma, rid, bd, eps, tie_mode)
    n = maps.n_robots
    mask = np.arange(n) == r
    status = insert(ruled(maps, eps, tie_mode), np.full(n, f), np.tile(p, (n, 1)), np.tile(genome, (n, 1)),
                    np.full(n, sigma), np.full(n, rid), np.full(n, bd), mask=mask)
    assert status.dtype == np.int8
    assert not status[~mask].any()
    return AddStatus(int(status[r]))


def kernel_insert(maps: LocalMaps, r: int, f: float, p: tuple[float, float], genome: np.ndarray, sigma: float,
                  rid: int, bd: int, eps: float = 1.0, tie_mode: int = TIE_MISSCALED) -> AddStatus:
    """The Numba kernel insert_entry, called from Python as ``edqd.evo``'s kernels call it (an insert rule)."""
    cand = Candidate(float(f), float(p[0]), float(p[1]), np.asarray(genome, np.float32), float(sigma), rid, bd)
    status = insert_entry(maps.arrays(), r, cand, KernelRule(float(eps), True, tie_mode))
    assert isinstance(status, AddStatus)
    return status


def kernel_merge(dst: LocalMaps, d: int, src: LocalMaps, s: int, eps: float = 0.0, tie_break: bool = True,
                 tie_mode: int = TIE_MISSCALED, origin: np.ndarray | None = None, tag: int = 0) -> tuple[int, int]:
    """The Numba kernel merge_row, called from Python: (cells filled, cells replaced)."""
    work = np.empty(dst.n_bins**2, np.uint64)
    rule = KernelRule(float(eps), bool(tie_break), tie_mode)
    if origin is None:
        return merge_row(dst.arrays(), d, src.arrays(), s, rule, work)
    return merge_row(dst.arrays(), d, src.arrays(), s, rule, work, origin, tag)


def entry_at(maps: LocalMaps, cell: tuple[int, int, int]) -> dict:
    return {name: np.array(arr[cell]) for name, arr in maps.as_dict().items()}


# --------------------------------------------------------------------------------------------------
# the authors' arithmetic, emulated in plain Python (authors-code §10.3, §11, §12)
# --------------------------------------------------------------------------------------------------
# Independent of edqd.maps: Python floats are the C++ doubles, numpy.float32 scalars its floats. A map
# is a dict cell -> (fitness, (p0, p1)); the position is never rounded to float32.


def spec_position(n0: int, n1: int, d: int, norm: float) -> tuple[float, float]:
    """(p0, p1) in double: p0 = 14.5 r, p1 = (d / D) x 14.5, p1 < 0 -> 0, p1 > 14 -> 14.5, d = 0 -> 0 (§10)."""
    r = 0.5
    if n1 > 0:
        r = n0 / (n0 + n1)
    elif n0 > 0:
        r = 1.0
    p1 = 0.0
    if d > 0:
        p1 = (d / norm) * 14.5
        if p1 < 0.0:
            p1 = 0.0
        if p1 > 14.0:
            p1 = 14.5
    return 14.5 * r, p1


def spec_status(stored: bool, occupied: bool) -> AddStatus:
    """The status an insert reports: NEW_CELL into an empty cell, IMPROVED over an occupant, else NOT_ADDED."""
    if not stored:
        return AddStatus.NOT_ADDED
    return AddStatus.IMPROVED if occupied else AddStatus.NEW_CELL


def spec_cell(p: tuple[float, float]) -> tuple[int, int]:
    """The C++ integer cast of each double coordinate (§10.3); it truncates, = floor for p >= 0."""
    assert type(p[0]) is float
    assert type(p[1]) is float
    return int(p[0]), int(p[1])


def spec_c_round(y: float) -> float:
    """C round for y >= 0, halves away from zero; y - floor(y) is exact in double, so the half test is too."""
    k = math.floor(y)
    return float(k + 1) if y - k >= 0.5 else float(k)


def spec_tiebreak(p: tuple[float, float]) -> float:
    """Σ_d (p_d - round(14 p_d) / 14)^2: rounded value and divisor float32, the rest double (§11, Q3)."""
    total = 0.0
    for x in p:
        q = np.float32(spec_c_round(14.0 * x)) / np.float32(14.0)
        assert type(q) is np.float32  # a float quotient, as in the C++
        diff = x - float(q)
        total += diff * diff
    return total


def spec_insert(cells: dict, f: int, p: tuple[float, float], eps: float = 1.0) -> bool:
    """§11: store if the cell is empty, f - g > eps, or |f - g| <= eps and tiebreak(p) < tiebreak(q)."""
    c = spec_cell(p)
    store = c not in cells
    if not store:
        g, q = cells[c]
        diff = float(f) - float(g)
        store = diff > eps or (abs(diff) <= eps and spec_tiebreak(p) < spec_tiebreak(q))
    if store:
        cells[c] = (f, p)
    return store


def spec_swarm_map(maps: list[dict]) -> dict:
    """§12: merge every map in ascending order into an empty one; a ranks below b if a.f < b.f, or equal
    fitness and tiebreak(a) > tiebreak(b)."""
    out: dict = {}
    for m in maps:
        for c, (f, p) in m.items():
            if c not in out or out[c][0] < f or (out[c][0] == f and spec_tiebreak(out[c][1]) > spec_tiebreak(p)):
                out[c] = (f, p)
    return out


def as_spec_map(maps: LocalMaps, r: int) -> dict:
    """Row ``r`` of real maps in the emulation's form: cell -> (fitness, position as Python floats)."""
    return {(int(i), int(j)): (float(maps.fitness[r, i, j]), (float(maps.position[r, i, j, 0]),
                                                            float(maps.position[r, i, j, 1])))
            for i, j in np.argwhere(maps.fitness[r] != EMPTY)}
