"""The elite rule applied: tie-break, insert (a batch and its readable single twin), merge, the swarm-map.

Authors-code §11-12, quirks Q3-Q5. Every function applies the :class:`~edqd.maps.EliteRule` that the
maps carry (:attr:`LocalMaps.rule`), so the rule is chosen once, where the maps are made. The Numba
kernels (:func:`tiebreak`, :func:`insert_entry`, :func:`merge_row`, :func:`merge_cell`) take the maps'
arrays as one :class:`MapArrays`, a candidate as one :class:`Candidate` and the rule's numbers as one
:class:`KernelRule`, for the boundary kernels of ``edqd.evo``; they trust their inputs, the plain-Python
functions validate them. Every insert and merge reports what it did to a cell as an :class:`AddStatus`
(pyribs' ``add`` status), so that a caller can count the cells a generation filled.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd.maps._descriptor import N_BINS, cell_of
from edqd.maps._rule import TIE_CELL_CENTRE, TIE_MISSCALED, KernelRule
from edqd.maps._store import EMPTY, LocalMaps, MapArrays, check_row

__all__ = [
    "IMPROVED",
    "NEW_CELL",
    "NOT_ADDED",
    "AddStatus",
    "Candidate",
    "Candidates",
    "Merged",
    "insert",
    "insert_entry",
    "insert_single",
    "merge",
    "merge_all",
    "merge_cell",
    "merge_row",
    "swarm_map",
    "swarm_map_fitness",
    "tiebreak",
]


# --------------------------------------------------------------------------------------------------
# Tie-break (authors-code §11, quirk Q3)
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def _c_round(y: float) -> float:
    """C ``round`` of y >= 0, halves away from zero, exactly (floor(y + 0.5) rounds 0.5 - 2^-54 up to 1).

    y - floor(y) is exact in double for y >= 0, so the half test is exact.
    """
    k = math.floor(y)
    if y - k >= 0.5:
        return k + 1.0
    return k + 0.0


@njit(cache=True)
def tiebreak(p0: float, p1: float, mode: int = TIE_MISSCALED, n_bins: int = N_BINS) -> float:
    """Tie-break value of a position; of two entries the smaller one wins (authors-code §11, quirk Q3).

    ``TIE_MISSCALED`` (authors): sum over d of (p_d - round(14 p_d) / 14)^2, the sferes2 formula for
    [0, 1] features applied to [0, 14.5]: the distance to the nearest multiple of 1/14, an arbitrary
    but deterministic rule. C ``round`` (halves away from zero) is :func:`_c_round`. As in the code
    the rounded value and the divisor 14 (= n_bins - 1) are single precision, so q = float32(round) /
    float32(14) is a float32 quotient; p is the stored double position, and 14 p, the difference p - q
    and the squares are double (authors-code §11). This q is the only single precision a position
    meets. No square root (it does not change a comparison).

    ``TIE_CELL_CENTRE`` (paper): squared distance to the centre c_d + 0.5 of the cell c = cell_of(p).
    For the authors' half-width bin 14 that centre is 14.5, where their distance clamp puts p1.
    """
    if mode == TIE_CELL_CENTRE:
        i, j = cell_of(p0, p1, n_bins)
        d0 = np.float64(p0) - (i + 0.5)
        d1 = np.float64(p1) - (j + 0.5)
        return d0 * d0 + d1 * d1
    m = np.float64(n_bins - 1)
    q0 = np.float32(_c_round(m * np.float64(p0))) / np.float32(m)
    q1 = np.float32(_c_round(m * np.float64(p1))) / np.float32(m)
    d0 = np.float64(p0) - np.float64(q0)
    d1 = np.float64(p1) - np.float64(q1)
    return d0 * d0 + d1 * d1


# --------------------------------------------------------------------------------------------------
# What an insert or a merge did to a cell (pyribs' ``add`` status)
# --------------------------------------------------------------------------------------------------


class AddStatus(IntEnum):
    """What an insert or a merge did to one cell, as pyribs' ``add`` reports it (its values, its order).

    An IntEnum, so that the Numba kernels return and store it as an integer (``status > 0``: the entry was
    stored) and Python reads it back by name. IMPROVED means the rule ranked the newcomer above the occupant,
    which is not always a higher fitness: with eps = 1 a fitness g - 1 can replace g on the tie-break (Q4).
    """

    NOT_ADDED = 0  # the cell kept its entry: the candidate ranked below it or tied it, or came from an empty cell
    IMPROVED = 1  # the candidate replaced the cell's entry
    NEW_CELL = 2  # the candidate filled an empty cell


NOT_ADDED = AddStatus.NOT_ADDED
IMPROVED = AddStatus.IMPROVED
NEW_CELL = AddStatus.NEW_CELL


class Candidate(NamedTuple):
    """One candidate entry for :func:`insert_entry`: a lifetime's fitness, position, genome and ids."""

    fitness: float  # >= 0, stored as float32
    p0: float  # position (p0, p1), double, as stored and binned
    p1: float
    genome: np.ndarray  # (G,) float32
    sigma: float
    robot: int
    birth: int


class Candidates(NamedTuple):
    """Every robot's candidate for :func:`insert`'s kernel: the fields of :class:`Candidate` over the robots."""

    fitness: np.ndarray  # (R,) float64
    position: np.ndarray  # (R, 2) float64
    genome: np.ndarray  # (R, G) float32
    sigma: np.ndarray  # (R,) float64
    robot: np.ndarray  # (R,) int64
    birth: np.ndarray  # (R,) int64


class Merged(NamedTuple):
    """What a merge did: the cells it filled and the cells whose entry it replaced (:class:`AddStatus`)."""

    new_cells: int
    improved: int

    @property
    def changed(self) -> int:
        """Cells of the target that changed."""
        return self.new_cells + self.improved


# --------------------------------------------------------------------------------------------------
# Insert (authors-code §11)
# --------------------------------------------------------------------------------------------------


@njit(cache=True, inline="always", _nrt=False)  # inlined: no call, no reference counting of its arrays
def insert_entry(maps: MapArrays, r: int, c: Candidate, rule: KernelRule) -> int:
    """Numba kernel: insert one candidate into row ``r`` of the maps (authors-code §11, quirks Q3, Q4).

    ``rule`` is :meth:`EliteRule.insert_kernel_rule`'s. The candidate's fitness is rounded to float32 as stored
    (exact: it is a token count); its position stays double, as the authors store it, and its cell is
    ``cell_of`` of that double (authors-code §10.3; only the tie-break mixes in single precision). With occupant
    fitness g it is stored if the cell is empty, or f - g > eps, or |f - g| <= eps and its tie-break value is
    strictly smaller. With eps = 1 and integer fitness, g - 1 can replace g (Q4).

    Returns:
        The :class:`AddStatus`: NEW_CELL or IMPROVED if the candidate was stored (all six fields of the cell
        written), NOT_ADDED if not.
    """
    n_bins = maps.fitness.shape[1]
    f32 = np.float32(c.fitness)
    q0 = np.float64(c.p0)
    q1 = np.float64(c.p1)
    i, j = cell_of(q0, q1, n_bins)
    old = maps.fitness[r, i, j]
    status = NOT_ADDED
    if old == EMPTY:
        status = NEW_CELL
    else:
        diff = np.float64(f32) - np.float64(old)
        if diff > rule.eps:
            status = IMPROVED
        elif rule.tie_break and abs(diff) <= rule.eps and tiebreak(q0, q1, rule.tie_mode, n_bins) < tiebreak(
                maps.position[r, i, j, 0], maps.position[r, i, j, 1], rule.tie_mode, n_bins):
            status = IMPROVED
    if status != NOT_ADDED:
        maps.fitness[r, i, j] = f32
        maps.position[r, i, j, 0] = q0
        maps.position[r, i, j, 1] = q1
        for g in range(maps.genome.shape[3]):  # a loop: a slice assignment needs reference counting
            maps.genome[r, i, j, g] = c.genome[g]
        maps.sigma[r, i, j] = c.sigma
        maps.robot[r, i, j] = c.robot
        maps.birth[r, i, j] = c.birth
    return status


def insert_single(
    maps: LocalMaps,
    r: int,
    fitness: float,
    position: tuple[float, float],
    genome: np.ndarray,
    sigma: float,
    robot: int,
    birth: int,
) -> AddStatus:
    """Insert one candidate into robot ``r``'s LocalMap: the readable twin of :func:`insert`.

    The authors' rule (authors-code §11), with eps = ``maps.rule.insert_eps``: store if the cell is empty,
    or f - g > eps, or |f - g| <= eps and tiebreak(new) < tiebreak(old), strictly. eps =
    ``gEDQDFitEpsilon`` = 1 lets fitness g - 1 replace g (quirk Q4); eps = 0 with ``TIE_CELL_CENTRE`` is the
    paper's rule. The same rule as the kernel :func:`insert_entry`, in plain Python.

    Args:
        maps: all LocalMaps; only row ``r`` is written.
        r: map row in ``[0, maps.n_robots)``.
        fitness: the candidate's fitness (>= 0), stored as float32.
        position: scaled features (p0, p1) from :func:`descriptor_position`, stored and binned as float64.
        genome: (G,) weights.
        sigma: the mutation step of the genome's lifetime.
        robot: the robot that lived it.
        birth: the iteration the genome was born in (with robot, the authors' id pair).

    Returns:
        NEW_CELL (an empty cell filled), IMPROVED (the occupant replaced) or NOT_ADDED; true if stored.

    Raises:
        IndexError: ``r`` is outside ``[0, n_robots)``.
        ValueError: ``fitness`` < 0 or ``genome`` of wrong length.
    """
    check_row(r, maps.n_robots, "r")
    if not fitness >= 0:
        raise ValueError(f"fitness must be >= 0 (EMPTY = {EMPTY} marks an empty cell), got {fitness}")
    genome = np.asarray(genome)
    if genome.shape != (maps.n_weights,):
        raise ValueError(f"genome must have shape (n_weights,) = ({maps.n_weights},), got {genome.shape}")
    eps, tie_mode = maps.rule.insert_eps, maps.rule.tie_mode

    new_f = np.float32(fitness)
    new_p = float(position[0]), float(position[1])      # double, as stored (authors-code §10.3)
    cell = (r, *cell_of(new_p[0], new_p[1], maps.n_bins))
    old_f = maps.fitness[cell]
    old_p = maps.position[cell]
    diff = float(new_f) - float(old_f)
    if old_f == EMPTY:
        status = NEW_CELL
    elif diff > eps or (abs(diff) <= eps
                        and tiebreak(new_p[0], new_p[1], tie_mode, maps.n_bins)
                        < tiebreak(old_p[0], old_p[1], tie_mode, maps.n_bins)):
        status = IMPROVED
    else:
        return NOT_ADDED
    maps.fitness[cell] = new_f
    maps.position[cell] = new_p
    maps.genome[cell] = genome
    maps.sigma[cell] = sigma
    maps.robot[cell] = robot
    maps.birth[cell] = birth
    return status


@njit(cache=True, _nrt=False)  # no reference counting of the arrays it reads from its tuples, robot after robot
def _insert_all(maps, cands, mask, rule, status):
    for r in range(maps.fitness.shape[0]):
        if mask[r]:
            status[r] = insert_entry(maps, r, Candidate(cands.fitness[r], cands.position[r, 0], cands.position[r, 1],
                                                        cands.genome[r], cands.sigma[r], cands.robot[r],
                                                        cands.birth[r]), rule)


def insert(
    maps: LocalMaps,
    fitness: np.ndarray,
    position: np.ndarray,
    genome: np.ndarray,
    sigma: np.ndarray,
    robot: np.ndarray,
    birth: np.ndarray,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Insert robot r's candidate into robot r's own LocalMap, for every r (authors-code §9 step 3, §11).

    The boundary insert of every robot, run by one Numba kernel (:func:`insert_entry` per row) under
    ``maps.rule``; :func:`insert_single` is its readable twin. Rows are independent, so the order does not
    matter.

    Args:
        maps: all LocalMaps (R rows); written in place.
        fitness: (R,) fitness >= 0.
        position: (R, 2) scaled features.
        genome: (R, G) weights.
        sigma: (R,) mutation steps.
        robot: (R,) the robots that lived them.
        birth: (R,) the iterations the genomes were born in.
        mask: (R,) bool, robots that insert; None = all. False rows are skipped, e.g. inactive
            robots when ``inactive_insert_into_localmap`` is false (Q9).

    Returns:
        (R,) int8, each robot's :class:`AddStatus` (NOT_ADDED where masked out): ``status > 0`` where the
        candidate was stored, ``status == NEW_CELL`` where it filled an empty cell.

    Raises:
        ValueError: an argument has the wrong shape or a fitness is < 0.
    """
    n, g = maps.n_robots, maps.n_weights
    cand = {"fitness": (fitness, (n,), np.float64), "position": (position, (n, 2), np.float64),
            "genome": (genome, (n, g), np.float32), "sigma": (sigma, (n,), np.float64),
            "robot": (robot, (n,), np.int64), "birth": (birth, (n,), np.int64)}
    if mask is not None:
        cand["mask"] = (mask, (n,), np.bool_)
    arrays = {}
    for name, (value, shape, dtype) in cand.items():
        value = np.asarray(value)
        if value.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {value.shape}")
        arrays[name] = np.ascontiguousarray(value, dtype=dtype)
    if mask is None:
        arrays["mask"] = np.ones(n, dtype=np.bool_)
    if not np.all(arrays["fitness"] >= 0):
        raise ValueError(f"fitness must be >= 0 (EMPTY = {EMPTY} marks an empty cell), got "
                         f"min {arrays['fitness'].min()}")
    status = np.zeros(n, dtype=np.int8)  # NOT_ADDED
    _insert_all(maps.arrays(), Candidates(*(arrays[name] for name in Candidates._fields)), arrays["mask"],
                maps.rule.insert_kernel_rule(), status)
    return status


# --------------------------------------------------------------------------------------------------
# Merge (authors-code §12)
# --------------------------------------------------------------------------------------------------


@njit(cache=True, inline="always", _nrt=False)  # inlined: no call, no reference counting of its arrays
def merge_cell(dst: MapArrays, dst_r: int, src: MapArrays, src_r: int, cell: tuple[int, int], rule: KernelRule,
               origin: np.ndarray | None, tag: int) -> int:
    """Numba kernel: cell (i, j) = ``cell`` of :func:`merge_row` alone; its :class:`AddStatus`.

    For a kernel that knows which cells can change (``edqd.evo``'s MemoryMap merges, ``Absorbed``); the rule,
    ``origin`` and ``tag`` are :func:`merge_row`'s. Compiled into its caller, without reference counting.
    """
    i, j = cell
    n_bins = dst.fitness.shape[1]
    sf = src.fitness[src_r, i, j]
    df = dst.fitness[dst_r, i, j]
    if sf == EMPTY or (df != EMPTY and np.float64(sf) < np.float64(df) - rule.eps):
        return NOT_ADDED  # cannot win; decided without the tie-break (most cells of converged maps)
    status = NEW_CELL if df == EMPTY else NOT_ADDED
    if status == NOT_ADDED:
        diff = np.float64(sf) - np.float64(df)
        if diff > rule.eps:
            status = IMPROVED
        elif rule.tie_break and abs(diff) <= rule.eps and (
                dst.position[dst_r, i, j, 0] != src.position[src_r, i, j, 0]
                or dst.position[dst_r, i, j, 1] != src.position[src_r, i, j, 1]):
            # equal positions have equal tie-break values, and a full tie keeps the target
            if tiebreak(dst.position[dst_r, i, j, 0], dst.position[dst_r, i, j, 1], rule.tie_mode, n_bins) > tiebreak(
                    src.position[src_r, i, j, 0], src.position[src_r, i, j, 1], rule.tie_mode, n_bins):
                status = IMPROVED
    if status == NOT_ADDED:
        return NOT_ADDED
    dst.fitness[dst_r, i, j] = sf
    dst.position[dst_r, i, j, 0] = src.position[src_r, i, j, 0]
    dst.position[dst_r, i, j, 1] = src.position[src_r, i, j, 1]
    if origin is None:
        for g in range(dst.genome.shape[3]):  # a loop: a slice assignment needs reference counting
            dst.genome[dst_r, i, j, g] = src.genome[src_r, i, j, g]
    else:
        origin[i, j] = tag
    dst.sigma[dst_r, i, j] = src.sigma[src_r, i, j]
    dst.robot[dst_r, i, j] = src.robot[src_r, i, j]
    dst.birth[dst_r, i, j] = src.birth[src_r, i, j]
    return status


_EMPTY_BITS = np.float32(EMPTY).view(np.uint32)  # the bit pattern of an empty cell's float32 fitness


@njit(cache=True, inline="always", _nrt=False)  # inlined: no call, no reference counting of its arrays
def merge_row(dst: MapArrays, dst_r: int, src: MapArrays, src_r: int, rule: KernelRule, work: np.ndarray,
              origin: np.ndarray | None = None, tag: int = 0) -> tuple[int, int]:
    """Numba kernel: merge source row ``src_r`` into target row ``dst_r``, cell by cell (authors-code §12).

    A filled source cell replaces the target cell if the target is empty or ranks below it. With
    diff = source fitness - target fitness, the target ranks below if diff > ``rule.eps``, or if
    ``rule.tie_break`` and |diff| <= ``rule.eps`` and tiebreak(target) > tiebreak(source), strictly
    (``rule`` is :meth:`EliteRule.merge_kernel_rule`'s).

    The authors' code is eps = 0, ``tie_break`` = True: a strict fitness comparison and the mis-scaled
    tie-break on exact ties only (quirk Q5). The paper's reading is eps = 0, ``tie_break`` = False: strictly
    higher fitness only, a tie keeps the target. With eps > 0 the rule is the insert rule of authors-code §11
    (not the authors' merge): a source up to eps worse can win the tie-break, and without ``tie_break`` a
    source must be more than eps better.

    The whole entry is copied and fitness is not re-evaluated. An empty source cell is never
    copied; on a full tie (equal fitness and tie-break) the target is kept, so merging maps in turn
    keeps the one merged first. Source and target may be the same arrays.

    With ``origin`` (a (B, B) int array) a taken cell records ``tag`` there instead of copying its genome:
    for a merged map of which only one cell's genome is ever read (the M1 selection's), from the source
    that ``origin`` names, unchanged since. Without it (the default, pruned at compile time) the genome
    is copied.

    Speed: EDQD-M3's maps share most entries, so most cells of a merge hold the same fitness and position
    on both sides, which (for eps >= 0) never replaces the target; nor does an empty source cell.
    A first pass finds the other cells from the bits of the two rows, a branch-free loop that vectorises;
    only those go through the rule. A cell's decision reads only that cell, so deciding them after the
    pass is the same as deciding them in turn. A merge with ``origin`` (EDQD-M1's, into an emptied row from
    maps that share few entries) takes every cell through the rule. The arrays must be C-contiguous, as
    :class:`LocalMaps` makes them. ``work``, a (B * B,) uint64 array the caller owns, holds the pass's result:
    the kernel allocates nothing, and compiles into its caller without reference counting (from a kernel
    compiled with it, the allocation and the counting of the arrays passed cost half a merge).

    Returns:
        (new cells, improved cells): the target cells filled and replaced (:class:`Merged` in Python).
    """
    n_bins = dst.fitness.shape[1]
    new_cells = 0
    improved = 0
    if origin is not None or not rule.eps >= 0.0:
        for i in range(n_bins):
            for j in range(n_bins):
                status = merge_cell(dst, dst_r, src, src_r, (i, j), rule, origin, tag)
                new_cells += status == NEW_CELL
                improved += status == IMPROVED
        return new_cells, improved
    n_cells = n_bins * n_bins
    sf = src.fitness[src_r].reshape(n_cells).view(np.uint32)  # rows are C-contiguous (LocalMaps checks)
    df = dst.fitness[dst_r].reshape(n_cells).view(np.uint32)
    sp = src.position[src_r].reshape(2 * n_cells).view(np.uint64)
    dp = dst.position[dst_r].reshape(2 * n_cells).view(np.uint64)
    # work[c] nonzero: a filled source cell whose entry is not the target's
    for c in range(n_cells):
        bits = np.uint64(sf[c] ^ df[c]) | (sp[2 * c] ^ dp[2 * c]) | (sp[2 * c + 1] ^ dp[2 * c + 1])
        work[c] = bits * np.uint64(sf[c] != _EMPTY_BITS)
    for c in range(n_cells):
        if work[c] != 0:
            status = merge_cell(dst, dst_r, src, src_r, (c // n_bins, c % n_bins), rule, origin, tag)
            new_cells += status == NEW_CELL
            improved += status == IMPROVED
    return new_cells, improved


def merge(dst: LocalMaps, dst_r: int, src: LocalMaps, src_r: int) -> Merged:
    """Merge row ``src_r`` of ``src`` into row ``dst_r`` of ``dst`` under ``dst.rule`` (authors-code §12).

    The plain-Python face of the kernel :func:`merge_row` (which states the rule and its ties); ``dst``
    and ``src`` may be the same maps.

    Returns:
        The cells filled and the cells replaced (``.changed``: their sum).

    Raises:
        IndexError: a row is out of range.
        ValueError: the maps differ in bins or genome length.
    """
    check_row(dst_r, dst.n_robots, "dst_r")
    check_row(src_r, src.n_robots, "src_r")
    if (dst.n_bins, dst.n_weights) != (src.n_bins, src.n_weights):
        raise ValueError(f"src must have {dst.n_bins} bins and genomes of {dst.n_weights}, got "
                         f"{src.n_bins} and {src.n_weights}")
    work = np.empty(dst.n_bins * dst.n_bins, np.uint64)
    new_cells, improved = merge_row(dst.arrays(), dst_r, src.arrays(), src_r, dst.rule.merge_kernel_rule(), work)
    return Merged(int(new_cells), int(improved))


def swarm_map(maps: LocalMaps) -> LocalMaps:
    """The swarm-map: all robots' LocalMaps merged into one empty map in ascending robot order.

    The one swarm-map of the package: the run's history, its run.npz and the analysis' check of it all
    take it from here. It applies the maps' merge rule (authors-code §12, ``maps.rule``), so on a full tie
    the lowest robot id's entry is kept. Under the authors' merge (``merge_eps`` = 0) its fitness is the
    cell-wise maximum over the LocalMaps; with ``merge_eps`` > 0 a cell may keep a slightly lower one.

    Returns:
        A new one-row :class:`LocalMaps` with the same rule.
    """
    out = LocalMaps.empty(1, maps.n_weights, maps.n_bins, maps.rule)
    merge_all(out, maps)
    return out


def merge_all(dst: LocalMaps, maps: LocalMaps) -> int:
    """Merge every row of ``maps`` into the one row of ``dst``, in ascending row order, under ``dst.rule``.

    :func:`swarm_map` is this into an empty map; into a map that already holds entries it keeps a running
    best (the run-global elite map of the authors' logs, authors-code §16.1): by the merge rule (§12) an
    entry is replaced only by one that ranks above it, so a later, worse LocalMap never lowers a cell.

    Returns:
        Number of cells of ``dst`` the merges changed, filled or replaced (a cell taken twice counts twice).

    Raises:
        ValueError: ``dst`` is not one row, or the maps differ in bins or genome length.
    """
    if dst.n_robots != 1:
        raise ValueError(f"dst must be one map (one row), got {dst.n_robots} rows")
    if (dst.n_bins, dst.n_weights) != (maps.n_bins, maps.n_weights):
        raise ValueError(f"maps must have {dst.n_bins} bins and genomes of {dst.n_weights}, got "
                         f"{maps.n_bins} and {maps.n_weights}")
    work = np.empty(dst.n_bins * dst.n_bins, np.uint64)
    return int(_merge_every_row(dst.arrays(), maps.arrays(), dst.rule.merge_kernel_rule(), work))


def swarm_map_fitness(maps: LocalMaps) -> np.ndarray:
    """The fitness (B, B) of :func:`swarm_map`, for the history row of every generation.

    Under the authors' merge (``merge_eps`` = 0) a merge takes a cell only for a fitness at least as high,
    so the swarm-map's fitness is the cell-wise maximum over the LocalMaps (EMPTY, -1, is below every
    fitness): a reduction, without merging 200 maps' genomes (a tenth of the time). With ``merge_eps`` > 0
    it is ``swarm_map``'s.
    """
    if maps.rule.merge_eps == 0:
        return maps.fitness.max(axis=0)
    return swarm_map(maps).fitness[0]


@njit(cache=True, _nrt=False)  # no reference counting of the arrays it reads from its tuples, cell after cell
def _merge_every_row(dst, src, rule, work):
    # every source row into row 0 of the target, in ascending row order: one call, not one per robot (the
    # history takes the swarm-map every generation); one work array for every merge
    changed = 0
    for r in range(src.fitness.shape[0]):
        new_cells, improved = merge_row(dst, 0, src, r, rule, work, None, 0)
        changed += new_cells + improved
    return changed
