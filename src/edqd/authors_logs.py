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

n_occ with the **end-position** normaliser (our default) cannot be computed from these files: the eog row has the
start normaliser (``dist_pot_max``), the maximum distance and the token counters, but not the robot's position at
the boundary. The final generation's eog fitness is kept as well (``authors_eog.npz``), for mEDEA-fps' expressed
map (the authors' definition: the active robots' eog cells).

Parsing is strict: a malformed line raises :class:`AuthorsLogError` naming the file and the line; file sizes are
bounded before reading; numbers are parsed with ``int``/``float``, nothing is evaluated.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from edqd._io import save_npz
from edqd.authors_record import NONE, AuthorsRecord, elite_update_iteration
from edqd.maps import EMPTY, N_BINS, filled_cells, n_occ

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
    return RunFiles(eog, props, tuple(sorted(maps)))


def _read_text(path: Path, limit: int) -> str:
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise AuthorsLogError(f"{path}: missing") from None
    if size > limit:
        raise AuthorsLogError(f"{path}: {size} bytes, more than the {limit} a file of this kind can have")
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
    for k, r in enumerate(body):
        want_g, want_robot = divmod(k, n_robots)
        try:
            if len(r) != width:
                raise ValueError(f"{len(r)} fields, need {width}")
            g, it, robot = int(r[col["generation"]]), int(r[col["iteration"]]), int(r[col["robot"]])
            cell, age, fit = int(r[col["cell_id"]]), int(r[col["age"]]), float(r[col["fitness"]])
            if g != want_g or robot != want_robot:
                raise ValueError(f"generation {g}, robot {robot}: expected generation {want_g}, robot {want_robot} "
                                 f"(rows in order, {n_robots} robots per generation)")
            if it != lifetime * g + lifetime - 1:
                raise ValueError(f"iteration {it} is not {lifetime} * {g} + {lifetime - 1}")
            if not 0 <= cell < n_bins * n_bins or age < 0 or not (np.isfinite(fit) and fit >= 0):
                raise ValueError(f"cell_id must be in [0, {n_bins * n_bins}), age >= 0, fitness finite and >= 0")
        except ValueError as e:
            raise AuthorsLogError(f"{path}, line {k + 2}: {e}") from None
        cells[k], ages[k], fits[k] = cell, age, fit
    shape = (len(body) // n_robots, n_robots)
    return Eog(cells.reshape(shape), ages.reshape(shape), fits.reshape(shape))


def convert(run_dir: Path | str, treatment: str, generations: int | None = None, n_bins: int = N_BINS,
            ) -> tuple[AuthorsRecord, np.ndarray]:
    """One authors' run as our :class:`AuthorsRecord`, and the final generation's eog fitness (R,).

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
    cells = np.ascontiguousarray(np.stack(np.divmod(eog.cell[last], n_bins), axis=1), np.int64)
    shape = (n_bins, n_bins)
    record = AuthorsRecord(
        elite_fitness=elite, elite_position=np.zeros((*shape, 2), np.float64),
        elite_genome=np.zeros((*shape, 0), np.float32), elite_sigma=np.zeros(shape, np.float32),
        elite_robot=np.full(shape, -1, np.int32), elite_birth=np.full(shape, -1, np.int32),
        elite_last_update_iteration=last_update, eog_cell=cells, eog_active=eog.age[last] == lifetime - 1,
        eog_generation=last, recorded_from=0, treatment=treatment, seed=seed, generations=generations, **hist)
    return record, eog.fitness[last].copy()


def write(record: AuthorsRecord, eog_fitness: np.ndarray, out: Path | str, source: str = "") -> None:
    """authors_history.csv and authors.npz (our format), then authors_eog.npz (the eog fitness, the source)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record.write(out)
    save_npz(out / EOG_FILE, {"eog_fitness": np.asarray(eog_fitness, np.float64), "source": np.array(source)})


def read_converted(run_dir: Path | str) -> tuple[AuthorsRecord, np.ndarray]:
    """A converted run (:func:`write`): its record and its final generation's eog fitness."""
    from edqd._io import load_npz
    from edqd.authors_record import read_authors

    return read_authors(run_dir), load_npz(Path(run_dir) / EOG_FILE, ("eog_fitness", "source"))["eog_fitness"]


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
    expressed = {i: expressed_map(a.eog_cell, f, a.eog_active, n_bins)
                 for i, (a, f) in enumerate(runs) if not is_edqd(a.treatment)}
    opt = elite_optimum([a.elite_fitness for i, (a, _) in enumerate(runs) if i not in expressed],
                        list(expressed.values()), n_bins)
    rows = []
    for i, (a, _) in enumerate(runs):
        edqd = i not in expressed
        m = authors_metrics(a.elite_fitness, a.eog_cell, a.eog_active, opt if edqd else None, n_bins)
        row = {"treatment": a.treatment, "seed": a.seed, "n_occ_eog": m["n_occ_eog"]}
        for k in ("swarm_map_coverage_elite", "swarm_map_qd_score_elite", "swarm_map_precision_elite"):
            row[k] = m[k] if edqd else float("nan")
        row["expressed_precision_elite"] = float("nan") if edqd else float(precision(expressed[i], opt, n_bins))
        rows.append(row)
    return pd.DataFrame(rows, columns=list(AUTHORS_METRIC_COLUMNS))


__all__ = ["EOG_COLUMNS", "EOG_FILE", "AuthorsLogError", "Eog", "RunFiles", "arm_metrics", "convert", "property_int",
           "read_bestmap", "read_converted", "read_eog", "read_properties", "run_files", "write"]
