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
- ``scarcity``: only the first few tokens of each colour stay (a control that favours no axis).

Per run and change three responses: online adaptation (evolution goes on for K generations, as in the
robustness experiment), library reuse (every library genome for one lifetime in the changed world, as there),
and the library deployed: after the first selection in the changed world every robot runs the library's best
genome (by its evaluation in the changed world), and evolution continues from there for K generations.
Nothing here writes into the run's directory.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from edqd._io import atomic_write_bytes
from edqd.changes import COLOURED, DEFAULTS, KINDS, Change, battery_changes, change_named
from edqd.config import RunConfig
from edqd.record import RUN_FILE, read_run
from edqd.robustness import ADAPTATION_COLUMNS, LIBRARY_COLUMNS, _check_generations, _check_replay, library
from edqd.run import FINAL_STATE_FILE, HISTORY_COLUMNS, HISTORY_FILE, Run, load_state

log = logging.getLogger("edqd.battery")

ADAPTATION_FILE = "adaptation.csv"
DEPLOYED_FILE = "deployed.csv"
LIBRARY_FILE = "library.csv"
EXPERIMENT_FILE = "experiment.json"


# --------------------------------------------------------------------------------------------- adaptation
def adapt(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, change: Change, generations: int,
          deploy: np.ndarray | None = None) -> pd.DataFrame:
    """Evolution for ``generations`` lifetimes after ``change``; with ``deploy``, every robot starts from it.

    As edqd.robustness.adapt (the same rows, ADAPTATION_COLUMNS, for a vanish without deploy). ``deploy`` is
    one genome: after the first selection in the changed world every robot runs it (and is active), so the
    first lifetime after the change is the library's best genome's, then evolution goes on from there.
    """
    generations = _check_generations(generations)
    run_dir = Path(run_dir)
    r = Run(config, treatment, seed)
    load_state(r, run_dir / FINAL_STATE_FILE)
    g_last = r.generation
    r.step_generation()
    r.collect_and_insert()
    _check_replay(r.history[-1], run_dir / HISTORY_FILE, g_last)
    what = change.apply(r.swarm)
    log.info("%s seed %d: after generation %d, %s%s; %d generations of evolution follow", r.treatment.name, r.seed,
             g_last, what, " and every robot runs the library's best genome" if deploy is not None else "",
             generations)
    hook: Callable[[Run], None] | None = None
    if deploy is not None:
        genome = np.asarray(deploy, np.float64).reshape(-1)

        def hook(run: Run) -> None:
            st = run.swarm.state
            st.genome[:] = genome
            st.active[:] = True

    t0 = time.perf_counter()
    r.swarm.step(r.select_and_vary(hook))
    for k in range(1, generations):
        r.step_generation()
        if k % max(1, generations // 10) == 0:
            h = r.history[-1]
            log.info("adaptation %d/%d: generation %d mean fitness %.2f, active %d, n_occ %d; elapsed %.1fs", k,
                     generations, h["generation"], h["mean_fitness"], h["active"], h["n_occ"],
                     time.perf_counter() - t0)
    r.collect_and_insert()
    rows = pd.DataFrame(r.history[g_last + 1:], columns=list(HISTORY_COLUMNS))
    rows.insert(1, "since_change", np.arange(len(rows)))
    assert len(rows) == generations
    return rows[list(ADAPTATION_COLUMNS)]


# --------------------------------------------------------------------------------------------- the library
def evaluate_library(config: RunConfig, treatment: str, seed: int, genomes: np.ndarray, change: Change) -> np.ndarray:
    """Fitness and tokens per group of each genome over one lifetime in the changed world, (L, 3).

    As edqd.robustness.evaluate_library: batches of ``n_robots`` genomes on a fresh arena each, changed
    before its first iteration (relocate: every token is placed in the ring); the padding is dropped.
    """
    n, L = config.sim.n_robots, len(genomes)
    out = np.zeros((L, 3))
    for b, lo in enumerate(range(0, L, n)):
        idx = np.arange(lo, lo + n) % L
        r = Run(config, treatment, change.batch_seed(seed, b))
        r.swarm.state.genome[:] = genomes[idx]
        change.apply(r.swarm)
        r.swarm.step(config.lifetime)
        beh = r.collect_and_insert()
        k = min(n, L - lo)
        out[lo:lo + k, 0] = beh.fitness[:k]
        out[lo:lo + k, 1:] = beh.tokens[:k]
    return out


def library_rows(config: RunConfig, treatment: str, seed: int, run_dir: Path | str,
                 change: Change) -> tuple[np.ndarray, pd.DataFrame]:
    """(genomes, LIBRARY_COLUMNS rows): the run's library, each genome evaluated in the changed world."""
    genomes, meta = library(read_run(Path(run_dir) / RUN_FILE))
    res = evaluate_library(config, treatment, seed, genomes, change)
    meta.insert(0, "genome", np.arange(len(meta)))
    meta["fitness"] = res[:, 0]
    meta["tokens_group0"] = res[:, 1].astype(np.int64)
    meta["tokens_group1"] = res[:, 2].astype(np.int64)
    return genomes, meta[list(LIBRARY_COLUMNS)]


# --------------------------------------------------------------------------------------------- the job
def battery_run(config: RunConfig, treatment: str, seed: int, run_dir: Path | str, out: Path | str, change: Change,
                generations: int, deploy: bool = True) -> list[Path]:
    """One run's experiment for one change: library.csv, adaptation.csv, deployed.csv (with ``deploy``) and,
    last, experiment.json, each written atomically under ``out``. Returns their paths."""
    generations = _check_generations(generations)
    change.check(config.sim.token_counts)
    out = Path(out)
    t0 = time.perf_counter()
    genomes, lib = library_rows(config, treatment, seed, run_dir, change)
    best = int(np.argmax(lib["fitness"].to_numpy())) if len(lib) else None
    log.info("library of %d genomes evaluated in %.1fs: best fitness %.1f (genome %s), median %.1f", len(lib),
             time.perf_counter() - t0, lib["fitness"].max(), best, lib["fitness"].median())
    tables = {LIBRARY_FILE: lib, ADAPTATION_FILE: adapt(config, treatment, seed, run_dir, change, generations)}
    if deploy and best is not None:
        tables[DEPLOYED_FILE] = adapt(config, treatment, seed, run_dir, change, generations, genomes[best])
    paths = []
    for name, table in tables.items():
        atomic_write_bytes(out / name, table.to_csv(index=False, float_format="%.6g").encode())
        paths.append(out / name)
    meta = {"treatment": treatment, "seed": int(seed), "change": change.name, **change.params(),
            "run_dir": str(run_dir), "generations": generations, "deployed": DEPLOYED_FILE in tables,
            "deployed_genome": best, "deployed_cell": None if best is None else int(lib["cell"].iloc[best])}
    atomic_write_bytes(out / EXPERIMENT_FILE, (json.dumps(meta, indent=1) + "\n").encode())
    paths.append(out / EXPERIMENT_FILE)
    log.info("done in %.1fs: %s", time.perf_counter() - t0, ", ".join(map(str, paths)))
    return paths


__all__ = ["Change", "KINDS", "COLOURED", "battery_changes", "change_named", "adapt", "evaluate_library",
           "library_rows", "battery_run", "ADAPTATION_FILE", "DEPLOYED_FILE", "LIBRARY_FILE", "EXPERIMENT_FILE",
           "DEFAULTS"]
