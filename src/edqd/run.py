"""One run: (config, treatment, seed) -> run.npz + history.csv, resumable, identical bytes every time.

Beside them the authors' measurements (``edqd.authors_record``): authors.npz and authors_history.csv.

The generation loop follows authors-code §9. Generation 0 is iterations 0..lifetime-1. Every later
generation starts with a boundary iteration (``Run.boundary``), split in the middle:
``Run.collect_and_insert`` (the simulator's token step, update order and token collection,
``Swarm.boundary_collect``; then every robot's LocalMap insert) and ``Run.select_and_vary`` (robot by
robot in that order, selection and variation; then the simulator's controllers and moves,
``Swarm.boundary_move``). After the last generation the run ends with one more ``collect_and_insert``
(no selection), so the final LocalMaps hold the last lifetime's genomes and the final behaviours are
the ones those genomes expressed.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import logging
import math
import os
import socket
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from edqd import __version__
from edqd._io import (
    DeferredSignals,
    RunFileError,
    atomic_write_bytes,
    check_out_dir,
    deferred_signals,
    remove_stale_tmp,
)
from edqd._rng import check_seed
from edqd._state import PICKLE_ADVICE, load_state_file, read_header, save_state
from edqd.authors_record import AUTHORS_FILE, AUTHORS_HISTORY_FILE, AuthorsLog, authors_record, eog_cells
from edqd.config import RunConfig
from edqd.evo import Behaviours, Evolution, treatment
from edqd.maps import map_metrics, n_occ, swarm_map_fitness
from edqd.record import (
    RECORD_FILE,
    RUN_FILE,
    RUN_KEYS,
    RunRecord,
    check_history,
    history_record,
    read_run,
    write_record,
)
from edqd.sim import CONTACT_FIELDS, SimState, Swarm, grid_from_lists

log = logging.getLogger("edqd.run")

HISTORY_FILE = "history.csv"
CHECKPOINT_FILE = "checkpoint.npz"
FINAL_STATE_FILE = "final_state.npz"  # the state before the final generation (kept)
OLD_STATE_FILES = ("checkpoint.pkl", "final_state.pkl")
"""The pickled run states of an edqd before issue 37: never read (unpickling can run code), a run refuses them."""
LOCK_FILE = ".edqd-run.lock"
"""Held (flock) by the one `edqd run` writing a directory, for the whole run; it records pid, host and start."""
HISTORY_COLUMNS = ("generation", "active", "n_occ", "mean_fitness", "max_fitness", "tokens_group0",
                   "tokens_group1", "swarm_map_coverage", "qd_score")


class Run:
    """A run in progress: the simulator, the evolutionary state and the history so far."""

    def __init__(self, config: RunConfig, treatment_name: str, seed: int) -> None:
        """A run at its start: the swarm and the evolution from the seed's streams, generation 0 not yet run."""
        self.config = config
        self.treatment = treatment(treatment_name)
        self.seed = check_seed(seed)
        sc = config.sim
        self.evolution = Evolution(config.evo, self.treatment, sc.n_robots, sc.n_weights, self.seed, sc.arena_centre)
        self.swarm = Swarm(sc, self.seed, genomes=self.evolution.initial_genomes(sc.n_robots, sc.n_weights))
        self.generation = 0  # generations completed
        self.history: list[dict[str, float]] = []
        self.seconds_evolution = 0.0  # time in the boundaries but their controllers and moves (benchmarks)
        # the authors' measurements (edqd.authors_record): the run-global elite map and the eog cells
        self.authors = AuthorsLog(sc.n_robots, sc.n_weights, config.evo.n_bins, self.evolution.maps.rule,
                                  config.lifetime)

    # ------------------------------------------------------------------ the generation loop
    # A generation is its boundary (none before generation 0), then its lifetime. The boundary has two
    # halves: ``collect_and_insert`` (the simulator's collection, every robot's insert) and ``select_and_vary``
    # (selection and variation robot by robot, then the boundary iteration's controllers and moves). Between
    # them the world may be changed (the robustness experiment, the battery).
    def step_generation(self) -> None:
        """Run one more generation: for g >= 1 its boundary first (authors-code §9), then the lifetime.

        The lifetime runs in two calls, the last iteration apart (the same bytes as one call: the kernel keeps
        no state between iterations but the swarm's arrays, tested): the authors' eog log reads the counters
        in the pre-step of the lifetime's last iteration, L g + L - 1, before its agents and controllers act.
        """
        left = self.boundary()
        self.swarm.step(left - 1)
        self._read_eog()
        self.swarm.step(1)

    def _read_eog(self) -> None:
        """The eog cells of the generation now running, as the authors' log reads them (edqd.authors_record)."""
        st = self.swarm.state
        cells = eog_cells(st.tokens, st.max_dist, st.start, self.evolution.descriptor)
        self.authors.eog(self.generation - 1, cells, st.active)

    def boundary(self) -> int:
        """The next generation's boundary, both halves; return how many ordinary iterations its lifetime has left.

        Generation 0 has no boundary (``lifetime`` iterations left); every later one has its boundary
        iteration (``lifetime - 1`` left). Counts the generation as begun.
        """
        if self.generation == 0:
            self.generation = 1
            return self.config.lifetime
        self.collect_and_insert()
        return self.select_and_vary()

    def collect_and_insert(self) -> Behaviours:
        """First half of a boundary: collection, then every robot's insert (authors-code §9 step 3).

        Appends the ended lifetime's history row and returns its behaviours. After the last lifetime the
        run ends with this half alone (no selection), so the final maps hold the last lifetime's genomes.
        """
        sw, ev = self.swarm, self.evolution
        st = sw.state
        t0 = time.perf_counter()
        lifetime_start = st.start.copy()
        sw.boundary_collect()
        b = ev.behaviours(st.tokens, st.fitness, st.max_dist, st.active, sw.robot_pos, lifetime_start,
                          sw.config.token_values)
        ev.insert(b, st.genome)
        self.history.append(self._history_row(b))
        self.seconds_evolution += time.perf_counter() - t0
        return b

    def select_and_vary(self, after_selection: Callable[[Run], None] | None = None) -> int:
        """Second half of a boundary, after ``collect_and_insert``: selection and variation, then the moves.

        Selection and variation as authors-code §9 step 4, then the controllers and moves of the boundary
        iteration. Counts the generation as begun; returns the iterations left.

        ``after_selection(run)`` runs between selection and the controllers (the battery deploys a library's
        genome there, so that selection does not overwrite it).
        """
        sw, ev, lifetime = self.swarm, self.evolution, self.config.lifetime
        self.generation += 1
        st = sw.state
        t0 = time.perf_counter()
        # Q6: the paper's receivers hold a copy of each map as broadcast. Alg. 1 adds the executed genome to
        # the LocalMap at the end of the lifetime, before any robot selects, so the copy is taken after the
        # inserts and before any selection: no receiver sees another robot's selection (M3's absorbed
        # MemoryMap). A copy from before the inserts would leave every map empty at the first boundary.
        received = None if self.config.evo.received_maps_live else ev.maps.copy()
        ev.select(st.order, sw.iteration, sw.contacts(), st.genome, st.active, st.start, sw.robot_pos, st.max_dist,
                  received)
        sw.clear_contacts()
        if after_selection is not None:
            after_selection(self)
            ev.maps_written()  # it may have written the maps (the battery's deployment does)
        self.seconds_evolution += time.perf_counter() - t0
        sw.boundary_move()
        # the authors' elite-map update of this generation, if one falls in it: every later point of the
        # generation sees these LocalMaps (nothing in a lifetime writes them; edqd.authors_record)
        t0 = time.perf_counter()
        self.authors.after_boundary(self.generation - 1, ev.maps)
        self.seconds_evolution += time.perf_counter() - t0
        return lifetime - 1

    def _history_row(self, b: Behaviours) -> dict[str, float]:
        fit = b.fitness[b.active]
        sm = map_metrics(swarm_map_fitness(self.evolution.maps))
        return {
            "generation": len(self.history),
            "active": int(b.active.sum()),
            "n_occ": n_occ(b.cell, b.active, self.config.evo.n_bins),
            "mean_fitness": float(fit.mean()) if len(fit) else float("nan"),
            "max_fitness": float(fit.max()) if len(fit) else float("nan"),
            "tokens_group0": int(b.tokens[:, 0].sum()),
            "tokens_group1": int(b.tokens[:, 1].sum()),
            "swarm_map_coverage": sm["coverage"],
            "qd_score": sm["qd_score"],
        }

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue this run exactly: simulator arrays, maps, streams, history."""
        sw, ev = self.swarm, self.evolution
        return {
            "version": __version__,
            "digest": self.config.digest(),
            "treatment": self.treatment.name,
            "seed": self.seed,
            "generation": self.generation,
            "iteration": sw.iteration,
            "sim": {f.name: getattr(sw.state, f.name) for f in fields(SimState) if f.name not in CONTACT_FIELDS},
            "contacts": sw.contact_state(),
            "rng": {name: getattr(obj, attr).bit_generator.state for name, obj, attr in self._streams()},
            "maps": ev.maps.compact(),
            "memory": ev.memory.compact(),
            "sigma": ev.sigma,
            "birth": ev.birth,
            "history": self.history,
            "authors": self.authors.state_dict(),
        }

    def load_state_dict(self, d: dict[str, Any]) -> None:
        """Put back a ``state_dict``: the run goes on with the same bytes as if it had never stopped."""
        sw, ev = self.swarm, self.evolution
        if "contacts" not in d:
            raise RunFileError("a run state of an older edqd (its radio contacts are n x n matrices): it cannot be "
                               "continued; remove it and run again")
        upgrade_grid(d)
        for name, value in d["sim"].items():
            getattr(sw.state, name)[...] = value
        sw.load_contact_state(d["contacts"])
        for name, obj, attr in self._streams():
            getattr(obj, attr).bit_generator.state = d["rng"][name]
        ev.maps.load_compact(d["maps"])
        ev.memory.load_compact(d["memory"])
        ev.maps_written()
        ev.sigma[:] = d["sigma"]
        ev.birth[:] = d["birth"]
        self.generation = d["generation"]
        sw.iteration = d["iteration"]
        self.history = list(d["history"])
        if "authors" in d:
            self.authors.load_state_dict(d["authors"])
        else:  # a state of an edqd before the authors' measurements: they start here
            log.warning("a run state without the authors' measurements (an older edqd): authors.npz and %s "
                        "record generations %d on only", AUTHORS_HISTORY_FILE, self.generation)
            self.authors.start_at(self.generation)

    def _streams(self) -> list[tuple[str, Any, str]]:
        sw, ev = self.swarm, self.evolution
        return [("order", sw, "rng_order"), ("tokens", sw, "rng_tokens"), ("selection", ev, "rng_selection"),
                ("mutation", ev, "rng_mutation"), ("controller_init", ev, "rng_init")]


def upgrade_grid(d: dict[str, Any]) -> None:
    """A run state whose grid is linked lists per cell (written before the grid held slots) in today's form, in place.

    The conversion keeps the order of each cell's objects, so the run continues with the bytes it would have had.
    """
    sim = d.get("sim")
    if isinstance(sim, dict) and "head" in sim:
        sim.update(grid_from_lists(sim.pop("head"), sim.pop("nxt"), sim.pop("ocell"), sim["opos"]))


class ForeignStateError(ValueError):
    """A run state of another config (its arrays do not fit this one's), said in the config's own fields.

    ``there`` is the config it was written under where run.npz beside it records it (a finished run's
    final_state.npz), else None; ``digest`` is the state's config digest. A step that knows the config file
    names the preset whose digest or fields these are (edqd.steps._config.naming_the_preset).
    """

    def __init__(self, path: Path, d: dict[str, Any], here: RunConfig) -> None:
        """The error of state ``d`` read from ``path`` against this run's config ``here``."""
        self.path, self.digest, self.here = Path(path), str(d["digest"]), here
        self.there = _config_beside(self.path, self.digest)
        self.differences = _differences(self.there, d, here)
        super().__init__(self.message())

    def message(self, preset: str | None = None, config: str | None = None) -> str:
        """The one-line error; with ``preset`` (of the config file ``config``) it names the flags to pass."""
        where = f" (preset {preset} of {config})" if preset else ""
        todo = (f"pass --preset {preset}" + (f" --config {config}" if config else "") if preset else
                "pass the --config and --preset it was run with")
        return (f"{self.path}: written under another config{where} than this one: {'; '.join(self.differences)} "
                f"(config digest {self.digest} there, {self.here.digest()} here): {todo}")


def _config_beside(state: Path, digest: str) -> dict[str, Any] | None:
    """The config of run.npz beside ``state`` if it is the state's (its digest the same), else None."""
    try:
        text = read_run(state.parent / RUN_FILE).config_json
        there = json.loads(text)
    except (OSError, ValueError, RunFileError):  # no run.npz, or not a sound one: the arrays say less
        return None
    return there if isinstance(there, dict) and hashlib.sha256(text.encode()).hexdigest()[:16] == digest else None


def _flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """{"sim": {"n_robots": 20}} -> {"sim.n_robots": 20}: the names a config file's fields have."""
    out: dict[str, Any] = {}
    for key, v in d.items():
        out.update(_flat(v, f"{prefix}{key}.") if isinstance(v, dict) else {f"{prefix}{key}": v})
    return out


def _differences(there: dict[str, Any] | None, d: dict[str, Any], here: RunConfig, most: int = 4) -> list[str]:
    """'sim.n_robots 20 there, 200 here' per config field that differs: from run.npz's config, else the arrays."""
    mine = _flat(json.loads(json.dumps(here.simulation_dict())))
    if there is not None:
        theirs = _flat(there)
        shapes = ("sim.n_robots", "sim.token_counts")  # the fields that give the arrays their shapes, first
        keys = [k for k in sorted(set(theirs) | set(mine), key=lambda k: (k not in shapes, k))
                if theirs.get(k) != mine.get(k)]
        out = [f"{k} {json.dumps(theirs.get(k))} there, {json.dumps(mine.get(k))} here" for k in keys[:most]]
        return out + ([f"and {len(keys) - most} more"] if len(keys) > most else []) or ["the same fields"]
    sim = d["sim"] if isinstance(d["sim"], dict) else {}
    n = int(np.shape(sim.get("heading", ()))[0]) if np.ndim(sim.get("heading", ())) == 1 else -1
    t = int(np.shape(sim["opos"])[0]) - n if n >= 0 and np.ndim(sim.get("opos")) == 2 else -1
    out = [f"sim.n_robots {n} there, {here.sim.n_robots} here"] if n >= 0 and n != here.sim.n_robots else []
    tokens = sum(here.sim.token_counts)
    out += [f"{t} tokens there (sim.token_counts), {tokens} here"] if t >= 0 and t != tokens else []
    return out or ["its arrays have other shapes"]


def load_state(r: Run, state: Path | str) -> None:
    """Load a checkpoint.npz or final_state.npz of the run driver into ``r``, every part of it checked first.

    It must be of the same treatment and seed, with arrays of the same shapes (else ValueError; ForeignStateError,
    naming the config fields that differ, for a state of another config; RunFileError for a file that is not a
    readable or sound run state: see ``check_state``).

    A checkpoint whose config digest differs is loaded with a warning rather than refused: the digest
    also covers ``run.generations``, so a checkpoint of ``edqd run --generations N`` differs in it
    from the config file it was run with.
    """
    state = Path(state)
    try:
        d = load_state_file(state)
    except FileNotFoundError:
        raise FileNotFoundError(f"--state: {state}: no such file") from None
    if not {"digest", "treatment", "seed", "sim", "generation"} <= set(d):
        raise RunFileError(f"{state}: not a run checkpoint (checkpoint.npz of `edqd run`)")
    if (d["treatment"], d["seed"]) != (r.treatment.name, r.seed):
        raise ValueError(f"--state: {state} is a checkpoint of treatment {d['treatment']} seed {d['seed']}, "
                         f"not of {r.treatment.name} seed {r.seed}")
    st, sim_fields = r.swarm.state, {f.name for f in fields(SimState)}
    for name, value in d["sim"].items() if isinstance(d["sim"], dict) else ():
        want = getattr(st, name) if name in sim_fields else None
        if want is None or np.shape(value) != want.shape:
            raise ForeignStateError(state, d, r.config)
    same = d["digest"] == r.config.digest()
    if not same:
        log.warning("%s was written under config %s, not this config's %s (another run.generations, or "
                    "another setting): animating with this config", state, d["digest"], r.config.digest())
    load_checked(r, d, state, max_generation=None, lifetime=r.config.lifetime if same else None)


# ---------------------------------------------------------------------- a run state is checked before it is used
_FIXED_SHAPE = ("sim/", "sigma", "birth", "maps/fitness", "memory/fitness")
"""Arrays whose shape follows from the config (exactly the fresh run's); any other may differ in its first axis."""
_INF_ALLOWED = ("sim/sx", "sim/sy")  # +inf marks an object not in the arena (the grid's slots)
_HISTORY_INTS = ("generation", "active", "n_occ", "tokens_group0", "tokens_group1")  # integers in history.csv


def check_state(r: Run, d: dict[str, Any], path: Path, max_generation: int | None = None,
                lifetime: int | None = None) -> None:
    """Refuse a run state that does not fit ``r``: its keys, types, shapes, ranges and finiteness, before it is used.

    The form is that of ``r.state_dict()`` (a fresh run of this config), so a key added to ``state_dict`` is
    checked without code here: the same keys, for an array the same dtype and number of axes, and the same
    shape where it follows from the config (``_FIXED_SHAPE``; elsewhere all axes but the first). The indices
    that kernels follow unchecked (contacts, grid slots, update order, map entries) must be in range, floats
    finite (no NaN; +inf only where it marks an object outside the arena), the generation within
    ``0..max_generation`` with one history row per completed lifetime, and the iteration ``generation *
    lifetime`` when ``lifetime`` is given.

    Raises:
        RunFileError: naming ``path`` and the field, what was found and what is allowed.
    """
    def bad(field: str, msg: str) -> RunFileError:
        return RunFileError(f"{path}: {field}: {msg}; a damaged run state (remove it)")

    template = r.state_dict()
    _check_form(template, d, "", bad)
    g, it = d["generation"], d["iteration"]
    if g < 0 or (max_generation is not None and g > max_generation):
        raise bad("generation", f"got {g}, allowed: 0 to {max_generation}" if max_generation is not None
                  else f"got {g}, allowed: >= 0")
    if it < 0 or (lifetime is not None and it != g * lifetime):
        raise bad("iteration", f"got {it}, allowed: generation x lifetime = {g} x {lifetime}"
                  if lifetime is not None else f"got {it}, allowed: >= 0")
    hist = d["history"]
    if len(hist) != max(g - 1, 0):
        raise bad("history", f"{len(hist)} rows at generation {g}, allowed: {max(g - 1, 0)} (one per lifetime "
                  "evaluated)")
    n = r.config.sim.n_robots
    for i, row in enumerate(hist):
        if not isinstance(row, dict) or set(row) != set(HISTORY_COLUMNS):
            raise bad(f"history/{i}", f"got {row!r:.120}, allowed: a row of {list(HISTORY_COLUMNS)}")
        for c, v in row.items():
            top = n if c in ("active", "n_occ") else 2**63 - 1
            ok = (isinstance(v, int | np.integer) and 0 <= v <= top) if c in _HISTORY_INTS else (
                isinstance(v, float | np.floating))
            if isinstance(v, bool) or not ok:
                raise bad(f"history/{i}/{c}", f"got {v!r:.40}, allowed: " + (f"an integer 0 to {top}" if c in
                          _HISTORY_INTS else "a float"))
        if row["generation"] != i:
            raise bad(f"history/{i}/generation", f"got {row['generation']}, allowed: {i}")
    _walk_arrays(d, "", lambda where, a: _check_finite(where, a, bad))
    sim = d["sim"]
    n_obj = len(sim["opos"])
    n_cells = len(sim["gstart"]) - 1
    ranges = {"sid": (-1, n_obj), "ground": (-1, n_obj), "ocell": (0, n_cells), "tgroup": (0, 2),
              "gstart": (0, n_obj + 1)}
    for name, (lo, hi) in ranges.items():
        _check_range(f"sim/{name}", sim[name], lo, hi, bad)
    for name, size in (("sobj", n_obj), ("oslot", n_obj), ("order", n)):
        if not np.array_equal(np.sort(sim[name]), np.arange(size)):
            raise bad(f"sim/{name}", f"not a permutation of 0..{size - 1}")
    if not np.array_equal(sim["oslot"][sim["sobj"]], np.arange(n_obj)):
        raise bad("sim/oslot", "not the inverse of sim/sobj")
    if np.any(np.diff(sim["gstart"]) < 0) or sim["gstart"][-1] != n_obj:
        raise bad("sim/gstart", f"not non-decreasing up to {n_obj}")
    c = d["contacts"]
    if not len(c["receiver"]) == len(c["sender"]) == len(c["fitness"]):
        raise bad("contacts", "receiver, sender and fitness differ in length")
    for name in ("receiver", "sender"):
        _check_range(f"contacts/{name}", c[name], 0, n, bad)
    for name in ("maps", "memory"):
        m = d[name]
        filled = int(np.count_nonzero(m["fitness"] != -1))
        if m["index"].ndim != 1 or len(m["index"]) != filled:
            raise bad(f"{name}/index", f"{len(m['index'])} entries for {filled} filled cells")
        _check_range(f"{name}/index", m["index"], 0, len(m["entries"]), bad)
    a = d["authors"]  # the authors' measurements (edqd.authors_record): generations, counts, cells
    if a["eog_generation"] != g - 1:  # each lifetime records its eog cells; -1 before the first
        raise bad("authors/eog_generation", f"got {a['eog_generation']}, allowed: {g - 1} at generation {g}")
    if not 0 <= a["recorded_from"] <= g:
        raise bad("authors/recorded_from", f"got {a['recorded_from']}, allowed: 0 to {g}")
    _check_range("authors/eog_cell", a["eog_cell"], -1, r.config.evo.n_bins, bad)
    cells = r.config.evo.n_bins ** 2
    for name, hi in (("n_occ_eog", cells + 1), ("elite_update_iteration", 2**62), ("elite_changed", 2**62),
                     ("elite_filled_cells", cells + 1)):  # -1: nothing in that generation
        if len(a[name]) > g + 1:
            raise bad(f"authors/{name}", f"{len(a[name])} values at generation {g}, allowed: at most {g + 1}")
        _check_range(f"authors/{name}", a[name], -1, hi, bad)
    for name, obj, attr in r._streams():
        scratch = type(getattr(obj, attr).bit_generator)()
        try:
            scratch.state = d["rng"][name]
        except (TypeError, ValueError, KeyError, OverflowError) as e:
            raise bad(f"rng/{name}", f"not a state of {type(scratch).__name__} ({e})") from None
        ints = _ints_of(d["rng"][name])
        if (scratch.state != d["rng"][name] or any(not 0 <= v < 2**128 for _, v in ints)
                or any(k == "has_uint32" and v not in (0, 1) for k, v in ints)):
            raise bad(f"rng/{name}", f"values out of range for {type(scratch).__name__}")


def _check_form(want: Any, got: Any, where: str, bad: Callable[[str, str], RunFileError]) -> None:
    field = where or "/"
    if isinstance(want, np.ndarray):
        if not isinstance(got, np.ndarray) or got.dtype != want.dtype or got.ndim != want.ndim:
            desc = f"{got.dtype} {got.shape}" if isinstance(got, np.ndarray) else type(got).__name__
            raise bad(field, f"got {desc}, allowed: {want.dtype} with {want.ndim} axes")
        fixed = where.startswith(_FIXED_SHAPE[0]) or where in _FIXED_SHAPE
        if (got.shape != want.shape) if fixed else (got.shape[1:] != want.shape[1:]):
            raise bad(field, f"has shape {got.shape}, allowed: {want.shape if fixed else ('n', *want.shape[1:])}")
    elif isinstance(want, dict):
        if not isinstance(got, dict):
            raise bad(field, f"got a {type(got).__name__}, allowed: a dict")
        if set(got) != set(want):
            missing, extra = sorted(set(want) - set(got)), sorted(set(got) - set(want))
            raise bad(field, f"lacks {missing}" if missing else f"has keys no run state has: {extra}")
        for k in want:
            _check_form(want[k], got[k], f"{where}/{k}" if where else k, bad)
    elif isinstance(want, list | tuple):
        if not isinstance(got, type(want)):
            raise bad(field, f"got a {type(got).__name__}, allowed: a {type(want).__name__}")
    elif isinstance(want, bool | str):
        if type(got) is not type(want):
            raise bad(field, f"got {got!r:.80}, allowed: a {type(want).__name__}")
    elif isinstance(want, int | np.integer):
        if isinstance(got, bool) or not isinstance(got, int | np.integer):
            raise bad(field, f"got {got!r:.80}, allowed: an integer")
    elif isinstance(want, float | np.floating):
        if isinstance(got, bool) or not isinstance(got, int | float | np.integer | np.floating):
            raise bad(field, f"got {got!r:.80}, allowed: a number")


def _ints_of(x: Any, key: str = "") -> list[tuple[str, int]]:
    """(key, value) of every integer in a nested dict (a bit generator's state)."""
    if isinstance(x, dict):
        return [kv for k, v in x.items() for kv in _ints_of(v, str(k))]
    return [(key, int(x))] if isinstance(x, int | np.integer) and not isinstance(x, bool) else []


def _walk_arrays(x: Any, where: str, visit: Callable[[str, np.ndarray], None]) -> None:
    if isinstance(x, np.ndarray):
        visit(where, x)
    elif isinstance(x, dict):
        for k, v in x.items():
            _walk_arrays(v, f"{where}/{k}" if where else k, visit)
    elif isinstance(x, list | tuple):
        for i, v in enumerate(x):
            _walk_arrays(v, f"{where}/{i}", visit)


def _check_finite(where: str, a: np.ndarray, bad: Callable[[str, str], RunFileError]) -> None:
    if a.dtype.kind not in "fc":
        return
    ok = ~np.isnan(a) if where in _INF_ALLOWED else np.isfinite(a)
    if not ok.all():
        raise bad(where, f"{int(a.size - ok.sum())} values NaN or infinite, allowed: finite numbers")


def _check_range(where: str, a: np.ndarray, lo: int, hi: int, bad: Callable[[str, str], RunFileError]) -> None:
    if a.size and (a.min() < lo or a.max() >= hi):
        raise bad(where, f"values {a.min()} to {a.max()}, allowed: {lo} to {hi - 1}")


def load_checked(r: Run, d: dict[str, Any], path: Path, max_generation: int | None,
                 lifetime: int | None) -> None:
    """``check_state``, then the state into ``r``, then the maps it decoded checked too (finite, in range).

    A state that passes the checks but still fails to load (one the checks did not foresee) is a RunFileError
    naming ``path`` too, never a crash inside the simulator.
    """
    check_state(r, d, path, max_generation, lifetime)
    try:
        r.load_state_dict(d)
    except (ValueError, IndexError, KeyError, TypeError) as e:
        raise RunFileError(f"{path}: a damaged run state ({type(e).__name__}: {e}); remove it") from None
    ev = r.evolution
    for name, maps in (("maps", ev.maps), ("memory", ev.memory)):
        for key, arr in maps.as_dict().items():
            if arr.dtype.kind == "f" and not np.isfinite(arr).all():
                raise RunFileError(f"{path}: {name}/entries: its {key} holds NaN or infinite values, allowed: "
                                   "finite numbers; a damaged run state (remove it)")


# ---------------------------------------------------------------------- whose outputs a directory holds
OUTPUT_FILES = (RUN_FILE, RECORD_FILE, HISTORY_FILE, AUTHORS_FILE, AUTHORS_HISTORY_FILE, FINAL_STATE_FILE,
                CHECKPOINT_FILE)
"""Every file ``run`` writes into its directory (and, while writing, a temporary file beside each)."""


class OutputDirError(ValueError):
    """``--out`` holds outputs of another run (or ones that say not whose they are); the message says which."""


class RunLockedError(OutputDirError):
    """Another `edqd run` holds ``--out``'s lock; the message names it (pid, host, start)."""


def _owner_of_npz(path: Path) -> tuple[str, int, str]:
    """(treatment, seed, config digest) that a run.npz records: its config_json is what the digest hashes."""
    rec = read_run(path)
    return rec.treatment, rec.seed, hashlib.sha256(rec.config_json.encode()).hexdigest()[:16]


def _owner_of_state(path: Path) -> tuple[str, int, str]:
    """(treatment, seed, config digest) of a checkpoint.npz or final_state.npz from its header; RunFileError if not."""
    d = read_header(path)  # RunFileError names the file: unreadable, a pickle, not a run state
    if not isinstance(d, dict) or not {"digest", "treatment", "seed"} <= set(d):
        raise RunFileError(f"{path}: not a run state of `edqd run`")
    return str(d["treatment"]), int(d["seed"]), str(d["digest"])


def _owner_of_record(path: Path) -> tuple[str, int, str] | None:
    """(treatment, seed, config digest) that a run.json records; None if there is none or it is unreadable.

    An unreadable record is only the note of a finished run, made again with it (never trusted: the run is not
    complete without it).
    """
    if not path.exists():
        return None
    try:
        rec = json.loads(path.read_text()[: 1 << 20])
        return str(rec["treatment"]), int(rec["seed"]), str(rec["config_digest"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        log.warning("ignoring %s: unreadable (%s: %s); this run writes it again", path, type(e).__name__, e)
        return None


def _describe(owner: tuple[str, int, str]) -> str:
    return f"{owner[0]} seed {owner[1]} (config {owner[2]})"


def check_out(out: Path, this: tuple[str, int, str]) -> tuple[bool, bool]:
    """Refuse, before any work, a directory holding another run's outputs; say what it holds of this run.

    The files record whose they are: run.npz its treatment, seed and config (the config digest is the hash
    of its ``config_json``), checkpoint.npz and final_state.npz the same in their header; history.csv is
    vouched for by the others (and so are authors.npz and authors_history.csv), and run.json records its rows
    and hash. Returns ``(complete, resumable)``: this run's run.npz, run.json, final_state.npz, the authors'
    files and a history.csv that matches run.json are all there; a checkpoint of this run is there. An
    unreadable checkpoint is only lost time (one warning, it is replaced); an unreadable run.npz or
    final_state.npz might be anyone's (refused). A history.csv that does not match its run.json is a damaged
    output (one warning; the run is made again, the same bytes).

    Raises:
        OutputDirError: a pickled run state of an older edqd (never read), a file of another run, an unreadable
            run.npz or final_state.npz, or a history.csv that no file beside it says is this run's.
    """
    old = [name for name in OLD_STATE_FILES if (out / name).exists()]
    if old:
        raise OutputDirError(f"--out {out}: holds {', '.join(old)}, {PICKLE_ADVICE}: remove {' and '.join(old)} "
                             f"(the run then starts again from generation 0, or finds its finished outputs)")
    owners: dict[str, tuple[str, int, str]] = {}
    for name in (RUN_FILE, FINAL_STATE_FILE, CHECKPOINT_FILE):
        path = out / name
        if not path.exists():
            continue
        try:
            owners[name] = _owner_of_npz(path) if name == RUN_FILE else _owner_of_state(path)
        except RunFileError as e:
            if name == CHECKPOINT_FILE:
                log.warning("ignoring %s; this run starts from generation 0 and replaces it", e)
                continue
            raise OutputDirError(f"--out {out}: {e}; it may be another run's, so it is left alone: remove it to "
                                 f"run {_describe(this)} there, or choose another --out") from None
    record = _owner_of_record(out / RECORD_FILE)
    if record is not None:
        owners[RECORD_FILE] = record
    others = {name: o for name, o in owners.items() if o != this}
    vouched = [name for name in (HISTORY_FILE, AUTHORS_FILE, AUTHORS_HISTORY_FILE) if (out / name).exists()]
    if others:
        held = "; ".join(f"{name} of {_describe(o)}" for name, o in others.items())
        hint = ("rerun with that config to resume or keep it" if {o[:2] for o in others.values()} == {this[:2]}
                else "choose another --out")
        remove = [*others, *vouched]
        raise OutputDirError(f"--out {out}: holds {held}, not of {_describe(this)}: {hint}, or remove "
                             f"{', '.join(remove)} to replace it")
    if vouched and not owners:
        raise OutputDirError(f"--out {out}: holds a {vouched[0]} that no {RUN_FILE}, {FINAL_STATE_FILE} or "
                             f"{CHECKPOINT_FILE} says is of {_describe(this)}: choose another --out, or remove it")
    complete = {RUN_FILE, FINAL_STATE_FILE, RECORD_FILE} <= set(owners) and len(vouched) == 3
    if complete:
        try:
            check_history(out / HISTORY_FILE)
        except RunFileError as e:
            log.warning("%s: the run is made again (the same bytes)", e)
            complete = False
    return complete, CHECKPOINT_FILE in owners


# ---------------------------------------------------------------------- one writer per directory
@contextmanager
def locked(out: Path, this: tuple[str, int, str]) -> Iterator[None]:
    """Hold ``out``'s lock (``LOCK_FILE``, flock) for the block: one `edqd run` writes a directory at a time.

    A second run into the same directory fails at once with RunLockedError naming the holder (pid, host,
    start, what it runs). The lock goes with the process (the kernel drops it, even after kill -9), so a stale
    lock file never blocks; the file is removed when the run ends. The inode is checked after locking, so that
    a lock taken on a file its holder has just removed does not count.
    """
    path = out / LOCK_FILE
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise OSError(e.errno, f"{path}: cannot make the run's lock file ({e.strerror})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise RunLockedError(f"--out {out}: another `edqd run` is writing it ({_holder(path)}; lock {path}): "
                                 "wait for it to end, or choose another --out") from None
        except BaseException:
            os.close(fd)
            raise
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # its holder removed it as we locked it: lock the file that is there now
    try:
        info = {"pid": os.getpid(), "host": socket.gethostname(),
                "start": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "run": _describe(this)}
        try:
            os.ftruncate(fd, 0)
            os.write(fd, (json.dumps(info) + "\n").encode())
        except OSError as e:
            raise OSError(e.errno, f"{path}: cannot write the run's lock file ({e.strerror})") from None
        yield
    finally:
        try:
            path.unlink(missing_ok=True)
        finally:
            os.close(fd)


def _holder(path: Path) -> str:
    """Who holds the lock, as its file says: 'pid 12 on host h since 2026-...Z (EDQD-M2 seed 0 ...)'."""
    try:
        info = json.loads(path.read_text()[:4096])
        return f"pid {info['pid']} on host {info['host']} since {info['start']}, {info['run']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "a process that has not yet written its name"


# ---------------------------------------------------------------------- the driver
def run(config: RunConfig, treatment_name: str, seed: int, out: Path | str) -> Path:
    """Perform one whole run into directory ``out`` and return the path of its run.npz.

    Resumes from ``out/checkpoint.npz`` if one of the same run exists (checked first: a damaged one is
    warned about and the run starts from generation 0); does nothing if the run is complete there. Writes
    history.csv, run.json (its row count and hash), authors_history.csv and authors.npz, then run.npz (all
    atomically; run.npz last, so it marks a finished run) and removes the checkpoint. Keeps
    ``out/final_state.npz``, the state before the final generation: with ``load_state`` and ``step_generation``
    it replays that lifetime exactly (animations, the robustness experiment). Holds ``out``'s lock throughout
    (``locked``). Before any simulation: ValueError for a bad treatment or seed or an unusable ``out``,
    OutputDirError if ``out`` holds another run's outputs (see ``check_out``) or another run holds its lock;
    temporary files that killed writes of this run left behind are removed. SIGINT and SIGTERM stop it at the
    next generation (``deferred_signals``), leaving its last checkpoint and no temporary or lock file; SIGTERM
    still ends the process by the signal.
    """
    t0 = time.perf_counter()
    this = (treatment(treatment_name).name, check_seed(seed), config.digest())
    out = check_out_dir(out)
    made = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OSError(e.errno, f"--out {out}: cannot make the directory ({e.strerror})") from None
    try:
        with deferred_signals() as signals, locked(out, this):
            return _run_locked(config, treatment_name, seed, out, this, t0, signals)
    except BaseException:
        for p in made:  # a run refused before it wrote anything leaves no directory behind, as before the lock
            try:
                p.rmdir()
            except OSError:
                break
        raise


def _run_locked(config: RunConfig, treatment_name: str, seed: int, out: Path, this: tuple[str, int, str],
                t0: float, signals: DeferredSignals) -> Path:
    complete, resumable = check_out(out, this)
    for name in OUTPUT_FILES:
        for tmp in remove_stale_tmp(out / name):
            log.info("removed %s, left by a killed write", tmp)
    ckpt = out / CHECKPOINT_FILE
    if complete:
        ckpt.unlink(missing_ok=True)  # this run's, left if it was killed after writing run.npz
        log.info("%s seed %d is complete in %s: nothing to do (remove %s to run it again)", this[0], this[1],
                 out, RUN_FILE)
        return out / RUN_FILE
    r = Run(config, treatment_name, seed)  # places the swarm
    n_gen = config.generations
    if resumable:
        try:
            load_checked(r, load_state_file(ckpt), ckpt, max_generation=n_gen - 1, lifetime=config.lifetime)
            log.info("resumed %s seed %d from %s at generation %d", r.treatment.name, r.seed, ckpt, r.generation)
        except RunFileError as e:
            log.warning("ignoring %s; this run starts from generation 0 and replaces it", e)
            r = Run(config, treatment_name, seed)
    log.info("run %s seed %d: %d robots, %d generations of %d iterations, config %s", r.treatment.name, r.seed,
             config.sim.n_robots, n_gen, config.lifetime, config.digest())
    g_start, t_start = r.generation, time.perf_counter()
    while r.generation < n_gen:
        signals.check()  # SIGINT, SIGTERM: here, between generations, never inside a kernel or a write
        if r.generation == n_gen - 1:  # kept: replaying the last lifetime from it continues the run exactly
            save_state(out / FINAL_STATE_FILE, r.state_dict())
        r.step_generation()
        g = r.generation
        if g % config.checkpoint_every == 0 and g < n_gen:
            save_state(ckpt, r.state_dict())
        if g % config.log_every == 0 or g == n_gen:
            h = r.history[-1] if r.history else None
            el = time.perf_counter() - t_start
            eta = el / (g - g_start) * (n_gen - g) if g > g_start else float("nan")
            line = f"{g}/{n_gen} generations run ({'0' if g == 1 else f'0-{g - 1}'})"  # `edqd progress` reads it
            if h is not None:  # a lifetime is evaluated at the boundary that ends it: here the one before the last
                line += f"; {_evaluated(h)}"
            log.info("%s; elapsed %.1fs, eta %.1fs", line, el, eta)
    b = r.collect_and_insert()
    write_outputs(r, b, out)
    log.info("%s, the last of generations 0-%d (history.csv's last row; run.npz holds its behaviours)",
             _evaluated(r.history[-1]), n_gen - 1)
    ckpt.unlink(missing_ok=True)
    if signals.pending:
        log.info("signal %d arrived as the run finished: its outputs are whole", signals.pending[0])
    log.info("done in %.1fs: %s", time.perf_counter() - t0, out / RUN_FILE)
    return out / RUN_FILE


def _evaluated(h: dict[str, float]) -> str:
    """A history row in the log: its generation by history.csv's number (0 to G-1, docs/metrics.md)."""
    return (f"generation {h['generation']} evaluated: active {h['active']}, n_occ {h['n_occ']}, "
            f"mean fitness {h['mean_fitness']:.2f}")


def history_csv(rows: list[dict[str, float]]) -> str:
    """The history as CSV text: a column of integers as integers, any other as ``%.6g``, NaN as empty.

    The bytes pandas' ``DataFrame(rows).to_csv(index=False, float_format="%.6g")`` writes (tested), without
    importing pandas into every run job (30 MB of memory and most of a second of start-up each).
    """
    ints = {c: all(isinstance(row[c], (int, np.integer)) and not isinstance(row[c], bool) for row in rows)
            for c in HISTORY_COLUMNS}

    def cell(v: float, is_int: bool) -> str:
        if is_int:
            return str(int(v))
        return "" if math.isnan(v) else f"{v:.6g}"

    lines = [",".join(HISTORY_COLUMNS)]
    lines += [",".join(cell(row[c], ints[c]) for c in HISTORY_COLUMNS) for row in rows]
    return "\n".join(lines) + "\n"


def write_outputs(r: Run, b: Behaviours, out: Path) -> None:
    """history.csv, run.json, authors_history.csv and authors.npz, then run.npz (README, "One run").

    run.json (``edqd.record.write_record``) holds history.csv's row count and hash, which every reader of
    history.csv checks; run.npz is written last and stays the file that marks a finished run, its bytes as they
    were.
    """
    text = history_csv(r.history).encode()
    atomic_write_bytes(out / HISTORY_FILE, text)
    write_record(out / RECORD_FILE, history_record(text, r.treatment.name, r.seed, r.config.digest(), r.generation))
    authors_record(r.authors, r.evolution.maps, r.treatment.name, r.seed, r.generation).write(out)
    ev, st = r.evolution, r.swarm.state
    sm = ev.swarm_map()
    RunRecord(
        localmap_fitness=ev.maps.fitness,
        localmap_position=ev.maps.position,
        active=b.active,
        behaviour_position=b.position,
        behaviour_cell=b.cell,
        behaviour_fitness=b.fitness,
        behaviour_tokens=b.tokens,
        **{f"swarm_map_{name}": arr[0] for name, arr in sm.as_dict().items()},
        genome=st.genome.astype(np.float32),
        sigma=ev.sigma,
        treatment=r.treatment.name,
        seed=r.seed,
        generations=r.generation,
        config_json=json.dumps(r.config.simulation_dict(), sort_keys=True),  # not the bookkeeping
    ).write(out / RUN_FILE)


__all__ = ["Run", "RunConfig", "RunFileError", "ForeignStateError", "OutputDirError", "RunLockedError", "check_out",
           "check_state", "OUTPUT_FILES", "run", "history_csv", "load_state", "load_checked", "locked", "write_outputs",
           "CHECKPOINT_FILE", "FINAL_STATE_FILE", "LOCK_FILE", "OLD_STATE_FILES", "RECORD_FILE", "HISTORY_COLUMNS",
           "RUN_FILE", "RUN_KEYS", "RunRecord", "read_run"]
