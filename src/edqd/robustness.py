"""The robustness experiment: a run's final swarm in a changed world (the paper's "future proof" swarm).

The paper evolves diversity so that the swarm copes when, say, one token colour disappears, and names
that test as its next step (Discussion). After a run ends, every token of one colour vanishes and never
respawns (optionally its count moves to the other colour). Two responses are measured:

1. Online adaptation: evolution goes on from the run's final state for K generations in the changed
   world. The run's ``final_state.npz`` is the state before its final generation; replaying that
   generation gives the run's last history row exactly (checked), its boundary's first half
   (collection, inserts) follows, then the change, then selection and the K lifetimes after it.
2. Library reuse: every genome of the final swarm-map (EDQD) or every expressed genome (mEDEA-fps) is
   evaluated for one lifetime in the changed world, with no evolution: in batches of swarm size, each
   robot running one genome of the library, on a freshly placed arena. A short last batch is filled up
   with genomes from the library's start whose results are not counted, so the density stays the same.

Nothing here writes into the run's directory: the normal outputs are the same with or without it.
"""

from __future__ import annotations

import io
import json
import logging
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from edqd._io import atomic_write_bytes
from edqd._rng import experiment_stream
from edqd.config import RunConfig
from edqd.maps import EMPTY, flat_cells
from edqd.record import RUN_FILE, RunRecord, read_history_bytes, read_run
from edqd.run import FINAL_STATE_FILE, HISTORY_COLUMNS, HISTORY_FILE, Run, load_state
from edqd.sim import Swarm

log = logging.getLogger("edqd.robustness")

ADAPTATION_FILE = "adaptation.csv"
LIBRARY_FILE = "library.csv"
EXPERIMENT_FILE = "experiment.json"
GROUP_NAMES = ("green", "red")  # token group 0 is displayed green, group 1 red (authors-code §1, Q22)
LEVEL_COLUMNS = ("best_fitness", "top10_fitness")
"""Per lifetime, beside the history's swarm mean: the best robot and the top 10 % (``swarm_levels``, issue 34)."""
ADAPTATION_COLUMNS = ("generation", "since_change", *(c for c in HISTORY_COLUMNS if c != "generation"),
                      *LEVEL_COLUMNS)
TOP_SHARE = 0.1
"""The share of the swarm whose mean is ``top10_fitness`` (the paper: "a subset of the swarm can continue to
function")."""
LIBRARY_COLUMNS = ("genome", "source", "cell", "fitness_before", "fitness", "tokens_group0", "tokens_group1")


class ReplayError(RuntimeError):
    """A final state that does not replay the run's final generation (another simulator or config)."""


def check_group(group: object) -> int:
    """The token group that vanishes: 0 (green) or 1 (red); a name of GROUP_NAMES is accepted too."""
    if isinstance(group, str) and group in GROUP_NAMES:
        return GROUP_NAMES.index(group)
    if isinstance(group, bool) or not isinstance(group, int | np.integer) or group not in (0, 1):
        raise ValueError(f"vanish: got {group!r}, allowed: 0, 1, {GROUP_NAMES[0]!r} or {GROUP_NAMES[1]!r}")
    return int(group)


def swarm_levels(fitness: np.ndarray, active: np.ndarray, top_share: float = TOP_SHARE) -> dict[str, float]:
    """The swarm's mean, best robot and top ``top_share`` of one lifetime, every robot of the swarm counted.

    ``mean_fitness`` is the history's (over active robots; NaN when none is active). ``best_fitness`` and
    ``top10_fitness`` count an inactive robot as 0, so a lifetime with no active robot is 0, not NaN (such a
    run is kept, not dropped), and the top share is ceil(top_share x n_robots) robots in every treatment, the
    same subset size whatever the number active: like with like.
    """
    f = np.where(np.asarray(active, bool), np.asarray(fitness, np.float64), 0.0)
    n_act = int(np.count_nonzero(active))
    k = max(1, math.ceil(top_share * f.size - 1e-9))
    top = np.sort(f)[::-1][:k]
    return {"mean_fitness": float(f[np.asarray(active, bool)].mean()) if n_act else float("nan"),
            "best_fitness": float(top[0]) if f.size else 0.0, "top10_fitness": float(top.mean()) if f.size else 0.0,
            "active": n_act}


def _check_generations(k: object) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ValueError(f"generations: got {k!r}, allowed: an integer >= 1")
    return int(k)


# --------------------------------------------------------------------------------------------- adaptation
def adapt(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, group: int, generations: int,
          move_to_other: bool = False) -> pd.DataFrame:
    """Online adaptation: evolution continues for ``generations`` lifetimes after ``group`` vanishes.

    Returns one row per lifetime after the change (ADAPTATION_COLUMNS): ``generation`` continues the
    run's numbering, ``since_change`` counts from 0 (the first lifetime in the changed world).

    Raises:
        ValueError: bad group or generations, or a final state of another treatment or seed.
        ReplayError: the final state does not replay the run's last generation.
        RunFileError / FileNotFoundError: a missing, unreadable or damaged final_state.npz or history.csv.
    """
    group = check_group(group)

    def vanish(swarm: Swarm) -> str:
        removed = swarm.remove_token_group(group, move_to_other)
        return (f"{removed} {GROUP_NAMES[group]} tokens vanish"
                + (" (their count respawns as the other colour)" if move_to_other else ""))

    return adapt_after(config, treatment, seed, run_dir, vanish, generations)


def adapt_after(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Callable[[Swarm], str],
                generations: int, after_selection: Callable[[Run], None] | None = None,
                logger: logging.Logger = log) -> pd.DataFrame:
    """The run's final generation replayed, the world changed, then ``generations`` lifetimes of evolution.

    The replay is checked against the run's history; ``change(swarm)`` is applied at the boundary after it (it
    returns what happened, for the log); ``after_selection`` runs once, after the first selection in the changed
    world (the battery's deployment).

    One implementation for the robustness experiment and the battery (edqd.battery.adapt), so that a vanish
    there is this experiment's, byte for byte. Returns the ADAPTATION_COLUMNS rows; raises as ``adapt``.
    The rows' ``attrs["before"]`` holds ``swarm_levels`` of the replayed final lifetime (the run's own level
    before the change, for the relative metrics of the best robot and the top 10 %).

    The best robot and the top 10 % of each lifetime come from every robot's fitness, which the run's history
    does not keep: this Run's ``collect_and_insert`` is wrapped to read each lifetime's behaviours as it
    returns them (edqd.run is unchanged, so a run's own files keep their bytes).
    """
    generations = _check_generations(generations)
    run_dir = Path(run_dir)
    r = Run(config, treatment, seed)
    load_state(r, run_dir / FINAL_STATE_FILE)
    g_last = r.generation  # index of the run's final lifetime
    r.step_generation()
    levels: list[dict[str, float]] = []  # from the replayed final lifetime on
    collect = r.collect_and_insert

    def collect_and_record():
        b = collect()
        levels.append(swarm_levels(b.fitness, b.active))
        return b

    r.collect_and_insert = collect_and_record  # type: ignore[method-assign]
    r.collect_and_insert()
    _check_replay(r.history[-1], run_dir / HISTORY_FILE, g_last)
    what = change(r.swarm)
    logger.info("%s seed %d: after generation %d, %s; %d generations of evolution follow", r.treatment.name, r.seed,
                g_last, what, generations)
    t0 = time.perf_counter()
    r.swarm.step(r.select_and_vary(after_selection))
    for k in range(1, generations):
        r.step_generation()
        if k % max(1, generations // 10) == 0:
            h = r.history[-1]
            logger.info("adaptation %d/%d: generation %d mean fitness %.2f, active %d, n_occ %d; elapsed %.1fs", k,
                        generations, h["generation"], h["mean_fitness"], h["active"], h["n_occ"],
                        time.perf_counter() - t0)
    r.collect_and_insert()
    rows = pd.DataFrame(r.history[g_last + 1:], columns=list(HISTORY_COLUMNS))
    rows.insert(1, "since_change", np.arange(len(rows)))
    assert len(rows) == generations
    assert len(levels) == generations + 1
    for c in LEVEL_COLUMNS:
        rows[c] = [lv[c] for lv in levels[1:]]
    rows = rows[list(ADAPTATION_COLUMNS)]
    rows.attrs["before"] = levels[0]
    return rows


def _check_replay(row: dict[str, float], history_path: Path, generation: int) -> None:
    """The replayed final lifetime must be the run's: same active count, n_occ and fitness."""
    hist = pd.read_csv(io.BytesIO(read_history_bytes(history_path)))
    if len(hist) != generation + 1:
        raise ReplayError(f"{history_path}: {len(hist)} rows, but the final state is before generation {generation}")
    ref = hist.iloc[-1]
    same = (int(ref["active"]) == row["active"] and int(ref["n_occ"]) == row["n_occ"]
            and math.isclose(float(ref["mean_fitness"]), row["mean_fitness"], rel_tol=1e-5, abs_tol=1e-9))
    if not same:
        raise ReplayError(f"{history_path.parent}: replaying the final state gives generation {generation} with "
                          f"active {row['active']}, n_occ {row['n_occ']}, mean fitness {row['mean_fitness']:.6g}; "
                          f"the run had {int(ref['active'])}, {int(ref['n_occ'])}, {float(ref['mean_fitness']):.6g}. "
                          "Was the run made by another simulator version or config?")


# --------------------------------------------------------------------------------------------- the library
def library(record: RunRecord) -> tuple[np.ndarray, pd.DataFrame]:
    """The genomes a swarm could fall back on: (genomes, one row per genome: source, cell, fitness_before).

    EDQD: every filled cell of the final swarm-map (its best genome per cell). mEDEA-fps, which keeps no
    map: every expressed genome, i.e. the genome of every robot active in the final lifetime. ``cell``
    is the flat index of the run's map (``edqd.maps.flat_cells``); genomes are run.npz's float32 copies.
    """
    if record.treatment.startswith("EDQD"):
        fit = record.swarm_map_fitness.reshape(-1)
        cells = np.flatnonzero(fit != EMPTY)
        genomes = record.swarm_map_genome.reshape(len(fit), -1)[cells]
        meta = pd.DataFrame({"source": "swarm-map", "cell": cells, "fitness_before": fit[cells]})
    else:
        robots = np.flatnonzero(record.active)
        genomes = record.genome[robots]
        meta = pd.DataFrame({"source": "expressed", "cell": flat_cells(record.behaviour_cell[robots], record.n_bins),
                             "fitness_before": record.behaviour_fitness[robots]})
    return np.asarray(genomes, np.float64), meta


def _batch_seed(seed: int, group: int, batch: int) -> int:
    """A seed of its own for each batch's arena, apart from every run's streams."""
    return int(np.random.SeedSequence((seed, 0x11B, group, batch)).generate_state(1)[0])


def evaluate_genomes(config: RunConfig, treatment: str, genomes: np.ndarray, batch_seed: Callable[[int], int],
                     change: Callable[[Swarm], object], first_batch: int = 0) -> np.ndarray:
    """Fitness, tokens per group and behaviour (p0, p1) of each genome over one lifetime in a changed world, (L, 5).

    Fitness as the run defines it (``Evolution.behaviours``). Batches of ``n_robots`` genomes, batch b on a
    fresh arena from ``batch_seed(b)`` (b counts from ``first_batch``: a re-evaluation's batches continue the
    numbering, so every arena is new), changed by ``change(swarm)`` before its first iteration. The genomes fill
    the batches in an order drawn from the stream ``library_order`` of the first batch's seed, and the last
    batch is filled up with the first genomes of that order, whose results are dropped: in library order the
    last batch's few genomes (the highest ratio bins of a swarm-map) would run among copies of the lowest bins,
    so a genome's competition would depend on its cell (issue 34). One loop for the robustness experiment's
    library and the battery's (edqd.battery.evaluate_library).
    """
    n, n_lib = config.sim.n_robots, len(genomes)
    out = np.zeros((n_lib, 5))
    if n_lib == 0:
        return out
    order = experiment_stream(batch_seed(first_batch), "library_order").permutation(n_lib)
    for b, lo in enumerate(range(0, n_lib, n)):
        idx = order[np.arange(lo, lo + n) % n_lib]
        r = Run(config, treatment, batch_seed(first_batch + b))
        r.swarm.state.genome[:] = genomes[idx]
        change(r.swarm)
        r.swarm.step(config.lifetime)
        beh = r.collect_and_insert()
        k = min(n, n_lib - lo)
        out[idx[:k], 0] = beh.fitness[:k]
        out[idx[:k], 1:3] = beh.tokens[:k]
        out[idx[:k], 3:] = beh.position[:k]
    return out


def reevaluate_genomes(config: RunConfig, treatment: str, genomes: np.ndarray, batch_seed: Callable[[int], int],
                       change: Callable[[Swarm], object], lifetimes: int) -> np.ndarray:
    """Each genome's fitness in ``lifetimes`` more lifetimes after ``evaluate_genomes``'s, (lifetimes, L).

    Every round is ``evaluate_genomes`` on new arenas (the batch numbers go on) and in a new order, so a genome
    meets other neighbours each time. Why: the library's winner is the maximum of L noisy single lifetimes, so
    its own first lifetime overstates it (the winner's curse); these lifetimes, which did not choose it, do not.
    """
    n_batches = -(-len(genomes) // config.sim.n_robots)
    return np.stack([evaluate_genomes(config, treatment, genomes, batch_seed, change, (1 + k) * n_batches)[:, 0]
                     for k in range(int(lifetimes))]) if len(genomes) else np.zeros((int(lifetimes), 0))


def evaluate_library(config: RunConfig, treatment: str, seed: int, genomes: np.ndarray, group: int,
                     move_to_other: bool = False) -> np.ndarray:
    """Fitness and tokens per group of each genome over one lifetime with one colour gone, (L, 3)."""
    group = check_group(group)
    return evaluate_genomes(config, treatment, genomes, lambda b: _batch_seed(seed, group, b),
                            lambda sw: sw.remove_token_group(group, move_to_other))[:, :3]


def library_rows(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, group: int,
                 move_to_other: bool = False) -> pd.DataFrame:
    """The library of the run in ``run_dir``, each genome evaluated in the changed world (LIBRARY_COLUMNS)."""
    genomes, meta = library(read_run(Path(run_dir) / RUN_FILE))
    res = evaluate_library(config, treatment, seed, genomes, group, move_to_other)
    meta.insert(0, "genome", np.arange(len(meta)))
    meta["fitness"] = res[:, 0]
    meta["tokens_group0"] = res[:, 1].astype(np.int64)
    meta["tokens_group1"] = res[:, 2].astype(np.int64)
    return meta[list(LIBRARY_COLUMNS)]


# --------------------------------------------------------------------------------------------- the job
def check_run_dir(config: RunConfig, treatment: str, seed: int, run_dir: Path | str) -> RunRecord:
    """The run's files checked before any work: final_state.npz (``load_state``), history.csv (its run.json), run.npz.

    Returns run.npz's record. The experiment evaluates the library (minutes) before it replays the final state;
    a damaged final state or history must fail before that, naming the file.
    """
    run_dir = Path(run_dir)
    load_state(Run(config, treatment, seed), run_dir / FINAL_STATE_FILE)
    read_history_bytes(run_dir / HISTORY_FILE)
    return read_run(run_dir / RUN_FILE)


def robustness_run(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, out: Path | str,
                   group: int, generations: int, move_to_other: bool = False) -> tuple[Path, Path, Path]:
    """One run's whole experiment for one change; returns the paths of the three files.

    out/adaptation.csv, out/library.csv and, last, out/experiment.json (what was run, for the analysis), each
    written atomically.
    """
    group, generations = check_group(group), _check_generations(generations)
    out = Path(out)
    check_run_dir(config, treatment, seed, run_dir)
    t0 = time.perf_counter()
    lib = library_rows(config, treatment, seed, run_dir, group, move_to_other)
    log.info("library of %d genomes evaluated in %.1fs: best fitness %.1f, median %.1f", len(lib),
             time.perf_counter() - t0, lib["fitness"].max(), lib["fitness"].median())
    ada = adapt(config, treatment, seed, run_dir, group, generations, move_to_other)
    paths = out / ADAPTATION_FILE, out / LIBRARY_FILE, out / EXPERIMENT_FILE
    atomic_write_bytes(paths[1], lib.to_csv(index=False, float_format="%.6g").encode())
    atomic_write_bytes(paths[0], ada.to_csv(index=False, float_format="%.6g").encode())
    meta = {"treatment": treatment, "seed": int(seed), "change": GROUP_NAMES[group], "run_dir": str(run_dir),
            "generations": generations, "move_to_other": bool(move_to_other), "before_change": ada.attrs["before"]}
    atomic_write_bytes(paths[2], (json.dumps(meta, indent=1) + "\n").encode())
    log.info("done in %.1fs: %s, %s, %s", time.perf_counter() - t0, *paths)
    return paths


__all__ = ["adapt", "adapt_after", "check_run_dir", "swarm_levels", "reevaluate_genomes", "evaluate_genomes",
           "LEVEL_COLUMNS", "TOP_SHARE", "library", "evaluate_library", "library_rows", "robustness_run", "check_group",
           "ReplayError", "GROUP_NAMES", "ADAPTATION_COLUMNS", "LIBRARY_COLUMNS", "ADAPTATION_FILE", "LIBRARY_FILE",
           "EXPERIMENT_FILE"]
