"""The battery of changed worlds: one change per axis of the map, a library that is deployed (issue 12).

The robustness experiment (edqd.robustness) removes one colour, a change under which a robot that reacts to
both colours does as well as a specialist, so the specialists that EDQD keeps have nothing to offer. The
battery adds changes that move the new world's best behaviour along an axis of the map, each applied at the
robustness experiment's point (after the final generation's collection and inserts, before selection):

- ``vanish``: every token of one colour vanishes for good (the robustness experiment's change, the same bytes);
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

Per run and change three responses: online adaptation (evolution goes on for K generations, as in the
robustness experiment), library reuse (every library genome for one lifetime in the changed world, as there),
and the library deployed: after the first selection in the changed world every robot runs the library's best
genome (by its evaluation in the changed world), and evolution continues from there for K generations.

What the robots' maps hold at deployment (``deploy_maps``, docs/metrics.md "The battery"): ``library`` (the
default) puts the library as re-evaluated in every LocalMap and MemoryMap, each genome in its cell of the
changed world at its fitness there, so that no map keeps a fitness of the old world; ``clear`` empties them;
``keep`` leaves the old world's elites with their old fitness (the first form, kept for comparison).
Nothing here writes into the run's directory.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from edqd._io import atomic_write_bytes
from edqd._rng import experiment_stream
from edqd.changes import COLOURED, DEFAULTS, KINDS, Change, battery_changes, change_named
from edqd.config import RunConfig
from edqd.maps import EMPTY, LocalMaps, cells_of, flat_cells, insert_single
from edqd.record import RUN_FILE, RunRecord, read_run
from edqd.robustness import (
    LIBRARY_COLUMNS,
    _check_generations,
    adapt_after,
    check_run_dir,
    evaluate_genomes,
    library,
    reevaluate_genomes,
)
from edqd.run import Run
from edqd.sim import Swarm

log = logging.getLogger("edqd.battery")

ADAPTATION_FILE = "adaptation.csv"
DEPLOYED_FILE = "deployed.csv"
LIBRARY_FILE = "library.csv"
EXPERIMENT_FILE = "experiment.json"
BATTERY_LIBRARY_COLUMNS = (*LIBRARY_COLUMNS, "cell_after", "fitness_reevaluated")
"""library.csv of the battery: the robustness experiment's columns, then each genome's cell in the changed world
(its behaviour in the first evaluation) and its mean fitness over ``REEVALUATIONS`` more lifetimes (issue 34)."""
REEVALUATIONS = 3
"""Lifetimes in which every library genome is evaluated again after the one that picks the winner (why:
``edqd.robustness.reevaluate_genomes``); 3 cost 3 lifetimes per library batch, about 6 % of a change at K = 50."""
DEPLOY_MAPS = ("library", "clear", "keep")
"""What every robot's maps hold when the library is deployed; the first is the default (docs/metrics.md)."""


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
    """(sigma, robot) of each library genome, in the order of edqd.robustness.library.

    The step size that travels with it and the robot that ran it (swarm-map entries for EDQD, the expressing
    robots for mEDEA-fps).
    """
    if record.treatment.startswith("EDQD"):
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
def adapt(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Change, generations: int,
          deploy: np.ndarray | None = None, deploy_maps: str = "keep",
          deployed_map: LocalMaps | None = None) -> pd.DataFrame:
    """Evolution for ``generations`` lifetimes after ``change``; with ``deploy``, every robot starts from it.

    As edqd.robustness.adapt (the same rows, ADAPTATION_COLUMNS, for a vanish without deploy). ``deploy`` is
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
def evaluate_library(config: RunConfig, treatment: str, seed: int, genomes: np.ndarray, change: Change) -> np.ndarray:
    """Fitness, tokens per group and behaviour (p0, p1) of each genome over one lifetime in the changed world.

    Returns (L, 5); the behaviour places the genome in the changed world's map (the library deployed,
    ``library_map``).

    The robustness experiment's loop (edqd.robustness.evaluate_genomes): batches of ``n_robots`` genomes on a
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


__all__ = ["pick_winner", "BATTERY_LIBRARY_COLUMNS", "REEVALUATIONS",
           "Change", "KINDS", "COLOURED", "battery_changes", "change_named", "adapt", "evaluate_library",
           "library_rows", "library_map", "check_deploy_maps", "DEPLOY_MAPS", "battery_run", "ADAPTATION_FILE",
           "DEPLOYED_FILE", "LIBRARY_FILE", "EXPERIMENT_FILE", "DEFAULTS"]
