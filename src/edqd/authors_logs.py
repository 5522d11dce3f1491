"""The authors' own logs read into our analysis: one run of their code as authors.npz and authors_history.csv.

Issue 33 item 3 (docs/authors-arm.md). A run of the authors' roborobo3 project ``prj/EDQD`` leaves, in its output
directory (authors-code §16.1): ``eog_<start>_<pid>.csv`` (one row per robot per generation, read in the pre-step
of iteration L g + L - 1), ``bestmap_<start>_<pid>_<G>.csv`` (the run-global elite map, rewritten only when it
changes; G = iteration // L) and ``properties_<start>_<pid>.txt`` (every parameter, the seed included). This module
turns them into an :class:`edqd.authors_record.AuthorsRecord`, the very record our runs write for the authors'
measurements, so that ``edqd.analysis._authors`` reads both arms alike:

- the elite map at the end: the last ``bestmap_*`` file with G <= ``generations`` (our runs' elite map at the end
  includes the update that falls in generation ``generations``, ``AuthorsLog.elite_at_end``). The CSV holds the
  fitness only; the elite's positions, genomes, sigmas and ids stay empty (their ``.dat`` is a boost binary
  archive, not read);
- the eog cells of generation ``generations - 1``: ``cell_id`` = ratio_bin * B + distance_bin, the
  **start-position** normaliser (Q1); a robot is active when its age (iteration - birthday) is L - 1, i.e. it
  got its genome at this generation's boundary (an inactive robot keeps its old birthday);
- per generation: n_occ of the eog cells over the active robots, the iteration of the elite update that falls
  there (``elite_update_iteration``, the authors' 801-iteration cycle), the cells whose **fitness** that update
  changed (a replacement at equal fitness, by the tie-break, is not visible in the CSV) and the filled cells.

n_occ with the **end-position** normaliser (our default) needs the robot's position at the boundary, which the eog
row lacks; ``log.pipe`` has it: at each boundary (iteration L (g + 1)) one line per robot with its position just
after the start reset (x_init = x_current: the end of lifetime g) and its maximum distance as the boundary insert
reads it (1-2 above the eog's, which is read one iteration earlier). The end cell of lifetime g is the eog's token
counters, that maximum distance and D = |P_end - c| + 500 (authors-code §10.2, Q1). Its one approximation: the
insert counts the tokens of the lifetime's last two moves too, which the eog row (read in the pre-step of
iteration L g + L - 1) has not seen yet. Every conversion checks the formula and the reading on the authors' own
numbers: for every active robot with a line at the boundary before, D from that start position must be the eog's
``dist_pot_max`` and the start cell from the eog's counters its ``cell_id``; any difference stops the conversion.
These go to ``authors_eog.npz`` with the final generation's eog fitness (for mEDEA-fps' expressed map, the
authors' definition: the active robots' eog cells).

Parsing is strict: a malformed line raises :class:`AuthorsLogError` naming the file and the line; file sizes are
bounded before reading; numbers are parsed with ``int``/``float``, nothing is evaluated.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from edqd._io import save_npz
from edqd.authors_record import NONE, AuthorsRecord, elite_update_iteration
from edqd.maps import BIN_SCALE_AUTHORS, EMPTY, N_BINS, cells_of, descriptor_positions, filled_cells, flat_cells, n_occ

if TYPE_CHECKING:
    import pandas as pd

EOG_COLUMNS = ("generation", "iteration", "robot", "birthday", "ancestor_id", "ancestor_birthday", "cell_id", "age",
               "energy", "sigma", "maps", "genomes", "fitness", "cells_in_map", "dist_max", "dist_pot_max",
               "dist_total", "com_rx", "com_tx")
"""The eog file's first columns (``EDQDWorldObserver.cpp``); ``obj_group0`` .. follow, one per token group."""
EOG_FILE = "authors_eog.npz"
"""The converter's extra file: the final generation's eog fitness and where the record came from."""
MAX_EOG_BYTES = 400 * 2**20
"""A full run's eog file is about 30 MB (1005 generations x 200 robots); anything far larger is not one."""
MAX_SMALL_BYTES = 2**20
"""bestmap and properties files are a few kB."""
MAX_LOG_BYTES = 2**30
"""A full run's log.pipe is about 95 MB."""
LOG_FILE = "log.pipe"
"""The authors' main event log (``gLogFilename``, authors-code §16.1): a regular file despite its name."""
NORM_RADIUS = 500.0
"""The radius of the distance normaliser D = |P - c| + 500 (Q2), c the centre of the gScreenWidth x gScreenHeight
arena; checked on every run against the eog's ``dist_pot_max``."""
_BOUNDARY_KEYS = ("x_init", "y_init", "x_current", "y_current", "maxDist")

_BESTMAP = re.compile(r"bestmap_(?P<stem>.+)_(?P<g>\d+)\.csv")
_INT = re.compile(r"[+-]?\d+")


class AuthorsLogError(ValueError):
    """A file of the authors' run is missing, too large or malformed; the message names the file and line."""


@dataclass(frozen=True)
class RunFiles:
    """The files of one authors' run directory that the converter reads."""

    eog: Path
    properties: Path
    bestmaps: tuple[tuple[int, Path], ...]
    """(G, path), ascending G."""
    log: Path
    """log.pipe (the boundary positions)."""


def run_files(run_dir: Path | str) -> RunFiles:
    """Find exactly one eog_*.csv and one properties_*.txt, and the bestmap_*_<G>.csv of the same run."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise AuthorsLogError(f"{run_dir}: not a directory (the authors' run's output directory, -o)")

    def one(pattern: str) -> Path:
        found = sorted(run_dir.glob(pattern))
        if len(found) != 1:
            raise AuthorsLogError(f"{run_dir}: need exactly one {pattern}, found {len(found)}"
                                  f"{' (' + ', '.join(p.name for p in found) + ')' if found else ''}")
        return found[0]

    eog = one("eog_*.csv")
    stem = eog.name[len("eog_"):-len(".csv")]
    props = one("properties_*.txt")
    maps = []
    for p in run_dir.glob("bestmap_*.csv"):
        m = _BESTMAP.fullmatch(p.name)
        if m is None or m["stem"] != stem:
            raise AuthorsLogError(f"{p}: not bestmap_{stem}_<G>.csv (the run of {eog.name})")
        maps.append((int(m["g"]), p))
    log = run_dir / LOG_FILE
    if not log.is_file():
        raise AuthorsLogError(f"{log}: missing (the authors' main event log, gLogFilename)")
    return RunFiles(eog, props, tuple(sorted(maps)), log)


def _check_size(path: Path, limit: int) -> None:
    """A missing file or one over ``limit`` bytes is an AuthorsLogError naming it, before anything is read."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise AuthorsLogError(f"{path}: missing") from None
    if size > limit:
        raise AuthorsLogError(f"{path}: {size} bytes, more than the {limit} a file of this kind can have")


def _read_text(path: Path, limit: int) -> str:
    _check_size(path, limit)
    try:
        return path.read_text(encoding="ascii")
    except UnicodeDecodeError as e:
        raise AuthorsLogError(f"{path}: not ASCII text (byte {e.start})") from None


def read_properties(path: Path | str) -> dict[str, str]:
    """``key = value`` lines of a roborobo properties file (``#`` starts a comment); a repeated key: the last wins."""
    path = Path(path)
    out: dict[str, str] = {}
    for n, raw in enumerate(_read_text(path, MAX_SMALL_BYTES).splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line or line.startswith("import("):
            continue
        key, sep, value = line.partition("=")
        if sep and not key.strip():
            continue  # roborobo's dump holds an empty key (a line of tabs in the authors' M1 file): not a parameter
        if not sep or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.\[\]]*", key.strip()):
            raise AuthorsLogError(f"{path}, line {n}: not 'key = value': {raw[:80]!r}")
        out[key.strip()] = value.strip()
    return out


def property_int(props: dict[str, str], key: str, path: Path | str) -> int:
    """An integer property, or an error naming the file, the key and its value."""
    if key not in props:
        raise AuthorsLogError(f"{path}: no {key}")
    if not _INT.fullmatch(props[key]):
        raise AuthorsLogError(f"{path}: {key} = {props[key]!r}, not an integer")
    return int(props[key])


def read_bestmap(path: Path | str, n_bins: int = N_BINS) -> np.ndarray:
    """One ``bestmap_*.csv``: (n_bins, n_bins) float32 fitness, EMPTY (-1) where empty.

    Rows ``offset, i/B, j/B, fitness`` for offset = i B + j = 0 .. B² - 1, in order (``EDQD::mapToString``).
    """
    path = Path(path)
    lines = _read_text(path, MAX_SMALL_BYTES).splitlines()
    if len(lines) != n_bins * n_bins:
        raise AuthorsLogError(f"{path}: {len(lines)} lines, need {n_bins * n_bins} (one per cell of {n_bins} x "
                              f"{n_bins})")
    fit = np.empty(n_bins * n_bins, np.float32)
    for n, line in enumerate(lines):
        parts = line.split(",")
        try:
            if len(parts) != 4:
                raise ValueError("need 4 fields: offset, i/B, j/B, fitness")
            off, a, b, f = int(parts[0]), float(parts[1]), float(parts[2]), float(parts[3])
            i, j = divmod(n, n_bins)
            if off != n or abs(a - i / n_bins) > 1e-4 or abs(b - j / n_bins) > 1e-4:
                raise ValueError(f"cell {n} must be '{n},{i / n_bins:g},{j / n_bins:g},...'")
            if not (f == EMPTY or (np.isfinite(f) and f >= 0)):
                raise ValueError(f"fitness {parts[3]} must be -1 (empty) or finite and >= 0")
        except ValueError as e:
            raise AuthorsLogError(f"{path}, line {n + 1}: {e}: {line[:80]!r}") from None
        fit[n] = f
    return fit.reshape(n_bins, n_bins)


@dataclass(frozen=True)
class Eog:
    """The eog rows as (generations, robots) arrays, generation g in row g."""

    cell: np.ndarray  # int64, the flat cell_id
    age: np.ndarray  # int64
    fitness: np.ndarray  # float64
    tokens: np.ndarray  # int64 (generations, robots, 2): obj_group0, obj_group1
    dist_max: np.ndarray  # float64
    dist_pot_max: np.ndarray  # float64, the start normaliser D


def read_eog(path: Path | str, lifetime: int, n_robots: int, n_bins: int = N_BINS) -> Eog:
    """The eog file, checked: every generation complete (each robot once), at iteration L g + L - 1, in order."""
    path = Path(path)
    text = _read_text(path, MAX_EOG_BYTES)
    rows = csv.reader(text.splitlines())
    header = next(rows, None)
    if header is None or tuple(header[:len(EOG_COLUMNS)]) != EOG_COLUMNS or not all(
            h == f"obj_group{k}" for k, h in enumerate(header[len(EOG_COLUMNS):])):
        raise AuthorsLogError(f"{path}, line 1: header must be {','.join(EOG_COLUMNS)},obj_group0,...")
    width = len(header)
    if width != len(EOG_COLUMNS) + 2:
        raise AuthorsLogError(f"{path}, line 1: need two token groups (obj_group0, obj_group1), got "
                              f"{width - len(EOG_COLUMNS)}")
    col = {c: k for k, c in enumerate(EOG_COLUMNS)}
    body = list(rows)
    if not body:
        raise AuthorsLogError(f"{path}: no rows after the header")
    if len(body) % n_robots:
        raise AuthorsLogError(f"{path}: {len(body)} rows, not a whole number of generations of {n_robots} robots "
                              "(a run cut short?)")
    cells = np.empty(len(body), np.int64)
    ages = np.empty(len(body), np.int64)
    fits = np.empty(len(body), np.float64)
    tokens = np.empty((len(body), 2), np.int64)
    dists = np.empty((len(body), 2), np.float64)
    for k, r in enumerate(body):
        want_g, want_robot = divmod(k, n_robots)
        try:
            if len(r) != width:
                raise ValueError(f"{len(r)} fields, need {width}")
            g, it, robot = int(r[col["generation"]]), int(r[col["iteration"]]), int(r[col["robot"]])
            cell, age, fit = int(r[col["cell_id"]]), int(r[col["age"]]), float(r[col["fitness"]])
            n0, n1 = int(r[width - 2]), int(r[width - 1])
            dmax, dpot = float(r[col["dist_max"]]), float(r[col["dist_pot_max"]])
            if g != want_g or robot != want_robot:
                raise ValueError(f"generation {g}, robot {robot}: expected generation {want_g}, robot {want_robot} "
                                 f"(rows in order, {n_robots} robots per generation)")
            if it != lifetime * g + lifetime - 1:
                raise ValueError(f"iteration {it} is not {lifetime} * {g} + {lifetime - 1}")
            if not 0 <= cell < n_bins * n_bins or age < 0 or not (np.isfinite(fit) and fit >= 0):
                raise ValueError(f"cell_id must be in [0, {n_bins * n_bins}), age >= 0, fitness finite and >= 0")
            if n0 < 0 or n1 < 0 or not (np.isfinite(dmax) and dmax >= 0 and np.isfinite(dpot) and dpot > 0):
                raise ValueError("token counts and dist_max must be >= 0, dist_pot_max > 0, all finite")
        except ValueError as e:
            raise AuthorsLogError(f"{path}, line {k + 2}: {e}") from None
        cells[k], ages[k], fits[k] = cell, age, fit
        tokens[k], dists[k] = (n0, n1), (dmax, dpot)
    shape = (len(body) // n_robots, n_robots)
    return Eog(cells.reshape(shape), ages.reshape(shape), fits.reshape(shape), tokens.reshape(*shape, 2),
               dists[:, 0].reshape(shape), dists[:, 1].reshape(shape))


@dataclass(frozen=True)
class Boundary:
    """Each robot's log.pipe line at the end of each lifetime g (iteration L (g + 1)), NaN where it has none."""

    position: np.ndarray  # float64 (generations, robots, 2): x, y just after the start reset
    max_dist: np.ndarray  # float64 (generations, robots): the maximum distance the boundary insert reads


def read_boundary(path: Path | str, lifetime: int, n_robots: int, generations: int) -> Boundary:
    """The boundary lines of log.pipe (``it,id::birthdate,age,...`` at it = L (g + 1), g < ``generations``).

    Other lines (the header, genomes, status, descent, population counts) are skipped. A boundary line must hold
    x_init = x_current and y_init = y_current (the line after the start reset, authors-code §10.2; the code
    swaps the two names, which these equal values make harmless), a finite maxDist >= 0, and come once per
    robot and boundary.
    """
    path = Path(path)
    _check_size(path, MAX_LOG_BYTES)
    pos = np.full((generations, n_robots, 2), np.nan)
    dist = np.full((generations, n_robots), np.nan)
    try:
        with path.open(encoding="ascii") as f:
            for n, line in enumerate(f, 1):
                parts = line.rstrip("\n").split(",")
                if len(parts) < 3 or parts[2] != "age" or line.startswith("#"):
                    continue
                try:
                    it = int(parts[0])
                    g, rest = divmod(it, lifetime)
                    if rest or not 1 <= g <= generations:
                        continue
                    robot = int(parts[1].split("::")[0])
                    if not 0 <= robot < n_robots:
                        raise ValueError(f"robot {robot} is not in [0, {n_robots})")
                    kv = dict(zip(parts[2::2], parts[3::2], strict=False))
                    x0, y0, x, y, d = (float(kv[k]) for k in _BOUNDARY_KEYS)
                    if (x0, y0) != (x, y):
                        raise ValueError("x_init, y_init differ from x_current, y_current: not the line after the "
                                         "start reset this reader expects")
                    if not (np.isfinite([x, y, d]).all() and d >= 0):
                        raise ValueError("positions and maxDist must be finite, maxDist >= 0")
                    if not np.isnan(dist[g - 1, robot]):
                        raise ValueError(f"robot {robot} has a second line at iteration {it}")
                except (ValueError, KeyError) as e:
                    raise AuthorsLogError(f"{path}, line {n}: {e}: {line[:80]!r}") from None
                pos[g - 1, robot] = (x, y)
                dist[g - 1, robot] = d
    except UnicodeDecodeError as e:
        raise AuthorsLogError(f"{path}: not ASCII text (byte {e.start})") from None
    return Boundary(pos, dist)


def _cells(eog: Eog, g: int, rows: np.ndarray, max_dist: np.ndarray, position: np.ndarray,
           centre: tuple[float, float], n_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """The cells (len(rows), 2) of lifetime g's robots ``rows``, D from ``position``: the insert's own binning."""
    norm = np.hypot(position[:, 0] - centre[0], position[:, 1] - centre[1]) + NORM_RADIUS
    pos = descriptor_positions(eog.tokens[g, rows, 0], eog.tokens[g, rows, 1], max_dist, norm, BIN_SCALE_AUTHORS,
                               n_bins)
    return cells_of(pos, n_bins), norm


def end_cells(eog: Eog, boundary: Boundary, lifetime: int, centre: tuple[float, float], path: Path | str,
              n_bins: int = N_BINS) -> tuple[np.ndarray, int]:
    """The end-normalised cells (generations, robots, 2) of the active robots (-1 elsewhere), and the checks made.

    The count is of start cells checked against the authors' own ``cell_id`` on the way (every active robot with
    a line at the boundary before).

    Raises:
        AuthorsLogError: an active robot has no boundary line, or a recomputed start normaliser or start cell is
            not the eog's (the message names the generation and robot).
    """
    generations, n_robots = boundary.max_dist.shape
    out = np.full((generations, n_robots, 2), -1, np.int64)
    checked = 0
    for g in range(generations):
        act = np.flatnonzero(eog.age[g] == lifetime - 1)
        if act.size == 0:
            continue
        missing = act[np.isnan(boundary.max_dist[g, act])]
        if missing.size:
            raise AuthorsLogError(f"{path}: robot {int(missing[0])}, active in generation {g}, has no line at its "
                                  "end boundary")
        out[g, act], _ = _cells(eog, g, act, boundary.max_dist[g, act], boundary.position[g, act], centre, n_bins)
        if g == 0:
            continue  # the first lifetimes start at the placement, which log.pipe does not give
        seen = act[~np.isnan(boundary.max_dist[g - 1, act])]
        start, norm = _cells(eog, g, seen, eog.dist_max[g, seen], boundary.position[g - 1, seen], centre, n_bins)
        bad_norm = np.flatnonzero(np.abs(norm - eog.dist_pot_max[g, seen]) > 1e-3)
        flat = flat_cells(start, n_bins)
        bad_cell = np.flatnonzero(flat != eog.cell[g, seen])
        for bad, what in ((bad_norm, "D from its start position is not the eog's dist_pot_max"),
                          (bad_cell, "its start cell recomputed is not the eog's cell_id")):
            if bad.size:
                r = int(seen[bad[0]])
                raise AuthorsLogError(f"{path}: generation {g}, robot {r}: {what} (the end cells' formula or "
                                      "reading does not hold for this run)")
        checked += int(seen.size)
    return out, checked



@dataclass(frozen=True)
class ArmExtras:
    """What a converted run keeps beside its record (authors_eog.npz)."""

    eog_fitness: np.ndarray  # (R,) the final generation's eog fitness
    end_cell: np.ndarray  # (R, 2) the final generation's end-normalised cells, -1 for inactive robots
    n_occ_end: np.ndarray  # (generations,) float: n_occ of the end cells; NaN where log.pipe has no boundary lines
    start_cells_checked: int  # start cells recomputed and found equal to the authors' cell_id


def convert(run_dir: Path | str, treatment: str, generations: int | None = None, n_bins: int = N_BINS,
            ) -> tuple[AuthorsRecord, ArmExtras]:
    """One authors' run as our :class:`AuthorsRecord`, and the :class:`ArmExtras` of its final generation.

    A log.pipe without any boundary line (a hand-made or trial log) gives no end cells: ``n_occ_end`` NaN.

    ``generations``: the run's length as our analysis reads it (the paper's 1000, Q25); None takes every
    generation in the eog file (the authors' run has 1005). The seed, lifetime and robot count are the
    properties file's (``gRandomSeed``, ``gEvaluationTime``, ``gInitialNumberOfRobots``).
    """
    files = run_files(run_dir)
    props = read_properties(files.properties)
    seed = property_int(props, "gRandomSeed", files.properties)
    lifetime = property_int(props, "gEvaluationTime", files.properties)
    n_robots = property_int(props, "gInitialNumberOfRobots", files.properties)
    if lifetime < 2 or n_robots < 1:
        raise AuthorsLogError(f"{files.properties}: need gEvaluationTime >= 2 and gInitialNumberOfRobots >= 1, got "
                              f"{lifetime} and {n_robots}")
    eog = read_eog(files.eog, lifetime, n_robots, n_bins)
    logged = eog.cell.shape[0]
    if generations is None:
        generations = logged
    if not 1 <= generations <= logged:
        raise AuthorsLogError(f"{files.eog}: holds generations 0..{logged - 1}; generations = {generations} must be "
                              f"in [1, {logged}]")
    elite = np.full((n_bins, n_bins), EMPTY, np.float32)
    by_gen = {}
    for g, path in files.bestmaps:
        if elite_update_iteration(g, lifetime) == NONE:
            raise AuthorsLogError(f"{path}: no elite update falls in generation {g} (lifetime {lifetime}: updates "
                                  f"at {lifetime - 1} + {lifetime + 1} k)")
        by_gen[g] = path
    hist = {c: np.full(generations, NONE, np.int64) for c in
            ("n_occ_eog", "elite_update_iteration", "elite_changed", "elite_filled_cells")}
    last_update = NONE
    for g in range(generations + 1):
        it = elite_update_iteration(g, lifetime)
        changed = 0
        if g in by_gen:
            new = read_bestmap(by_gen[g], n_bins)
            if np.any(new < elite):
                raise AuthorsLogError(f"{by_gen[g]}: a cell's fitness is lower than in an earlier bestmap (the elite "
                                      "map only improves)")
            changed = int(np.count_nonzero(new != elite))
            elite = new
        if it != NONE:
            last_update = it
        if g == generations:
            break
        active = eog.age[g] == lifetime - 1
        hist["n_occ_eog"][g] = n_occ(np.stack(np.divmod(eog.cell[g], n_bins), axis=1), active, n_bins)
        if it != NONE:
            hist["elite_update_iteration"][g] = it
            hist["elite_changed"][g] = changed
            hist["elite_filled_cells"][g] = filled_cells(elite)
    last = generations - 1
    boundary = read_boundary(files.log, lifetime, n_robots, generations)
    if np.isnan(boundary.max_dist).all():
        end = np.full((generations, n_robots, 2), -1, np.int64)
        n_occ_end, checked = np.full(generations, np.nan), 0
    else:
        centre = (property_int(props, "gScreenWidth", files.properties) / 2,
                  property_int(props, "gScreenHeight", files.properties) / 2)
        end, checked = end_cells(eog, boundary, lifetime, centre, files.log, n_bins)
        n_occ_end = np.array([n_occ(end[g], eog.age[g] == lifetime - 1, n_bins) for g in range(generations)], float)
    cells = np.ascontiguousarray(np.stack(np.divmod(eog.cell[last], n_bins), axis=1), np.int64)
    shape = (n_bins, n_bins)
    record = AuthorsRecord(
        elite_fitness=elite, elite_position=np.zeros((*shape, 2), np.float64),
        elite_genome=np.zeros((*shape, 0), np.float32), elite_sigma=np.zeros(shape, np.float32),
        elite_robot=np.full(shape, -1, np.int32), elite_birth=np.full(shape, -1, np.int32),
        elite_last_update_iteration=last_update, eog_cell=cells, eog_active=eog.age[last] == lifetime - 1,
        eog_generation=last, recorded_from=0, treatment=treatment, seed=seed, generations=generations, **hist)
    return record, ArmExtras(eog.fitness[last].copy(), np.ascontiguousarray(end[last]), n_occ_end, checked)


_EXTRAS = ("eog_fitness", "end_cell", "n_occ_end", "start_cells_checked")


def write(record: AuthorsRecord, extras: ArmExtras, out: Path | str, source: str = "") -> None:
    """authors_history.csv and authors.npz (our format), then authors_eog.npz (the extras, the source)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record.write(out)
    save_npz(out / EOG_FILE, {"eog_fitness": np.asarray(extras.eog_fitness, np.float64),
                              "end_cell": np.asarray(extras.end_cell, np.int64),
                              "n_occ_end": np.asarray(extras.n_occ_end, np.float64),
                              "start_cells_checked": np.array(extras.start_cells_checked, np.int64),
                              "source": np.array(source)})


def read_converted(run_dir: Path | str) -> tuple[AuthorsRecord, ArmExtras]:
    """A converted run (:func:`write`): its record and its extras."""
    from edqd._io import load_npz
    from edqd.authors_record import read_authors

    z = load_npz(Path(run_dir) / EOG_FILE, (*_EXTRAS, "source"))
    return read_authors(run_dir), ArmExtras(z["eog_fitness"], z["end_cell"], z["n_occ_end"],
                                            int(z["start_cells_checked"]))


def arm_metrics(run_dirs: list[Path | str], n_bins: int = N_BINS) -> pd.DataFrame:
    """One row per converted authors' run, the columns of ``edqd.analysis.AUTHORS_METRIC_COLUMNS``.

    As ``authors_run_metrics`` does for our runs: the optimum (elite) over exactly these runs, from the EDQD
    runs' elite maps and mEDEA-fps' expressed maps; here the expressed map is built from the final generation's
    eog rows (the active robots' start-normalised cells and their eog fitness), since the authors' logs hold no
    boundary-insert cell.
    """
    import pandas as pd

    from edqd.analysis._authors import AUTHORS_METRIC_COLUMNS, authors_metrics, elite_optimum
    from edqd.analysis._metrics import expressed_map, precision
    from edqd.analysis._names import is_edqd

    runs = [read_converted(d) for d in run_dirs]
    if not runs:
        raise ValueError("run_dirs: no runs given")
    expressed = {i: expressed_map(a.eog_cell, x.eog_fitness, a.eog_active, n_bins)
                 for i, (a, x) in enumerate(runs) if not is_edqd(a.treatment)}
    opt = elite_optimum([a.elite_fitness for i, (a, _) in enumerate(runs) if i not in expressed],
                        list(expressed.values()), n_bins)
    rows = []
    for i, (a, x) in enumerate(runs):
        edqd = i not in expressed
        m = authors_metrics(a.elite_fitness, a.eog_cell, a.eog_active, opt if edqd else None, n_bins)
        no_end = bool(np.isnan(x.n_occ_end).all())
        row = {"treatment": a.treatment, "seed": a.seed, "n_occ_eog": m["n_occ_eog"],
               "n_occ_end": math.nan if no_end else n_occ(x.end_cell, a.eog_active, n_bins)}
        for k in ("swarm_map_coverage_elite", "swarm_map_qd_score_elite", "swarm_map_precision_elite"):
            row[k] = m[k] if edqd else float("nan")
        row["expressed_precision_elite"] = float("nan") if edqd else float(precision(expressed[i], opt, n_bins))
        rows.append(row)
    return pd.DataFrame(rows, columns=list(AUTHORS_METRIC_COLUMNS))


__all__ = ["EOG_COLUMNS", "EOG_FILE", "ArmExtras", "AuthorsLogError", "Boundary", "Eog", "RunFiles", "arm_metrics",
           "convert", "end_cells", "property_int", "read_boundary", "read_bestmap", "read_converted", "read_eog",
           "read_properties", "run_files", "write"]
