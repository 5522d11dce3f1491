"""Map storage: every robot's LocalMap as one structure of arrays, and its compact checkpoint form.

One concept, one home: every robot's LocalMap is a row of one :class:`LocalMaps`, the cell of an entry is
always ``cell_of(position)``, and a cell is empty exactly when its fitness is :data:`EMPTY`. A single map
(a MemoryMap, the merged map of EDQD-M1, the swarm-map) is a :class:`LocalMaps` with one row. The maps
carry their :class:`~edqd.maps.EliteRule`, fixed when they are made.

The Numba kernels take the six field arrays grouped in one :class:`MapArrays` (as the simulator's kernels take
theirs in named tuples), so a caller writes ``insert_entry(maps.arrays(), r, candidate, rule)`` and
``merge_row(dst.arrays(), i, src.arrays(), j, rule, work)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd.maps._descriptor import N_BINS
from edqd.maps._rule import AUTHORS_RULE, EliteRule

__all__ = ["EMPTY", "FIELDS", "LocalMaps", "MapArrays"]

EMPTY = -1.0
"""Fitness of an empty cell, as in the authors' code (authors-code §11). Real fitness is a token count >= 0."""



class MapArrays(NamedTuple):
    """The six field arrays of some maps, as the Numba kernels take them (:meth:`LocalMaps.arrays`).

    Numba passes a named tuple as a struct of its fields, so ``maps.fitness`` in a kernel costs what a separate
    array argument did. Shapes and dtypes are :class:`LocalMaps`'.
    """

    fitness: np.ndarray
    position: np.ndarray
    genome: np.ndarray
    sigma: np.ndarray
    robot: np.ndarray
    birth: np.ndarray


FIELDS: tuple[str, ...] = MapArrays._fields
"""The fields of :class:`LocalMaps`, in the order of :class:`MapArrays`."""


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
        rule: the elite rule every insert into and merge of these maps applies (not a stored array).
    """

    fitness: np.ndarray
    position: np.ndarray
    genome: np.ndarray
    sigma: np.ndarray
    robot: np.ndarray
    birth: np.ndarray
    rule: EliteRule = field(default=AUTHORS_RULE)

    def __post_init__(self) -> None:
        """Check dtypes, C-contiguity and that every field shares the leading (R, B, B) axes."""
        expected = {"fitness": np.float32, "position": np.float64, "genome": np.float32,
                    "sigma": np.float32, "robot": np.int32, "birth": np.int32}
        for name, dtype in expected.items():
            arr = getattr(self, name)
            if not isinstance(arr, np.ndarray) or arr.dtype != dtype:
                got = arr.dtype if isinstance(arr, np.ndarray) else type(arr).__name__
                raise TypeError(f"LocalMaps.{name} must be a {np.dtype(dtype)} ndarray, got {got}")
            if not arr.flags.c_contiguous:  # the merge kernel reads a row's cells as one flat run
                raise ValueError(f"LocalMaps.{name} must be C-contiguous (np.ascontiguousarray), got strides "
                                 f"{arr.strides}")
        if self.fitness.ndim != 3 or self.fitness.shape[1] != self.fitness.shape[2]:
            raise ValueError(f"LocalMaps.fitness must have shape (R, B, B), got {self.fitness.shape}")
        r, b, _ = self.fitness.shape
        shapes = {"position": (r, b, b, 2), "sigma": (r, b, b), "robot": (r, b, b), "birth": (r, b, b)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"LocalMaps.{name} must have shape {shape}, got {getattr(self, name).shape}")
        if self.genome.ndim != 4 or self.genome.shape[:3] != (r, b, b):
            raise ValueError(f"LocalMaps.genome must have shape ({r}, {b}, {b}, G), got {self.genome.shape}")
        if not isinstance(self.rule, EliteRule):
            raise TypeError(f"LocalMaps.rule must be an EliteRule, got {type(self.rule).__name__}")

    @classmethod
    def empty(cls, n_robots: int, n_weights: int, n_bins: int = N_BINS, rule: EliteRule = AUTHORS_RULE) -> LocalMaps:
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
            rule=rule,
        )

    @classmethod
    def from_dict(cls, data: dict[str, np.ndarray], rule: EliteRule = AUTHORS_RULE) -> LocalMaps:
        """Rebuild from :meth:`as_dict` output (e.g. a loaded ``.npz``); extra keys are ignored.

        Raises:
            KeyError: a field of :data:`FIELDS` is missing.
        """
        missing = [name for name in FIELDS if name not in data]
        if missing:
            raise KeyError(f"LocalMaps fields missing: {missing}; expected all of {list(FIELDS)}")
        return cls(**{name: np.asarray(data[name]) for name in FIELDS}, rule=rule)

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

    def arrays(self) -> MapArrays:
        """The six field arrays (not copies), grouped as the kernels take them."""
        return MapArrays(self.fitness, self.position, self.genome, self.sigma, self.robot, self.birth)

    def as_dict(self) -> dict[str, np.ndarray]:
        """Field name -> array, so that saving iterates over the fields and cannot miss one."""
        return dict(zip(FIELDS, self.arrays(), strict=True))

    def copy(self) -> LocalMaps:
        """Deep copy (a merge copies whole entries; received maps are read live, authors-code §8)."""
        return LocalMaps(*(a.copy() for a in self.arrays()), rule=self.rule)

    def row(self, r: int) -> LocalMaps:
        """Robot ``r``'s map as a one-row :class:`LocalMaps` *view*: writes go to ``self``.

        Raises:
            IndexError: ``r`` is outside ``[0, n_robots)``.
        """
        check_row(r, self.n_robots, "r")
        return LocalMaps(*(a[r : r + 1] for a in self.arrays()), rule=self.rule)

    # ------------------------------------------------------------------ the checkpoint form
    def compact(self) -> dict[str, np.ndarray]:
        """These maps with each distinct entry of their filled cells stored once (empty cells: defaults).

        Map entries spread by copying: in EDQD-M3 after 150 generations 44,800 filled cells hold 230
        distinct entries. Each filled cell's fields other than fitness, as 32-bit words (the float64
        position is two words per coordinate), form one row; the distinct rows are kept with an index per
        filled cell, exactly (bit patterns, not values). :meth:`load_compact` is the inverse.
        """
        flat = np.flatnonzero(self.fitness != EMPTY)  # the filled cells, in C order (as a boolean mask picks)
        n = flat.shape[0]
        fields = [arr.reshape(-1, *arr.shape[3:]) for name, arr in self.as_dict().items() if name != "fitness"]
        widths = [int(np.prod(arr.shape[1:], dtype=np.int64)) * arr.itemsize // 4 for arr in fields]
        width = sum(widths)
        words = [arr.reshape(arr.shape[0], -1).view(np.uint32) for arr in fields]  # (cells, words) per field

        def rows_of(cells: np.ndarray) -> np.ndarray:
            """The rows of these filled cells, written column block by block straight from the fields.

            Not ``rows[:, k:k + w] = arr[cells]``: that gather is a temporary as large as the genome block
            (docs/performance.md gives its size), on top of the rows themselves.
            """
            rows = np.empty((cells.shape[0], width), np.uint32)
            k = 0
            for wv, w in zip(words, widths, strict=True):
                _gather_words(rows, k, cells, wv)
                k += w
            return rows

        # Distinct rows by a 64-bit hash (fast), checked exactly; a collision falls back to sorting the rows.
        # The hash is a sum mod 2^64 over the columns. Both passes read the fields' words in place (Numba, one
        # field at a time), without the (n, width) rows, whose size and time at the paper's size
        # docs/performance.md records.
        mult = (np.arange(1, width + 1, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)) | np.uint64(1)
        h = np.zeros(n, np.uint64)
        k = 0
        for wv, w in zip(words, widths, strict=True):
            _add_word_hash(h, flat, wv, mult[k:k + w])
            k += w
        _, first, index = np.unique(h, return_index=True, return_inverse=True)
        index = index.reshape(-1)
        entries = rows_of(flat[first])
        rep = flat[first][index]  # each filled cell's representative
        if not all(_same_words(flat, rep, wv) for wv in words):
            entries, index = np.unique(rows_of(flat), axis=0, return_inverse=True)
        return {"fitness": self.fitness.copy(), "entries": entries, "index": index.reshape(-1).astype(np.int32)}

    def load_compact(self, d: dict[str, np.ndarray]) -> None:
        """Fill these maps in place from :meth:`compact` output.

        Raises:
            ValueError: its rows are not this layout's width (e.g. a checkpoint of float32 positions).
        """
        fields = [(name, arr) for name, arr in self.as_dict().items() if name != "fitness"]
        words = [int(np.prod(arr.shape[3:], dtype=np.int64)) * arr.itemsize // 4 for _, arr in fields]
        if d["entries"].shape[1] != sum(words):
            raise ValueError(f"a checkpoint's map entries have {d['entries'].shape[1]} 32-bit words, this version's "
                             f"{sum(words)} (a checkpoint of an edqd that stored positions in float32?): remove it to "
                             f"run again from generation 0")
        filled = d["fitness"] != EMPTY
        self.fitness[...] = d["fitness"]
        cells = np.flatnonzero(filled)  # C order, as the boolean mask of compact picked them
        index = np.ascontiguousarray(d["index"], dtype=np.int64)
        entries = np.ascontiguousarray(d["entries"])
        k = 0
        for (_, arr), width in zip(fields, words, strict=True):  # each field's words, written in place
            _scatter_words(arr.reshape(arr.shape[0] * arr.shape[1] * arr.shape[2], -1).view(np.uint32), cells,
                           entries, index, k)
            k += width


@njit(cache=True)
def _add_word_hash(h, cells, words, mult):
    """h[k] += sum over w of words[cells[k], w] * mult[w], mod 2^64 (``LocalMaps.compact``'s hash, one field)."""
    for k in range(cells.shape[0]):
        c = cells[k]
        acc = np.uint64(0)
        for w in range(words.shape[1]):
            acc += np.uint64(words[c, w]) * mult[w]
        h[k] += acc


@njit(cache=True)
def _gather_words(rows, k, cells, words):
    """rows[i, k + w] = words[cells[i], w]: one field's words of these cells into their column block."""
    for i in range(cells.shape[0]):
        c = cells[i]
        for w in range(words.shape[1]):
            rows[i, k + w] = words[c, w]


@njit(cache=True)
def _scatter_words(words, cells, entries, index, k):
    """words[cells[i], w] = entries[index[i], k + w]: ``load_compact``'s inverse of :func:`_gather_words`."""
    for i in range(cells.shape[0]):
        c = cells[i]
        e = index[i]
        for w in range(words.shape[1]):
            words[c, w] = entries[e, k + w]


@njit(cache=True)
def _same_words(cells, rep, words):
    """Whether every cell's words equal those of its representative cell (``compact``'s exact check)."""
    for k in range(cells.shape[0]):
        a = cells[k]
        b = rep[k]
        diff = np.uint32(0)
        for w in range(words.shape[1]):  # no exit inside: the loop vectorises
            diff |= words[a, w] ^ words[b, w]
        if diff != 0:
            return False
    return True


def check_row(r: int, n: int, name: str) -> None:
    """IndexError naming ``name`` unless ``0 <= r < n`` (a map row)."""
    if not 0 <= r < n:
        raise IndexError(f"{name} must be in [0, {n}), got {r}")


def flat_cells(cells: np.ndarray, n_bins: int) -> np.ndarray:
    """The flat index ``i * n_bins + j`` of cells given as (..., 2) rows (ratio bin i, distance bin j).

    A (B, B) map is stored row-major, so this is the cell's index in ``map.reshape(-1)`` (run.npz's
    swarm-map, the library's ``cell`` column). The dtype is the cells' own.
    """
    c = np.asarray(cells)
    return c[..., 0] * n_bins + c[..., 1]


def cells_of_flat(flat: np.ndarray, n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """(ratio bins, distance bins) of flat cell indices, the inverse of :func:`flat_cells`."""
    f = np.asarray(flat)
    return f // n_bins, f % n_bins
