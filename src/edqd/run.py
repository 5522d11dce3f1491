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

import hashlib
import json
import logging
import math
import pickle
import time
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from edqd import __version__
from edqd._io import (
    RunFileError,
    atomic_write_bytes,
    check_out_dir,
    load_pickle,
    remove_stale_tmp,
    save_pickle,
)
from edqd._rng import check_seed
from edqd.authors_record import AUTHORS_FILE, AUTHORS_HISTORY_FILE, AuthorsLog, authors_record, eog_cells
from edqd.config import RunConfig
from edqd.evo import Behaviours, Evolution, treatment
from edqd.maps import map_metrics, n_occ, swarm_map_fitness
from edqd.record import RUN_FILE, RUN_KEYS, RunRecord, read_run
from edqd.sim import CONTACT_FIELDS, SimState, Swarm, grid_from_lists

log = logging.getLogger("edqd.run")

HISTORY_FILE = "history.csv"
CHECKPOINT_FILE = "checkpoint.pkl"
FINAL_STATE_FILE = "final_state.pkl"  # the state before the final generation (kept)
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


def load_state(r: Run, state: Path | str) -> None:
    """Load a checkpoint.pkl or final_state.pkl of the run driver into ``r``.

    It must be of the same treatment and seed, with arrays of the same shapes (else ValueError;
    RunFileError for a file that is not a readable run state).

    A checkpoint whose config digest differs is loaded with a warning rather than refused: the digest
    also covers ``run.generations``, so a checkpoint of ``edqd run --generations N`` differs in it
    from the config file it was run with.
    """
    state = Path(state)
    try:
        d = load_pickle(state)
    except FileNotFoundError:
        raise FileNotFoundError(f"--state: {state}: no such file") from None
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError, IndexError, ValueError, TypeError) as e:
        raise RunFileError(f"{state}: not a readable checkpoint ({e})") from e
    if not isinstance(d, dict) or not {"digest", "treatment", "seed", "sim", "generation"} <= set(d):
        raise RunFileError(f"{state}: not a run checkpoint (checkpoint.pkl of `edqd run`)")
    if (d["treatment"], d["seed"]) != (r.treatment.name, r.seed):
        raise ValueError(f"--state: {state} is a checkpoint of treatment {d['treatment']} seed {d['seed']}, "
                         f"not of {r.treatment.name} seed {r.seed}")
    st = r.swarm.state
    upgrade_grid(d)
    for name, value in d["sim"].items():
        want = getattr(st, name, None)
        if want is None or np.shape(value) != want.shape:
            raise ValueError(f"--state: {state}: sim.{name} has shape {np.shape(value)}, this config's "
                             f"{None if want is None else want.shape}: a checkpoint of another config")
    if d["digest"] != r.config.digest():
        log.warning("%s was written under config %s, not this config's %s (another run.generations, or "
                    "another setting): animating with this config", state, d["digest"], r.config.digest())
    r.load_state_dict(d)


# ---------------------------------------------------------------------- whose outputs a directory holds
OUTPUT_FILES = (RUN_FILE, HISTORY_FILE, AUTHORS_FILE, AUTHORS_HISTORY_FILE, FINAL_STATE_FILE, CHECKPOINT_FILE)
"""Every file ``run`` writes into its directory (and, while writing, a temporary file beside each)."""


class OutputDirError(ValueError):
    """``--out`` holds outputs of another run (or ones that say not whose they are); the message says which."""


def _owner_of_npz(path: Path) -> tuple[str, int, str]:
    """(treatment, seed, config digest) that a run.npz records: its config_json is what the digest hashes."""
    rec = read_run(path)
    return rec.treatment, rec.seed, hashlib.sha256(rec.config_json.encode()).hexdigest()[:16]


def _owner_of_state(path: Path) -> tuple[str, int, str]:
    """(treatment, seed, config digest) of a checkpoint.pkl or final_state.pkl; RunFileError if unreadable."""
    try:
        d = load_pickle(path)
    except Exception as e:  # any damage: truncated, not a pickle, a pickle of something else
        raise RunFileError(f"{path}: unreadable ({type(e).__name__}: {e})") from e
    if not isinstance(d, dict) or not {"digest", "treatment", "seed"} <= set(d):
        raise RunFileError(f"{path}: not a run state of `edqd run`")
    return str(d["treatment"]), int(d["seed"]), str(d["digest"])


def _describe(owner: tuple[str, int, str]) -> str:
    return f"{owner[0]} seed {owner[1]} (config {owner[2]})"


def check_out(out: Path, this: tuple[str, int, str]) -> tuple[bool, bool]:
    """Refuse, before any work, a directory holding another run's outputs; say what it holds of this run.

    The files record whose they are: run.npz its treatment, seed and config (the config digest is the hash
    of its ``config_json``), checkpoint.pkl and final_state.pkl the same in their state; history.csv is
    vouched for by the others (and authors.npz, authors_history.csv). Returns ``(complete, resumable)``: this
    run's run.npz, history.csv, final_state.pkl and the authors' files are all there; a checkpoint of this run
    is there. An unreadable checkpoint is only lost time (one warning, it is replaced); an unreadable run.npz
    or final_state.pkl might be anyone's (refused).

    Raises:
        OutputDirError: a file of another run, an unreadable run.npz or final_state.pkl, or a history.csv
            that no file beside it says is this run's.
    """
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
    complete = {RUN_FILE, FINAL_STATE_FILE} <= set(owners) and len(vouched) == 3
    return complete, CHECKPOINT_FILE in owners


# ---------------------------------------------------------------------- the driver
def run(config: RunConfig, treatment_name: str, seed: int, out: Path | str) -> Path:
    """Perform one whole run into directory ``out`` and return the path of its run.npz.

    Resumes from ``out/checkpoint.pkl`` if one of the same run exists; does nothing if the run is
    complete there. Writes history.csv, authors_history.csv and authors.npz, then run.npz (all atomically;
    run.npz last, so it marks a finished run) and removes the checkpoint. Keeps ``out/final_state.pkl``, the
    state before the final generation: with ``load_state`` and ``step_generation`` it replays that lifetime
    exactly (animations, the robustness experiment). Before any simulation: ValueError for a bad treatment or seed or an
    unusable ``out``, OutputDirError if ``out`` holds another run's outputs (see ``check_out``); temporary
    files that killed writes of this run left behind are removed.
    """
    t0 = time.perf_counter()
    this = (treatment(treatment_name).name, check_seed(seed), config.digest())
    out = check_out_dir(out)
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
    if resumable:
        r.load_state_dict(load_pickle(ckpt))
        log.info("resumed %s seed %d from %s at generation %d", r.treatment.name, r.seed, ckpt, r.generation)
    n_gen = config.generations
    log.info("run %s seed %d: %d robots, %d generations of %d iterations, config %s", r.treatment.name, r.seed,
             config.sim.n_robots, n_gen, config.lifetime, config.digest())
    g_start, t_start = r.generation, time.perf_counter()
    while r.generation < n_gen:
        if r.generation == n_gen - 1:  # kept: replaying the last lifetime from it continues the run exactly
            save_pickle(out / FINAL_STATE_FILE, r.state_dict())
        r.step_generation()
        g = r.generation
        if g % config.checkpoint_every == 0 and g < n_gen:
            save_pickle(ckpt, r.state_dict())
        if g % config.log_every == 0 or g == n_gen:
            h = r.history[-1] if r.history else None
            el = time.perf_counter() - t_start
            eta = el / (g - g_start) * (n_gen - g) if g > g_start else float("nan")
            line = f"{g}/{n_gen} generations run"
            if h is not None:  # a lifetime is evaluated at the boundary that ends it
                line += (f"; generation {h['generation']}: active {h['active']}, n_occ {h['n_occ']}, "
                         f"mean fitness {h['mean_fitness']:.2f}")
            log.info("%s; elapsed %.1fs, eta %.1fs", line, el, eta)
    b = r.collect_and_insert()
    write_outputs(r, b, out)
    ckpt.unlink(missing_ok=True)
    log.info("done in %.1fs: %s", time.perf_counter() - t0, out / RUN_FILE)
    return out / RUN_FILE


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
    """history.csv, authors_history.csv and authors.npz, then run.npz (README, "One run"; last: it marks the end)."""
    atomic_write_bytes(out / HISTORY_FILE, history_csv(r.history).encode())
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


__all__ = ["Run", "RunConfig", "RunFileError", "OutputDirError", "check_out", "OUTPUT_FILES", "run", "history_csv",
           "load_state", "write_outputs", "FINAL_STATE_FILE", "HISTORY_COLUMNS", "RUN_FILE", "RUN_KEYS", "RunRecord",
           "read_run"]
