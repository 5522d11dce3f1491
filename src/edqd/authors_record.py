"""The paper's measurements as the authors' code makes them: the run-global elite map and the eog cells.

Issue 33 item 1. The authors' logs (authors-code §16.1, Q1, Q36) measure two things differently from our
defaults (docs/metrics.md):

- **The run-global elite map** (their ``bestmap_*`` files): the running cell-wise best, by the merge ranking
  of §12, over all robots' LocalMaps, updated in the world observer's post-step at iterations
  ``(L - 1) + (L + 1) k``, k >= 1 (L = lifetime, 800: 1600, 2401, 3202, ...; the update at 799 sees empty
  maps). The cycle of L + 1 iterations drifts against the generations: each generation holds at most one
  update, generations 0 and 1 none, and every (L + 1)-th after that none (L = 800: generations 802, 1603, ...).
  Our swarm-map is a snapshot of the final LocalMaps instead.
- **The eog cell** (their ``eog_*.csv`` ``cell_id``): each robot's cell from the counters as they stand in
  the pre-step of iteration ``L g + L - 1`` (before that iteration's agents collect or its controllers sample
  the distance), binned with the **start-position** normaliser; our n_occ bins the boundary insert's
  features with the end-position normaliser (Q1).

Which LocalMaps an update sees, in our generation loop (``edqd.run.Run``). The maps change only at a
boundary: in ``Run.collect_and_insert`` (every robot's insert) and in ``Run.select_and_vary`` (selection:
EDQD-M3 merges its MemoryMap into its LocalMap; the battery's deployment may write them); nothing in a
lifetime writes a LocalMap (the radio records contacts only). An update in generation g falls at offset
``(L - 1 + (L + 1) k) mod L`` of it; offset 0 is the boundary iteration's post-step, after its selection and
moves, and every later offset is within the lifetime. Either way it sees the LocalMaps as they stand after
generation g's whole boundary, so ``Run.select_and_vary`` ends with the update of its generation, if one
falls there. The run's end (``collect_and_insert`` of boundary ``generations``, no selection) stands for the
boundary of generation ``generations``: if an update falls in that generation, the elite map written at the
end (``elite_at_end``) includes it, seeing the final LocalMaps (the authors' update there would also see
that boundary's selection, which our run does not perform).

Files (written before run.npz, which marks a finished run): ``authors.npz`` (the elite map at the end, the
final generation's eog cells) and ``authors_history.csv`` (per generation: n_occ of the eog cells over
active robots, the iteration of the elite update in it and how many cells it changed). One record type,
:class:`AuthorsRecord`, one writer and one reader (:func:`read_authors`).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from edqd._io import RunFileError, atomic_write_bytes, load_npz, save_npz
from edqd.maps import EMPTY, FIELDS, EliteRule, LocalMaps, filled_cells, merge_all, n_occ

AUTHORS_FILE = "authors.npz"
AUTHORS_HISTORY_FILE = "authors_history.csv"
AUTHORS_HISTORY_COLUMNS = ("generation", "n_occ_eog", "elite_update_iteration", "elite_changed",
                           "elite_filled_cells")
"""Columns of authors_history.csv; an empty field is "none" (no update in that generation, or not recorded)."""

NONE = -1
"""In-memory value of an empty field of authors_history.csv."""


def elite_update_iteration(generation: int, lifetime: int) -> int:
    """The iteration of the authors' elite-map update that falls in ``generation``, or -1 (authors-code §16.1).

    Updates fall at ``(L - 1) + (L + 1) k`` for k >= 1 (L = ``lifetime``; 1600, 2401, ... for L = 800; the one
    at k = 0, iteration 799, sees every map empty and changes nothing). The authors' counter is compared with
    799 and cycles every 801 iterations at L = 800; for other lifetimes we take L - 1 and L + 1 (Choice).

    Raises:
        ValueError: ``generation`` < 0 or ``lifetime`` < 2.
    """
    if generation < 0 or lifetime < 2:
        raise ValueError(f"need generation >= 0 and lifetime >= 2, got {generation} and {lifetime}")
    lo, cycle = lifetime * generation, lifetime + 1
    k = max(1, -(-(lo - (lifetime - 1)) // cycle))  # the first update at or after the generation's first iteration
    it = lifetime - 1 + cycle * k
    return it if it < lo + lifetime else NONE


def eog_cells(tokens: np.ndarray, max_dist: np.ndarray, start: np.ndarray, descriptor: Any) -> np.ndarray:
    """Each robot's eog cell (N, 2): its counters binned with the start-position normaliser (authors-code §16.1, Q1).

    ``descriptor`` is ``Evolution.descriptor`` (the run's binning: scale, bins, radius, no-token ratio).
    """
    return np.ascontiguousarray(descriptor(tokens, max_dist, start)[1], dtype=np.int64)


class AuthorsLog:
    """What a run records for the authors' measurements while it runs; its state is arrays and ints only."""

    def __init__(self, n_robots: int, n_weights: int, n_bins: int, rule: EliteRule, lifetime: int) -> None:
        """An empty log at the run's start: the elite map empty, no generation recorded."""
        self.lifetime = lifetime
        self.n_bins = n_bins
        self.elite = LocalMaps.empty(1, n_weights, n_bins, rule)
        self.columns: dict[str, list[int]] = {c: [] for c in AUTHORS_HISTORY_COLUMNS[1:]}
        self.eog_cell = np.full((n_robots, 2), NONE, np.int64)
        self.eog_active = np.zeros(n_robots, np.bool_)
        self.eog_generation = NONE
        self.recorded_from = 0  # the first generation recorded (> 0 only for a run resumed from an older state)

    def _row(self, g: int) -> int:
        n = len(self.columns["n_occ_eog"])
        for col in self.columns.values():
            col.extend([NONE] * (g + 1 - n))
        return g

    def after_boundary(self, g: int, maps: LocalMaps) -> None:
        """The elite update of generation ``g``, if one falls there: it sees the maps after g's boundary."""
        it = elite_update_iteration(g, self.lifetime)
        self._row(g)
        if it == NONE:
            return
        self.columns["elite_update_iteration"][g] = it
        self.columns["elite_changed"][g] = merge_all(self.elite, maps)
        self.columns["elite_filled_cells"][g] = filled_cells(self.elite.fitness[0])

    def eog(self, g: int, cells: np.ndarray, active: np.ndarray) -> None:
        """Generation ``g``'s eog cells (read at iteration L g + L - 1, pre-step) and their n_occ over active robots."""
        self._row(g)
        self.eog_cell[...] = cells
        self.eog_active[...] = active
        self.eog_generation = g
        self.columns["n_occ_eog"][g] = n_occ(cells, active, self.n_bins)

    def elite_at_end(self, maps: LocalMaps, generations: int) -> tuple[LocalMaps, int]:
        """The elite map as the run's end leaves it, and the iteration of its last update (-1: none yet).

        The run's end (the final inserts) stands for the boundary of generation ``generations``: a copy of the
        elite map with that generation's update applied, if one falls there (module docstring). The state
        itself is not changed, so writing the outputs twice gives the same bytes.
        """
        elite = self.elite.copy()
        it = elite_update_iteration(generations, self.lifetime)
        if it != NONE:
            merge_all(elite, maps)
            return elite, it
        done = [i for i in self.columns["elite_update_iteration"] if i != NONE]
        return elite, (done[-1] if done else NONE)

    def history_rows(self, generations: int) -> dict[str, np.ndarray]:
        """Column -> (generations,) int64 array of authors_history.csv, NONE where empty."""
        self._row(generations - 1)
        out = {"generation": np.arange(generations, dtype=np.int64)}
        out |= {c: np.asarray(v[:generations], np.int64) for c, v in self.columns.items()}
        return out

    # ------------------------------------------------------------------ checkpoints (arrays and ints only)
    def state_dict(self) -> dict[str, Any]:
        """This log as NumPy arrays and plain ints, for ``Run.state_dict``'s ``authors`` key."""
        return {"elite": {k: v.copy() for k, v in self.elite.as_dict().items()},
                **{c: np.asarray(v, np.int64) for c, v in self.columns.items()},
                "eog_cell": self.eog_cell.copy(), "eog_active": self.eog_active.copy(),
                "eog_generation": int(self.eog_generation), "recorded_from": int(self.recorded_from)}

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Put back a :meth:`state_dict`: the run's authors files come out with the same bytes."""
        for k, arr in self.elite.as_dict().items():
            arr[...] = d["elite"][k]
        for c in self.columns:
            self.columns[c] = [int(x) for x in np.asarray(d[c]).tolist()]
        self.eog_cell[...] = d["eog_cell"]
        self.eog_active[...] = d["eog_active"]
        self.eog_generation = int(d["eog_generation"])
        self.recorded_from = int(d["recorded_from"])

    def start_at(self, generation: int) -> None:
        """A run resumed from a state written before this log existed: nothing before ``generation`` is known."""
        self.recorded_from = generation
        self._row(generation - 1)


# ---------------------------------------------------------------------- the files
@dataclass(frozen=True, eq=False)
class AuthorsRecord:
    """A finished run's authors.npz and authors_history.csv as one value (B bins, R robots, W weights).

    Attributes:
        elite_fitness, elite_position, elite_genome, elite_sigma, elite_robot, elite_birth: the run-global elite
            map at the run's end, (B, B, ...), the fields of ``edqd.maps.LocalMaps`` (EMPTY fitness where empty).
        elite_last_update_iteration: the iteration of its last update (-1: none).
        eog_cell: (R, 2) int64, the eog cells of the final generation (``eog_generation``), start-normalised.
        eog_active: (R,) bool, the robots active in that generation.
        eog_generation: the generation those cells are of (the run's last, ``generations`` - 1).
        recorded_from: the first generation recorded (0, unless resumed from a state of an older edqd).
        treatment, seed, generations: whose run.
        n_occ_eog, elite_update_iteration, elite_changed, elite_filled_cells: (generations,) int64, the
            columns of authors_history.csv (row g: generation g), -1 where the file's field is empty.
    """

    elite_fitness: np.ndarray
    elite_position: np.ndarray
    elite_genome: np.ndarray
    elite_sigma: np.ndarray
    elite_robot: np.ndarray
    elite_birth: np.ndarray
    elite_last_update_iteration: int
    eog_cell: np.ndarray
    eog_active: np.ndarray
    eog_generation: int
    recorded_from: int
    treatment: str
    seed: int
    generations: int
    n_occ_eog: np.ndarray
    elite_update_iteration: np.ndarray
    elite_changed: np.ndarray
    elite_filled_cells: np.ndarray

    def elite_map(self, rule: EliteRule | None = None) -> LocalMaps:
        """The elite map as a one-row ``LocalMaps`` (under ``rule``, the authors' if None)."""
        d = {k: np.ascontiguousarray(getattr(self, f"elite_{k}"))[None] for k in FIELDS}
        return LocalMaps.from_dict(d) if rule is None else LocalMaps.from_dict(d, rule)

    def write(self, out: Path | str) -> None:
        """authors_history.csv, then authors.npz, atomically and with the same bytes for the same record."""
        out = Path(out)
        cols = {c: getattr(self, c) for c in AUTHORS_HISTORY_COLUMNS[1:]}
        atomic_write_bytes(out / AUTHORS_HISTORY_FILE, history_csv(self.generations, cols).encode())
        save_npz(out / AUTHORS_FILE, {f.name: np.asarray(getattr(self, f.name)) for f in fields(self)
                                      if f.name in NPZ_KEYS})


NPZ_KEYS: tuple[str, ...] = tuple(f.name for f in fields(AuthorsRecord) if f.name not in AUTHORS_HISTORY_COLUMNS)
"""The keys of authors.npz."""
_SCALARS = {"elite_last_update_iteration": int, "eog_generation": int, "recorded_from": int, "treatment": str,
            "seed": int, "generations": int}


def history_csv(generations: int, columns: dict[str, np.ndarray]) -> str:
    """authors_history.csv's text: one row per generation, integers, an empty field for -1."""
    lines = [",".join(AUTHORS_HISTORY_COLUMNS)]
    for g in range(generations):
        row = [str(g)] + ["" if int(columns[c][g]) == NONE else str(int(columns[c][g]))
                          for c in AUTHORS_HISTORY_COLUMNS[1:]]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def read_authors(run_dir: Path | str) -> AuthorsRecord:
    """A finished run's authors.npz and authors_history.csv; a RunFileError names a missing or damaged file."""
    run_dir = Path(run_dir)
    arrays = load_npz(run_dir / AUTHORS_FILE, NPZ_KEYS)
    path = run_dir / AUTHORS_HISTORY_FILE
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing") from None
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or tuple(rows[0]) != AUTHORS_HISTORY_COLUMNS:
        raise RunFileError(f"{path}: header must be {','.join(AUTHORS_HISTORY_COLUMNS)}")
    n = int(arrays["generations"])
    try:
        body = np.array([[NONE if v == "" else int(v) for v in r] for r in rows[1:]], np.int64).reshape(-1, 5)
    except ValueError as e:
        raise RunFileError(f"{path}: not integer columns ({e})") from e
    if body.shape[0] != n or not np.array_equal(body[:, 0], np.arange(n)):
        raise RunFileError(f"{path}: must have one row per generation 0..{n - 1}, got {body.shape[0]} rows")
    if arrays["elite_fitness"].ndim != 2 or arrays["eog_cell"].shape != (arrays["eog_active"].shape[0], 2):
        raise RunFileError(f"{run_dir / AUTHORS_FILE}: elite_fitness must be (B, B) and eog_cell (R, 2)")
    scalars = {k: t(arrays[k]) for k, t in _SCALARS.items()}
    maps = {k: arrays[k] for k in NPZ_KEYS if k not in _SCALARS}
    hist = {c: body[:, i] for i, c in enumerate(AUTHORS_HISTORY_COLUMNS) if i > 0}
    return AuthorsRecord(**maps, **scalars, **hist)


def authors_record(log: AuthorsLog, maps: LocalMaps, treatment: str, seed: int, generations: int) -> AuthorsRecord:
    """The record of a run that has just made its final inserts (``Run.collect_and_insert``, no selection)."""
    elite, last = log.elite_at_end(maps, generations)
    e = {f"elite_{k}": v[0] for k, v in elite.as_dict().items()}
    return AuthorsRecord(**e, elite_last_update_iteration=last, eog_cell=log.eog_cell.copy(),
                         eog_active=log.eog_active.copy(), eog_generation=log.eog_generation,
                         recorded_from=log.recorded_from, treatment=treatment, seed=seed, generations=generations,
                         **{c: v for c, v in log.history_rows(generations).items() if c != "generation"})


__all__ = ["AUTHORS_FILE", "AUTHORS_HISTORY_COLUMNS", "AUTHORS_HISTORY_FILE", "EMPTY", "NPZ_KEYS", "AuthorsLog",
           "AuthorsRecord", "authors_record", "elite_update_iteration", "eog_cells", "read_authors"]
