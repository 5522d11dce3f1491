"""The map archive: behaviour descriptor, binning, LocalMap insert, merge, selection (authors-code §10-13).

One concept, one home: every robot's LocalMap is a row of one structure of arrays
(:class:`LocalMaps`), the cell of an entry is always ``cell_of(position)``, and a cell is empty
exactly when its fitness is :data:`EMPTY`. A single map (a MemoryMap, the merged map
of EDQD-M1, the swarm-map) is a :class:`LocalMaps` with one row.

The Numba kernels take the raw field arrays in :data:`FIELDS` order, so a caller writes
``insert_entry(*maps.arrays(), r, ...)`` and ``merge_row(*dst.arrays(), i, *src.arrays(), j)``.
Kernels trust their inputs; the plain-Python functions validate them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = [
    "BIN_SCALE_AUTHORS",
    "EMPTY",
    "FIELDS",
    "N_BINS",
    "TIE_BREAK_MODES",
    "TIE_CELL_CENTRE",
    "TIE_MISSCALED",
    "LocalMaps",
    "cell_of",
    "cells_of",
    "coverage",
    "n_occupied",
    "descriptor_position",
    "descriptor_positions",
    "insert_all",
    "insert_entry",
    "insert_one",
    "merge_row",
    "qd_score",
    "select_filled_cell",
    "swarm_map",
    "tie_mode_code",
    "tiebreak",
    "token_ratio",
]

EMPTY = -1.0
"""Fitness of an empty cell, as in the authors' code (authors-code §11). Real fitness is a token count >= 0."""

N_BINS = 15
"""Intervals per feature dimension, ``gEDQDNbOfIntervals`` (authors-code §1): 15 x 15 = 225 cells."""

BIN_SCALE_AUTHORS = N_BINS - 0.5
"""The authors' feature scale N - 0.5 = 14.5 (authors-code §10, quirk Q19). The paper's reading is N = 15."""

TIE_MISSCALED = 0
"""Tie-break as the authors' code computes it: distance to the nearest multiple of 1/14 (Q3)."""
TIE_CELL_CENTRE = 1
"""Tie-break as the paper says: distance to the cell centre floor(p) + 0.5 (Q3)."""
TIE_BREAK_MODES: dict[str, int] = {"misscaled": TIE_MISSCALED, "cell_centre": TIE_CELL_CENTRE}
"""Config name of the ``tie_break`` switch (Q3) -> the integer code the kernels take."""

FIELDS: tuple[str, ...] = ("fitness", "position", "genome", "sigma", "robot", "birth")
"""The fields of :class:`LocalMaps`, in the order the kernels take them."""

def tie_mode_code(name: str) -> int:
    """Return the kernel code of a ``tie_break`` config value (quirk Q3).

    Raises:
        ValueError: ``name`` is not a key of :data:`TIE_BREAK_MODES`.
    """
    if name not in TIE_BREAK_MODES:
        raise ValueError(f"tie_break must be one of {sorted(TIE_BREAK_MODES)}, got {name!r}")
    return TIE_BREAK_MODES[name]


# --------------------------------------------------------------------------------------------------
# Storage
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LocalMaps:
    """Every robot's LocalMap; ``[r, i, j]`` is robot r's elite in cell (i, j) (authors-code §10-11).

    Shapes use R = number of maps (robots), B = bins per dimension, G = genome length. An empty cell
    has ``fitness == EMPTY``; its other fields hold the fill values of :meth:`empty` (position 0,
    genome 0, sigma 0, robot -1, birth -1) and mean nothing. A whole entry (all six fields) is
    always written together.

    Attributes:
        fitness: (R, B, B) float32, the fitness recorded by the robot that ran the genome.
        position: (R, B, B, 2) float64, the scaled features (p0, p1) in [0, bin_scale], in double as the
            authors store them (authors-code §10.3): the cell and the tie-break are taken from this double.
        genome: (R, B, B, G) float32.
        sigma: (R, B, B) float32, the mutation step size that travels with the genome (authors-code §14).
        robot: (R, B, B) int32, id of the robot that ran the genome.
        birth: (R, B, B) int32, birth iteration of that genome (with ``robot``, the authors' id pair).
    """

    fitness: np.ndarray
    position: np.ndarray
    genome: np.ndarray
    sigma: np.ndarray
    robot: np.ndarray
    birth: np.ndarray

    def __post_init__(self) -> None:
        """Check dtypes and that every field shares the leading (R, B, B) axes."""
        expected = {"fitness": np.float32, "position": np.float64, "genome": np.float32,
                    "sigma": np.float32, "robot": np.int32, "birth": np.int32}
        for name, dtype in expected.items():
            arr = getattr(self, name)
            if not isinstance(arr, np.ndarray) or arr.dtype != dtype:
                got = arr.dtype if isinstance(arr, np.ndarray) else type(arr).__name__
                raise TypeError(f"LocalMaps.{name} must be a {np.dtype(dtype)} ndarray, got {got}")
        if self.fitness.ndim != 3 or self.fitness.shape[1] != self.fitness.shape[2]:
            raise ValueError(f"LocalMaps.fitness must have shape (R, B, B), got {self.fitness.shape}")
        r, b, _ = self.fitness.shape
        shapes = {"position": (r, b, b, 2), "sigma": (r, b, b), "robot": (r, b, b), "birth": (r, b, b)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"LocalMaps.{name} must have shape {shape}, got {getattr(self, name).shape}")
        if self.genome.ndim != 4 or self.genome.shape[:3] != (r, b, b):
            raise ValueError(f"LocalMaps.genome must have shape ({r}, {b}, {b}, G), got {self.genome.shape}")

    @classmethod
    def empty(cls, n_robots: int, n_weights: int, n_bins: int = N_BINS) -> LocalMaps:
        """Return ``n_robots`` empty maps of ``n_bins`` x ``n_bins`` cells (authors-code §9: all start empty).

        A single map (MemoryMap, merged map, swarm-map) is ``LocalMaps.empty(1, n_weights)``.

        Raises:
            ValueError: ``n_robots`` < 1, ``n_weights`` < 0 or ``n_bins`` < 1.
        """
        if n_robots < 1:
            raise ValueError(f"n_robots must be >= 1, got {n_robots}")
        if n_weights < 0:
            raise ValueError(f"n_weights must be >= 0, got {n_weights}")
        if n_bins < 1:
            raise ValueError(f"n_bins must be >= 1, got {n_bins}")
        cells = (n_robots, n_bins, n_bins)
        return cls(
            fitness=np.full(cells, EMPTY, dtype=np.float32),
            position=np.zeros((*cells, 2), dtype=np.float64),
            genome=np.zeros((*cells, n_weights), dtype=np.float32),
            sigma=np.zeros(cells, dtype=np.float32),
            robot=np.full(cells, -1, dtype=np.int32),
            birth=np.full(cells, -1, dtype=np.int32),
        )

    @classmethod
    def from_dict(cls, data: dict[str, np.ndarray]) -> LocalMaps:
        """Rebuild from :meth:`as_dict` output (e.g. a loaded ``.npz``); extra keys are ignored.

        Raises:
            KeyError: a field of :data:`FIELDS` is missing.
        """
        missing = [name for name in FIELDS if name not in data]
        if missing:
            raise KeyError(f"LocalMaps fields missing: {missing}; expected all of {list(FIELDS)}")
        return cls(**{name: np.asarray(data[name]) for name in FIELDS})

    @property
    def n_robots(self) -> int:
        """Number of maps R."""
        return self.fitness.shape[0]

    @property
    def n_bins(self) -> int:
        """Bins per dimension B."""
        return self.fitness.shape[1]

    @property
    def n_weights(self) -> int:
        """Genome length G."""
        return self.genome.shape[3]

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The six field arrays in :data:`FIELDS` order, to unpack into the kernels."""
        return (self.fitness, self.position, self.genome, self.sigma, self.robot, self.birth)

    def as_dict(self) -> dict[str, np.ndarray]:
        """Field name -> array, so that saving iterates over the fields and cannot miss one."""
        return dict(zip(FIELDS, self.arrays(), strict=True))

    def copy(self) -> LocalMaps:
        """Deep copy (a merge copies whole entries; received maps are read live, authors-code §8)."""
        return LocalMaps(*(a.copy() for a in self.arrays()))

    def row(self, r: int) -> LocalMaps:
        """Robot ``r``'s map as a one-row :class:`LocalMaps` *view*: writes go to ``self``.

        Raises:
            IndexError: ``r`` is outside ``[0, n_robots)``.
        """
        _check_row(r, self.n_robots, "r")
        return LocalMaps(*(a[r : r + 1] for a in self.arrays()))


def _check_row(r: int, n: int, name: str) -> None:
    if not 0 <= r < n:
        raise IndexError(f"{name} must be in [0, {n}), got {r}")


# --------------------------------------------------------------------------------------------------
# Behaviour descriptor and binning (authors-code §10)
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def token_ratio(n0: int, n1: int, ratio_when_no_tokens: float = 0.5) -> float:
    """Feature 0: fraction of group-0 tokens, n0 / (n0 + n1) (authors-code §10.1, quirks Q20, Q21).

    The authors' code tests n1 first, so n0 = 0 < n1 gives 0, and n0 > 0 = n1 gives 1. No token at
    all gives ``ratio_when_no_tokens`` (0.5, i.e. bin 7 under either scale).
    """
    if n1 > 0:
        return n0 / (n0 + n1)
    if n0 > 0:
        return 1.0
    return ratio_when_no_tokens


@njit(cache=True)
def _descriptor_position(n0, n1, max_dist, norm, bin_scale, n_bins, ratio_when_no_tokens):
    p0 = bin_scale * token_ratio(n0, n1, ratio_when_no_tokens)
    p1 = 0.0
    if max_dist > 0:
        p1 = max_dist / norm * bin_scale
        if p1 < 0.0:
            p1 = 0.0
        if bin_scale < n_bins:
            # authors (authors-code §10.2): anything above the last bin's lower edge goes to 14.5
            if p1 > n_bins - 1:
                p1 = bin_scale
        elif p1 > bin_scale:
            # paper scale (Q19): d/D > 1 is clamped to 1, the top edge of the last bin
            p1 = bin_scale
    return p0, p1


def _check_descriptor_args(bin_scale: float, n_bins: int, ratio_when_no_tokens: float) -> None:
    if bin_scale not in (n_bins - 0.5, float(n_bins)):
        raise ValueError(
            f"bin_scale must be n_bins - 0.5 = {n_bins - 0.5} (authors) or n_bins = {float(n_bins)} "
            f"(paper), got {bin_scale}"
        )
    if not 0.0 <= ratio_when_no_tokens <= 1.0:
        raise ValueError(f"ratio_when_no_tokens must be in [0, 1], got {ratio_when_no_tokens}")


def descriptor_position(
    n0: int,
    n1: int,
    max_dist: float,
    norm: float,
    bin_scale: float = BIN_SCALE_AUTHORS,
    n_bins: int = N_BINS,
    ratio_when_no_tokens: float = 0.5,
) -> tuple[float, float]:
    """Scaled behaviour features (p0, p1) of one lifetime, as stored in a map entry (authors-code §10).

    p0 = bin_scale x token ratio. For the distance, the authors' code (``bin_scale`` = 14.5) does:
    d > 0: p1 = d / D x 14.5, p1 < 0 -> 0, p1 > 14 -> 14.5; d = 0: p1 = 0. So bin 14 of both
    features is half width, and every p1 in (14, 14.5] is moved to 14.5, which matters only to the
    tie-break (Q19). The paper's reading (``bin_scale`` = 15, 15 equal bins) instead clamps d/D to 1,
    i.e. p1 to at most 15, and keeps the coordinate otherwise; :func:`cell_of` puts 15 into bin 14.

    Args:
        n0, n1: tokens of group 0 and group 1 collected in the lifetime.
        max_dist: maximum (integer) distance from the start point (authors-code §10.2, Q32).
        norm: the normaliser D = |P - c| + radius (> 0; Q1, Q2).
        bin_scale: 14.5 (authors, default) or 15 (paper), quirk Q19.
        n_bins: bins per dimension.
        ratio_when_no_tokens: feature 0 when n0 = n1 = 0 (Q20).

    Returns:
        (p0, p1), each in [0, bin_scale], as float64.

    Raises:
        ValueError: ``bin_scale`` is neither n_bins - 0.5 nor n_bins, ``ratio_when_no_tokens`` is
            outside [0, 1], or ``norm`` <= 0.
    """
    _check_descriptor_args(bin_scale, n_bins, ratio_when_no_tokens)
    if not norm > 0:
        raise ValueError(f"norm must be > 0, got {norm}")
    p0, p1 = _descriptor_position(
        int(n0), int(n1), float(max_dist), float(norm), float(bin_scale), int(n_bins),
        float(ratio_when_no_tokens),
    )
    return float(p0), float(p1)


@njit(cache=True)
def _descriptor_positions(n0, n1, max_dist, norm, bin_scale, n_bins, ratio_when_no_tokens, out):
    for r in range(n0.shape[0]):
        p0, p1 = _descriptor_position(n0[r], n1[r], max_dist[r], norm[r], bin_scale, n_bins,
                                      ratio_when_no_tokens)
        out[r, 0] = p0
        out[r, 1] = p1


def descriptor_positions(
    n0: np.ndarray,
    n1: np.ndarray,
    max_dist: np.ndarray,
    norm: np.ndarray,
    bin_scale: float = BIN_SCALE_AUTHORS,
    n_bins: int = N_BINS,
    ratio_when_no_tokens: float = 0.5,
) -> np.ndarray:
    """Batched :func:`descriptor_position` for all robots: (R,) arrays -> (R, 2) float64.

    Raises:
        ValueError: the inputs are not four 1-D arrays of one length, any ``norm`` <= 0, or as
            :func:`descriptor_position`.
    """
    _check_descriptor_args(bin_scale, n_bins, ratio_when_no_tokens)
    args = [np.asarray(a) for a in (n0, n1, max_dist, norm)]
    n = args[0].shape
    for name, a in zip(("n0", "n1", "max_dist", "norm"), args, strict=True):
        if a.ndim != 1 or a.shape != n:
            raise ValueError(f"{name} must have shape (n_robots,) = {n}, got {a.shape}")
    if not np.all(args[3] > 0):
        raise ValueError(f"norm must be > 0 everywhere, got min {args[3].min()}")
    out = np.empty((n[0], 2), dtype=np.float64)
    _descriptor_positions(
        args[0].astype(np.int64), args[1].astype(np.int64), args[2].astype(np.float64),
        args[3].astype(np.float64), float(bin_scale), int(n_bins), float(ratio_when_no_tokens), out,
    )
    return out


@njit(cache=True)
def cell_of(p0: float, p1: float, n_bins: int = N_BINS) -> tuple[int, int]:
    """Cell (i, j) = (floor(p0), floor(p1)), each clamped to [0, n_bins - 1] (authors-code §10.3, Q19).

    The clamp matters only under the paper's 15-scale, where p = 15 (ratio 1, or d/D >= 1) goes
    to bin 14; under the authors' 14.5-scale floor already gives at most 14.
    """
    i = min(max(math.floor(p0), 0), n_bins - 1)
    j = min(max(math.floor(p1), 0), n_bins - 1)
    return i, j


@njit(cache=True)
def _cells_of(position, n_bins, out):
    for r in range(position.shape[0]):
        # the cell of the double position, as insert_entry computes it (authors-code §10.3)
        out[r, 0], out[r, 1] = cell_of(position[r, 0], position[r, 1], n_bins)


def cells_of(position: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """Batched :func:`cell_of` of (R, 2) float64 positions, as the insert bins them: (R, 2) int64."""
    position = np.asarray(position, dtype=np.float64)
    if position.ndim != 2 or position.shape[1] != 2:
        raise ValueError(f"position must have shape (n_robots, 2), got {position.shape}")
    out = np.empty(position.shape, dtype=np.int64)
    _cells_of(position, int(n_bins), out)
    return out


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
# Insert (authors-code §11)
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def insert_entry(
    fitness: np.ndarray, position: np.ndarray, genome: np.ndarray, sigma: np.ndarray, robot: np.ndarray,
    birth: np.ndarray, r: int, f: float, p0: float, p1: float, g: np.ndarray, s: float, rid: int, bd: int,
    eps: float, tie_mode: int,
) -> bool:
    """Numba kernel: insert one candidate into row ``r`` of the maps (authors-code §11, quirks Q3, Q4).

    Arguments are the six field arrays (:data:`FIELDS` order), the row, then the candidate's
    fitness, position (p0, p1), genome (G,), sigma, robot id and birth iteration, then epsilon and
    the tie-break code. The candidate's fitness is rounded to float32 as stored (exact: it is a token
    count); its position stays double, as the authors store it, and its cell is ``cell_of`` of that
    double (authors-code §10.3; only the tie-break mixes in single precision). With occupant fitness g it
    is stored if the cell is empty, or f - g > eps, or |f - g| <= eps and its tie-break value is
    strictly smaller. With eps = 1 and integer fitness, g - 1 can replace g (Q4).

    Returns:
        True if the candidate was stored (all six fields of the cell written).
    """
    n_bins = fitness.shape[1]
    f32 = np.float32(f)
    q0 = np.float64(p0)
    q1 = np.float64(p1)
    i, j = cell_of(q0, q1, n_bins)
    old = fitness[r, i, j]
    store = False
    if old == EMPTY:
        store = True
    else:
        diff = np.float64(f32) - np.float64(old)
        if diff > eps:
            store = True
        elif abs(diff) <= eps:
            store = tiebreak(q0, q1, tie_mode, n_bins) < tiebreak(
                position[r, i, j, 0], position[r, i, j, 1], tie_mode, n_bins
            )
    if store:
        fitness[r, i, j] = f32
        position[r, i, j, 0] = q0
        position[r, i, j, 1] = q1
        genome[r, i, j, :] = g
        sigma[r, i, j] = s
        robot[r, i, j] = rid
        birth[r, i, j] = bd
    return store


def insert_one(
    maps: LocalMaps,
    r: int,
    fitness: float,
    position: tuple[float, float],
    genome: np.ndarray,
    sigma: float,
    robot: int,
    birth: int,
    eps: float = 1.0,
    tie_mode: int = TIE_MISSCALED,
) -> bool:
    """Insert one candidate into robot ``r``'s LocalMap; readable twin of :func:`insert_entry`.

    The authors' rule (authors-code §11): store if the cell is empty, or f - g > eps, or |f - g| <= eps
    and tiebreak(new) < tiebreak(old), strictly. eps = ``gEDQDFitEpsilon`` = 1 lets fitness g - 1
    replace g (quirk Q4); eps = 0 with ``TIE_CELL_CENTRE`` is the paper's rule.

    Args:
        maps: all LocalMaps; only row ``r`` is written.
        r: map row in ``[0, maps.n_robots)``.
        fitness: the candidate's fitness (>= 0), stored as float32.
        position: scaled features (p0, p1) from :func:`descriptor_position`, stored and binned as float64.
        genome: (G,) weights; sigma, robot, birth: the rest of the entry.
        eps: insert epsilon (>= 0), quirk Q4.
        tie_mode: ``TIE_MISSCALED`` or ``TIE_CELL_CENTRE``, quirk Q3.

    Returns:
        True if the candidate was stored.

    Raises:
        IndexError: ``r`` is outside ``[0, n_robots)``.
        ValueError: ``fitness`` < 0, ``eps`` < 0, ``tie_mode`` unknown or ``genome`` of wrong length.
    """
    _check_row(r, maps.n_robots, "r")
    _check_insert_args(eps, tie_mode)
    if not fitness >= 0:
        raise ValueError(f"fitness must be >= 0 (EMPTY = {EMPTY} marks an empty cell), got {fitness}")
    genome = np.asarray(genome)
    if genome.shape != (maps.n_weights,):
        raise ValueError(f"genome must have shape (n_weights,) = ({maps.n_weights},), got {genome.shape}")

    new_f = np.float32(fitness)
    new_p = float(position[0]), float(position[1])      # double, as stored (authors-code §10.3)
    cell = (r, *cell_of(new_p[0], new_p[1], maps.n_bins))
    old_f = maps.fitness[cell]
    old_p = maps.position[cell]
    diff = float(new_f) - float(old_f)
    store = (
        old_f == EMPTY
        or diff > eps
        or (abs(diff) <= eps
            and tiebreak(new_p[0], new_p[1], tie_mode, maps.n_bins)
            < tiebreak(old_p[0], old_p[1], tie_mode, maps.n_bins))
    )
    if store:
        maps.fitness[cell] = new_f
        maps.position[cell] = new_p
        maps.genome[cell] = genome
        maps.sigma[cell] = sigma
        maps.robot[cell] = robot
        maps.birth[cell] = birth
    return bool(store)


def _check_insert_args(eps: float, tie_mode: int) -> None:
    if not eps >= 0:
        raise ValueError(f"eps must be >= 0, got {eps}")
    if tie_mode not in TIE_BREAK_MODES.values():
        raise ValueError(f"tie_mode must be one of {sorted(TIE_BREAK_MODES.values())}, got {tie_mode}")


@njit(cache=True)
def _insert_all(fitness, position, genome, sigma, robot, birth,
                c_fit, c_pos, c_genome, c_sigma, c_robot, c_birth, mask, eps, tie_mode, stored):
    for r in range(fitness.shape[0]):
        if mask[r]:
            stored[r] = insert_entry(fitness, position, genome, sigma, robot, birth, r,
                                     c_fit[r], c_pos[r, 0], c_pos[r, 1], c_genome[r], c_sigma[r],
                                     c_robot[r], c_birth[r], eps, tie_mode)


def insert_all(
    maps: LocalMaps,
    fitness: np.ndarray,
    position: np.ndarray,
    genome: np.ndarray,
    sigma: np.ndarray,
    robot: np.ndarray,
    birth: np.ndarray,
    eps: float = 1.0,
    tie_mode: int = TIE_MISSCALED,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Insert robot r's candidate into robot r's own LocalMap, for every r (authors-code §9 step 3, §11).

    The boundary insert of every robot, run by one Numba kernel (:func:`insert_entry` per row).
    Rows are independent, so the order does not matter.

    Args:
        maps: all LocalMaps (R rows); written in place.
        fitness: (R,) fitness >= 0; position: (R, 2) scaled features; genome: (R, G);
            sigma, robot, birth: (R,).
        eps, tie_mode: as :func:`insert_one` (quirks Q4, Q3).
        mask: (R,) bool, robots that insert; None = all. False rows are skipped, e.g. inactive
            robots when ``inactive_insert_into_localmap`` is false (Q9).

    Returns:
        (R,) bool, True where the candidate was stored.

    Raises:
        ValueError: an argument has the wrong shape, a fitness is < 0, ``eps`` < 0 or ``tie_mode``
            is unknown.
    """
    _check_insert_args(eps, tie_mode)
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
    stored = np.zeros(n, dtype=np.bool_)
    _insert_all(*maps.arrays(), arrays["fitness"], arrays["position"], arrays["genome"], arrays["sigma"],
                arrays["robot"], arrays["birth"], arrays["mask"], float(eps), int(tie_mode), stored)
    return stored


# --------------------------------------------------------------------------------------------------
# Merge (authors-code §12)
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def merge_row(
    dst_fitness: np.ndarray, dst_position: np.ndarray, dst_genome: np.ndarray, dst_sigma: np.ndarray,
    dst_robot: np.ndarray, dst_birth: np.ndarray, dst_r: int,
    src_fitness: np.ndarray, src_position: np.ndarray, src_genome: np.ndarray, src_sigma: np.ndarray,
    src_robot: np.ndarray, src_birth: np.ndarray, src_r: int,
    fit_eps: float = 0.0, tie_break: bool = True, tie_mode: int = TIE_MISSCALED,
) -> int:
    """Numba kernel: merge source row ``src_r`` into target row ``dst_r``, cell by cell (authors-code §12).

    A filled source cell replaces the target cell if the target is empty or ranks below it. With
    diff = source fitness - target fitness, the target ranks below if diff > ``fit_eps``, or if
    ``tie_break`` and |diff| <= ``fit_eps`` and tiebreak(target) > tiebreak(source), strictly.

    The authors' code is ``fit_eps`` = 0, ``tie_break`` = True: a strict fitness comparison and the
    mis-scaled tie-break on exact ties only (quirk Q5). The paper's reading is ``fit_eps`` = 0,
    ``tie_break`` = False: strictly higher fitness only, a tie keeps the target. With ``fit_eps`` > 0
    the rule is the insert rule of authors-code §11 (not the authors' merge): a source up to ``fit_eps`` worse can
    win the tie-break, and without ``tie_break`` a source must be more than ``fit_eps`` better.

    The whole entry is copied and fitness is not re-evaluated. An empty source cell is never
    copied; on a full tie (equal fitness and tie-break) the target is kept, so merging maps in turn
    keeps the one merged first. Source and target may be the same arrays.

    Returns:
        Number of target cells that changed.
    """
    n_bins = dst_fitness.shape[1]
    changed = 0
    for i in range(n_bins):
        for j in range(n_bins):
            sf = src_fitness[src_r, i, j]
            df = dst_fitness[dst_r, i, j]
            if sf == EMPTY or (df != EMPTY and np.float64(sf) < np.float64(df) - fit_eps):
                continue  # cannot win; decided without the tie-break (most cells of converged maps)
            take = df == EMPTY
            if not take:
                diff = np.float64(sf) - np.float64(df)
                if diff > fit_eps:
                    take = True
                elif tie_break and abs(diff) <= fit_eps and (
                        dst_position[dst_r, i, j, 0] != src_position[src_r, i, j, 0]
                        or dst_position[dst_r, i, j, 1] != src_position[src_r, i, j, 1]):
                    # equal positions have equal tie-break values, and a full tie keeps the target: the
                    # check only saves time where maps share entries (M2, M3 copies)
                    take = tiebreak(dst_position[dst_r, i, j, 0], dst_position[dst_r, i, j, 1],
                                    tie_mode, n_bins) > tiebreak(
                        src_position[src_r, i, j, 0], src_position[src_r, i, j, 1], tie_mode, n_bins)
            if take:
                dst_fitness[dst_r, i, j] = sf
                dst_position[dst_r, i, j, 0] = src_position[src_r, i, j, 0]
                dst_position[dst_r, i, j, 1] = src_position[src_r, i, j, 1]
                dst_genome[dst_r, i, j, :] = src_genome[src_r, i, j, :]
                dst_sigma[dst_r, i, j] = src_sigma[src_r, i, j]
                dst_robot[dst_r, i, j] = src_robot[src_r, i, j]
                dst_birth[dst_r, i, j] = src_birth[src_r, i, j]
                changed += 1
    return changed


def swarm_map(
    maps: LocalMaps, fit_eps: float = 0.0, tie_break: bool = True, tie_mode: int = TIE_MISSCALED
) -> LocalMaps:
    """The swarm-map: all robots' LocalMaps merged into one empty map in ascending robot order.

    Uses the merge rule of authors-code §12 (defaults: the authors' ranking, Q5), so on a full tie the
    lowest robot id's entry is kept.

    Returns:
        A new one-row :class:`LocalMaps`.

    Raises:
        ValueError: ``fit_eps`` < 0 or ``tie_mode`` unknown.
    """
    _check_insert_args(fit_eps, tie_mode)
    out = LocalMaps.empty(1, maps.n_weights, maps.n_bins)
    dst, src = out.arrays(), maps.arrays()
    for r in range(maps.n_robots):
        merge_row(*dst, 0, *src, r, float(fit_eps), bool(tie_break), int(tie_mode))
    return out


def n_occupied(cells: np.ndarray, mask: np.ndarray, n_bins: int = N_BINS) -> int:
    """Number of distinct cells among the rows of ``cells`` (R, 2) where ``mask`` is True.

    The core of the paper's n_occ (edqd.analysis.n_occ validates and calls this; the run's history
    calls it directly, so that the simulations depend on no analysis code).
    """
    used = np.asarray(cells)[np.asarray(mask, dtype=bool)]
    return int(np.unique(used[:, 0] * n_bins + used[:, 1]).size)


def coverage(fitness: np.ndarray) -> int | np.ndarray:
    """Number of filled cells of a (B, B) map, or per map of a (..., B, B) stack (n_occ)."""
    fitness = np.asarray(fitness)
    n = np.count_nonzero(fitness != EMPTY, axis=(-2, -1))
    return int(n) if fitness.ndim == 2 else n


def qd_score(fitness: np.ndarray) -> float | np.ndarray:
    """Sum of fitness over the filled cells of a (B, B) map, or per map of a (..., B, B) stack."""
    fitness = np.asarray(fitness)
    s = np.where(fitness != EMPTY, fitness.astype(np.float64), 0.0).sum(axis=(-2, -1))
    return float(s) if fitness.ndim == 2 else s


# --------------------------------------------------------------------------------------------------
# Selection (authors-code §13.2)
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def select_filled_cell(fitness_row: np.ndarray, rng: np.random.Generator) -> tuple[int, int]:
    """Numba kernel: a cell drawn uniformly among the filled cells of one (B, B) map (authors-code §13.2).

    As the authors' code: i = trunc(U x B), then j = trunc(U x B), two ``rng.random()`` draws,
    repeated until the cell is filled (rejection sampling, uniform over filled cells). The map is
    scanned first, so an empty map returns (-1, -1) without drawing instead of looping forever.

    Args:
        fitness_row: (B, B) fitness of one map, e.g. ``maps.fitness[r]``.
        rng: a ``numpy.random.Generator``; advanced in place.

    Returns:
        (i, j), or (-1, -1) if no cell is filled.
    """
    n_bins = fitness_row.shape[0]
    filled = False
    for i in range(n_bins):
        for j in range(n_bins):
            if fitness_row[i, j] != EMPTY:
                filled = True
    if not filled:
        return -1, -1
    while True:
        i = min(int(rng.random() * n_bins), n_bins - 1)
        j = min(int(rng.random() * n_bins), n_bins - 1)
        if fitness_row[i, j] != EMPTY:
            return i, j
