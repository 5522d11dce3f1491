"""The battery of changed worlds: one change per axis of the map, a library that is deployed (issue 12).

The one changed-world experiment of the package (the paper's "future proof" swarm, its Discussion's next
step). Its first change, ``vanish``, removes one colour, a change under which a robot that reacts to both
colours does as well as a specialist, so the specialists that EDQD keeps have nothing to offer; the other
changes move the new world's best behaviour along an axis of the map. Each is applied at one point of the run:
its ``final_state.npz`` is the state before its final generation; replaying that generation gives the run's
last history row exactly (checked), its boundary's first half (collection, inserts) follows, then the change,
then selection and the K lifetimes after it:

- ``vanish``: every token of one colour vanishes for good (the default target's, battery.default_target_changes);
- ``vanish_replace``: they vanish and their count respawns as the other colour (``move_to_other``);
- ``poison``: collecting one colour now costs fitness (``sim.token_values``; the fitness is floored at 0,
  since the maps mark an empty cell by -1): the optimum moves along the ratio axis, to the specialists;
- ``relocate``: every token respawns at once, and from then on, only beyond a fraction of the arena's radius
  (``sim.token_min_radius``): the optimum moves along the distance axis;
- ``scarcity``: only the first few tokens of each colour stay (a control that favours no axis);
- ``neutral``: a token of one colour is now worth 0, the other still 1 (issue 34): the one-colour specialists
  of the other colour are optimal with no floor at 0 in play, a change that can favour diversity;
- ``relocate_distance``: relocate, and the fitness also pays for the distance travelled (``sim.distance_value``
  per arena radius of the lifetime's maximum distance from its start, issue 34): the far travellers are
  optimal by the fitness itself.

Per run and change three responses: online adaptation (evolution goes on for K generations), library reuse
(every genome of the final swarm-map, or of mEDEA-fps every expressed genome, for one lifetime in the changed
world, with no evolution), and the library deployed: after the first selection in the changed world every robot
runs the library's best genome (by its evaluation in the changed world), and evolution continues from there for K
generations.

What the robots' maps hold at deployment (``deploy_maps``, docs/metrics.md "The battery"): ``library`` (the
default) puts the library as re-evaluated in every LocalMap and MemoryMap, each genome in its cell of the
changed world at its fitness there, so that no map keeps a fitness of the old world; ``clear`` empties them;
``keep`` leaves the old world's elites with their old fitness (the first form, kept for comparison).
Nothing here writes into the run's directory.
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
from edqd.changes import COLOURED, DEFAULTS, KINDS, Change, battery_changes, change_named
from edqd.config import RunConfig
from edqd.evo import treatment as treatment_of
from edqd.maps import EMPTY, LocalMaps, cells_of, flat_cells, insert_single
from edqd.record import RUN_FILE, RunRecord, read_history_bytes, read_run
from edqd.run import FINAL_STATE_FILE, HISTORY_COLUMNS, HISTORY_FILE, Run, load_state
from edqd.sim import Swarm

log = logging.getLogger("edqd.battery")

ADAPTATION_FILE = "adaptation.csv"
DEPLOYED_FILE = "deployed.csv"
LIBRARY_FILE = "library.csv"
EXPERIMENT_FILE = "experiment.json"
LEVEL_COLUMNS = ("best_fitness", "top10_fitness")
"""Per lifetime, beside the history's swarm mean: the best robot and the top 10 % (``swarm_levels``, issue 34)."""
ADAPTATION_COLUMNS = ("generation", "since_change", *(c for c in HISTORY_COLUMNS if c != "generation"),
                      *LEVEL_COLUMNS)
TOP_SHARE = 0.1
"""The share of the swarm whose mean is ``top10_fitness`` (the paper: "a subset of the swarm can continue to
function")."""
LIBRARY_COLUMNS = ("genome", "source", "cell", "fitness_before", "fitness", "tokens_group0", "tokens_group1")
BATTERY_LIBRARY_COLUMNS = (*LIBRARY_COLUMNS, "cell_after", "fitness_reevaluated")
"""library.csv: LIBRARY_COLUMNS, then each genome's cell in the changed world
(its behaviour in the first evaluation) and its mean fitness over ``REEVALUATIONS`` more lifetimes (issue 34)."""
REEVALUATIONS = 3
"""Lifetimes in which every library genome is evaluated again after the one that picks the winner (why:
``reevaluate_genomes``); 3 cost 3 lifetimes per library batch, about 6 % of a change at K = 50."""
DEPLOY_MAPS = ("library", "clear", "keep")
"""What every robot's maps hold when the library is deployed; the first is the default (docs/metrics.md)."""


class ReplayError(RuntimeError):
    """A final state that does not replay the run's final generation (another simulator or config)."""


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


def map_based(treatment: str) -> bool:
    """Whether the treatment's library is its swarm-map: its robots broadcast maps (EDQD), not genomes (mEDEA-fps).

    Read from the treatment's configuration (``map_selection``, edqd.evo), not from its name.
    """
    return treatment_of(treatment).map_selection


def _check_generations(k: object) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ValueError(f"generations: got {k!r}, allowed: an integer >= 1")
    return int(k)


def check_deploy_maps(value: object) -> str:
    """``battery.deploy_maps``: one of DEPLOY_MAPS (ValueError naming the field otherwise)."""
    if not isinstance(value, str) or value not in DEPLOY_MAPS:
        raise ValueError(f"battery.deploy_maps: got {value!r}, allowed: one of {list(DEPLOY_MAPS)}")
    return value


def library_map(template: LocalMaps, genomes: np.ndarray, position: np.ndarray, fitness: np.ndarray,
                sigma: np.ndarray, robot: np.ndarray, birth: int = -1) -> LocalMaps:
    """One map of the library as re-evaluated in the changed world.

    Each genome goes into the cell of its changed-world behaviour (``position``, scaled features) at its
    changed-world fitness, inserted in library order under the maps' own elite rule, so two genomes that now
    share a cell compete as any two inserts would. (``adapt`` sets the birth of every entry to the deployment's
    iteration, as selection does for the genomes it loads.)
    """
    m = LocalMaps.empty(1, template.n_weights, template.n_bins, template.rule)
    for k in range(len(genomes)):
        insert_single(m, 0, float(fitness[k]), (float(position[k, 0]), float(position[k, 1])), genomes[k],
                      float(sigma[k]), int(robot[k]), int(birth))
    return m


def _fill_rows(maps: LocalMaps, row: LocalMaps) -> None:
    """Every row of ``maps`` becomes a copy of the one-row map ``row``, in place."""
    for dst, src in zip(maps.arrays(), row.arrays(), strict=True):
        dst[...] = src[0]


def _library_entries(record: RunRecord) -> tuple[np.ndarray, np.ndarray]:
    """(sigma, robot) of each library genome, in the order of ``library``.

    The step size that travels with it and the robot that ran it (swarm-map entries for EDQD, the expressing
    robots for mEDEA-fps).
    """
    if map_based(record.treatment):
        cells = np.flatnonzero(record.swarm_map_fitness.reshape(-1) != EMPTY)
        return record.swarm_map_sigma.reshape(-1)[cells], record.swarm_map_robot.reshape(-1)[cells]
    robots = np.flatnonzero(record.active)
    return record.sigma[robots], robots


def pick_winner(fitness: np.ndarray, seed: int, change: Change) -> tuple[int | None, int]:
    """(the library's winner, how many genomes tie at the best fitness): a tie broken from a named stream.

    Fitness counts tokens, so ties at the maximum are common; ``argmax`` would give the first flat cell, the
    lowest ratio bin (the red specialists), and favour the changes that reward red (issue 34). The winner is
    drawn uniformly among the tied genomes from the stream ``winner_tie`` of (seed, the change).
    """
    f = np.asarray(fitness, np.float64)
    if f.size == 0:
        return None, 0
    tied = np.flatnonzero(f == f.max())
    if tied.size == 1:
        return int(tied[0]), 1
    rng = experiment_stream(seed, "winner_tie", change.batch_seed(seed, 0))
    return int(tied[rng.integers(tied.size)]), int(tied.size)


# --------------------------------------------------------------------------------------------- adaptation
def adapt_after(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Callable[[Swarm], str],
                generations: int, after_selection: Callable[[Run], None] | None = None,
                logger: logging.Logger = log) -> pd.DataFrame:
    """The run's final generation replayed, the world changed, then ``generations`` lifetimes of evolution.

    The replay is checked against the run's history; ``change(swarm)`` is applied at the boundary after it (it
    returns what happened, for the log); ``after_selection`` runs once, after the first selection in the changed
    world (the battery's deployment).

    ``adapt``'s one implementation, online and deployed. Returns the ADAPTATION_COLUMNS rows; raises as ``adapt``.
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


def adapt(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Change, generations: int,
          deploy: np.ndarray | None = None, deploy_maps: str = "keep",
          deployed_map: LocalMaps | None = None) -> pd.DataFrame:
    """Evolution for ``generations`` lifetimes after ``change``; with ``deploy``, every robot starts from it.

    Returns ADAPTATION_COLUMNS rows (``adapt_after``). ``deploy`` is
    one genome: after the first selection in the changed world every robot runs it (and is active), so the
    first lifetime after the change is the library's best genome's, then evolution goes on from there.
    At that moment every LocalMap and MemoryMap is left as it is (``deploy_maps="keep"``, the default here since
    it needs nothing more), emptied (``"clear"``) or made a copy of ``deployed_map`` (``"library"``, required
    then: ``library_map``); the last two keep the next selections from drawing old-world elites by their stale
    fitness. ``battery_run`` defaults to ``"library"`` (docs/metrics.md).
    """
    deploy_maps = check_deploy_maps(deploy_maps)
    if deploy is None:
        return adapt_after(config, treatment, seed, run_dir, change.apply, generations, logger=log)
    if deploy_maps == "library" and deployed_map is None:
        raise ValueError("deploy_maps='library' needs deployed_map (battery.library_map)")
    genome = np.asarray(deploy, np.float64).reshape(-1)

    def deployed(swarm: Swarm) -> str:
        return f"{change.apply(swarm)} and every robot runs the library's best genome (maps: {deploy_maps})"

    def hook(run: Run) -> None:
        # The deployment is a genome load for every robot, as selection's (authors-code §14): its lifetime starts
        # where it stands, with no distance yet, born now. A robot that selection just loaded has these values
        # already; one that was inactive would otherwise keep the start and stale maximum distance of its last
        # active lifetime (Q9), and its first deployed lifetime a wrong distance bin.
        st, ev = run.swarm.state, run.evolution
        st.genome[:] = genome
        st.active[:] = True
        st.start[:] = run.swarm.robot_pos
        st.max_dist[:] = 0.0
        ev.birth[:] = run.swarm.iteration
        if deploy_maps != "keep":
            row = deployed_map if deploy_maps == "library" else LocalMaps.empty(
                1, ev.maps.n_weights, ev.maps.n_bins, ev.maps.rule)
            for m in (ev.maps, ev.memory):
                _fill_rows(m, row)
                m.birth[m.fitness != EMPTY] = run.swarm.iteration

    return adapt_after(config, treatment, seed, run_dir, deployed, generations, hook, logger=log)


# --------------------------------------------------------------------------------------------- the library
def library(record: RunRecord) -> tuple[np.ndarray, pd.DataFrame]:
    """The genomes a swarm could fall back on: (genomes, one row per genome: source, cell, fitness_before).

    A map-based treatment (EDQD, ``map_based``): every filled cell of the final swarm-map (its best genome per
    cell). mEDEA-fps, which keeps no map: every expressed genome, i.e. the genome of every robot active in the
    final lifetime. ``cell``
    is the flat index of the run's map (``edqd.maps.flat_cells``); genomes are run.npz's float32 copies.
    """
    if map_based(record.treatment):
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


def evaluate_genomes(config: RunConfig, treatment: str, genomes: np.ndarray, batch_seed: Callable[[int], int],
                     change: Callable[[Swarm], object], first_batch: int = 0) -> np.ndarray:
    """Fitness, tokens per group and behaviour (p0, p1) of each genome over one lifetime in a changed world, (L, 5).

    Fitness as the run defines it (``Evolution.behaviours``). Batches of ``n_robots`` genomes, batch b on a
    fresh arena from ``batch_seed(b)`` (b counts from ``first_batch``: a re-evaluation's batches continue the
    numbering, so every arena is new), changed by ``change(swarm)`` before its first iteration. The genomes fill
    the batches in an order drawn from the stream ``library_order`` of the first batch's seed, and the last
    batch is filled up with the first genomes of that order, whose results are dropped: in library order the
    last batch's few genomes (the highest ratio bins of a swarm-map) would run among copies of the lowest bins,
    so a genome's competition would depend on its cell (issue 34).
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


def evaluate_library(config: RunConfig, treatment: str, seed: int, genomes: np.ndarray, change: Change) -> np.ndarray:
    """Fitness, tokens per group and behaviour (p0, p1) of each genome over one lifetime in the changed world.

    Returns (L, 5); the behaviour places the genome in the changed world's map (the library deployed,
    ``library_map``).

    ``evaluate_genomes``: batches of ``n_robots`` genomes on a
    fresh arena each, changed before its first iteration (relocate: every token is placed in the ring).
    """
    return evaluate_genomes(config, treatment, genomes, lambda b: change.batch_seed(seed, b), change.apply)


def library_rows(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Change,
                 reevaluations: int = REEVALUATIONS) -> tuple[np.ndarray, pd.DataFrame, LocalMaps]:
    """(genomes, BATTERY_LIBRARY_COLUMNS rows, the library map): the run's library evaluated in the changed world.

    The map is that of the first evaluation (``library_map``: what the maps hold when the library is deployed);
    ``fitness_reevaluated`` is each genome's mean over ``reevaluations`` more lifetimes (NaN for none).
    """
    record = read_run(Path(run_dir) / RUN_FILE)
    genomes, meta = library(record)
    res = evaluate_library(config, treatment, seed, genomes, change)
    meta.insert(0, "genome", np.arange(len(meta)))
    meta["fitness"] = res[:, 0]
    meta["tokens_group0"] = res[:, 1].astype(np.int64)
    meta["tokens_group1"] = res[:, 2].astype(np.int64)
    meta["cell_after"] = flat_cells(cells_of(res[:, 3:], config.evo.n_bins), config.evo.n_bins) if len(meta) else []
    again = (reevaluate_genomes(config, treatment, genomes, lambda b: change.batch_seed(seed, b), change.apply,
                                reevaluations) if reevaluations > 0 else np.zeros((0, len(meta))))
    meta["fitness_reevaluated"] = again.mean(axis=0) if len(again) else np.nan
    sigma, robot = _library_entries(record)
    template = LocalMaps.empty(1, config.sim.n_weights, config.evo.n_bins, config.evo.elite_rule)
    lib_map = library_map(template, genomes, res[:, 3:], res[:, 0], sigma, robot)
    return genomes, meta[list(BATTERY_LIBRARY_COLUMNS)], lib_map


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


def battery_run(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, out: Path | str, change: Change,
                generations: int, deploy: bool = True, deploy_maps: str = DEPLOY_MAPS[0],
                reevaluations: int = REEVALUATIONS) -> list[Path]:
    """One run's experiment for one change; returns the paths of the files written.

    The winner (the genome deployed) is the library's best in its first evaluation, a tie broken from a named
    stream (``pick_winner``); ``reevaluations`` more lifetimes of every genome measure it without the winner's
    curse. experiment.json records the tie count, the winner's re-evaluated fitness and the swarm's levels in the
    replayed final lifetime (``before_change``).

    library.csv, adaptation.csv, deployed.csv (with ``deploy``, the maps at deployment as ``deploy_maps`` says)
    and, last, experiment.json, each written atomically under ``out``.
    """
    generations = _check_generations(generations)
    deploy_maps = check_deploy_maps(deploy_maps)
    change.check(config.sim.token_counts)
    if change.kind == "relocate_distance" and not config.evo.insert_fitness_lag:
        raise ValueError("battery: relocate_distance needs evo.insert_fitness_lag (the default): without it the "
                         "inserted fitness is counted from the tokens alone (edqd.run passes only sim.token_values)")
    out = Path(out)
    check_run_dir(config, treatment, seed, run_dir)  # before the library's evaluation: a damaged run fails at once
    t0 = time.perf_counter()
    genomes, lib, lib_map = library_rows(config, treatment, seed, run_dir, change, reevaluations)
    best, ties = pick_winner(lib["fitness"].to_numpy(), seed, change)
    log.info("library of %d genomes evaluated in %.1fs: best fitness %.1f (genome %s of %d tied), median %.1f",
             len(lib), time.perf_counter() - t0, lib["fitness"].max(), best, ties, lib["fitness"].median())
    tables = {LIBRARY_FILE: lib, ADAPTATION_FILE: adapt(config, treatment, seed, run_dir, change, generations)}
    if deploy and best is not None:
        tables[DEPLOYED_FILE] = adapt(config, treatment, seed, run_dir, change, generations, genomes[best],
                                      deploy_maps, lib_map)
    paths = []
    for name, table in tables.items():
        atomic_write_bytes(out / name, table.to_csv(index=False, float_format="%.6g").encode())
        paths.append(out / name)
    meta = {"treatment": treatment, "seed": int(seed), "change": change.name, **change.params(),
            "run_dir": str(run_dir), "generations": generations, "deployed": DEPLOYED_FILE in tables,
            "deploy_maps": deploy_maps if DEPLOYED_FILE in tables else None,
            "deployed_genome": best, "deployed_cell": None if best is None else int(lib["cell"].iloc[best]),
            "winner_ties": ties, "reevaluations": int(reevaluations),
            "winner_fitness_reevaluated": None if best is None or reevaluations == 0
            else float(lib["fitness_reevaluated"].iloc[best]),
            "before_change": tables[ADAPTATION_FILE].attrs["before"]}  # the replay: the same in both arms
    atomic_write_bytes(out / EXPERIMENT_FILE, (json.dumps(meta, indent=1) + "\n").encode())
    paths.append(out / EXPERIMENT_FILE)
    log.info("done in %.1fs: %s", time.perf_counter() - t0, ", ".join(map(str, paths)))
    return paths


__all__ = ["adapt_after", "check_run_dir", "swarm_levels", "reevaluate_genomes", "evaluate_genomes", "library",
           "map_based", "LEVEL_COLUMNS", "TOP_SHARE", "ReplayError", "ADAPTATION_COLUMNS", "LIBRARY_COLUMNS",
           "pick_winner", "BATTERY_LIBRARY_COLUMNS", "REEVALUATIONS",
           "Change", "KINDS", "COLOURED", "battery_changes", "change_named", "adapt", "evaluate_library",
           "library_rows", "library_map", "check_deploy_maps", "DEPLOY_MAPS", "battery_run", "ADAPTATION_FILE",
           "DEPLOYED_FILE", "LIBRARY_FILE", "EXPERIMENT_FILE", "DEFAULTS"]
