"""Factories of hand-made runs for the workflow's analysis steps (optimum, metrics, stats, tables, figures)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from edqd.analysis import EMPTY
from edqd.record import RunRecord

B = 15


def _make_run(treatment: str, seed: int, *, localmaps=None, cells=None, fitness=None, active=None,
             generations: int = 3, bin_scale: float = 14.5) -> RunRecord:
    """A run's record as run.npz holds it, 3 robots unless given, every map empty unless given.

    ``localmaps`` is a list of (robot, i, j, fitness); the swarm-map is their cell-wise best.
    """
    n = 3 if cells is None else len(cells)
    lm = np.full((n, B, B), EMPTY, np.float32)
    for r, i, j, f in localmaps or []:
        lm[r, i, j] = f
    cells = np.zeros((n, 2), np.int64) if cells is None else np.asarray(cells, np.int64)
    fitness = np.zeros(n) if fitness is None else np.asarray(fitness, np.float64)
    active = np.ones(n, bool) if active is None else np.asarray(active, bool)
    return RunRecord.from_arrays({
        "localmap_fitness": lm,
        "localmap_position": np.zeros((n, B, B, 2), np.float64),
        "active": active,
        "behaviour_position": cells.astype(np.float64),
        "behaviour_cell": cells,
        "behaviour_fitness": fitness,
        "behaviour_tokens": np.zeros((n, 2), np.int64),
        "swarm_map_fitness": lm.max(axis=0),
        "swarm_map_position": np.zeros((B, B, 2), np.float64),
        "swarm_map_genome": np.zeros((B, B, 4), np.float32),
        "swarm_map_sigma": np.zeros((B, B), np.float32),
        "swarm_map_robot": np.full((B, B), -1, np.int32),
        "swarm_map_birth": np.zeros((B, B), np.int32),
        "genome": np.zeros((n, 4), np.float32),
        "sigma": np.full(n, 0.1),
        "treatment": np.array(treatment),
        "seed": np.array(seed),
        "generations": np.array(generations),
        "config_json": np.array(json.dumps({"evo": {"n_bins": B, "bin_scale": bin_scale}})),
    })


def _write_run(root: Path, run: RunRecord, n_occ_per_gen=None) -> tuple[Path, Path]:
    """Write run.npz, a matching history.csv and its run.json under root/treatment/seed/; return both paths."""
    d = root / run.treatment / str(run.seed)
    d.mkdir(parents=True, exist_ok=True)
    run.write(d / "run.npz")
    g = run.generations
    from edqd.analysis import n_occ

    final = n_occ(run.behaviour_cell, run.active)
    occ = list(n_occ_per_gen) if n_occ_per_gen is not None else [final] * g
    fit = run.behaviour_fitness[run.active]
    sm = run.swarm_map_fitness
    # the last row is the lifetime run.npz holds, as `edqd run` writes it (edqd metrics checks that)
    h = pd.DataFrame({"generation": range(g), "active": int(run.active.sum()), "n_occ": occ,
                      "mean_fitness": float(fit.mean()) if fit.size else np.nan, "max_fitness": 2.0,
                      "tokens_group0": 1, "tokens_group1": 1, "swarm_map_coverage": float((sm != EMPTY).mean()),
                      "qd_score": float(sm[sm != EMPTY].sum())})
    h.to_csv(d / "history.csv", index=False)
    _record(d / "history.csv")
    return d / "run.npz", d / "history.csv"


def _record(history: Path) -> None:
    """run.json beside ``history`` records it (rows, sha256), as `edqd run` writes it: the readers check it."""
    from edqd.record import RECORD_FILE, history_record, write_record

    rec = history_record(history.read_bytes(), "hand-made", 0, "0" * 16, 0)
    write_record(history.parent / RECORD_FILE, rec)


@pytest.fixture
def record():
    """Records a history.csv changed on purpose in the run.json beside it (see ``_record``)."""
    return _record


@pytest.fixture
def make_run():
    """The factory of one hand-made run's record (see ``_make_run``)."""
    return _make_run


@pytest.fixture
def write_run():
    """Writes a run's run.npz and history.csv (see ``_write_run``)."""
    return _write_run


@pytest.fixture
def experiment(tmp_path):
    """Two EDQD-R runs, two EDQD-M1 runs and two mEDEA-fps runs written to disk, with known metrics.

    Cell (0, 0)'s optimum is 4 (EDQD-M1 seed 0), (1, 1)'s is 2 (mEDEA-fps seed 0's expressed map), (2, 2)'s is
    0 (only fitness-0 entries anywhere).
    """
    runs = [
        _make_run("EDQD-R", 0, localmaps=[(0, 0, 0, 2.0), (1, 0, 0, 1.0), (2, 2, 2, 0.0)],
                 cells=[(0, 0), (0, 0), (3, 3)], fitness=[2, 1, 5]),
        _make_run("EDQD-R", 1, localmaps=[(0, 0, 0, 1.0)], cells=[(0, 0), (1, 0), (2, 0)], fitness=[1, 1, 1]),
        _make_run("EDQD-M1", 0, localmaps=[(0, 0, 0, 4.0), (1, 1, 1, 1.0)], cells=[(0, 0), (1, 1), (1, 1)],
                 fitness=[4, 1, 1]),
        _make_run("EDQD-M1", 1, localmaps=[(2, 0, 0, 3.0)], cells=[(0, 0), (0, 0), (0, 0)], fitness=[3, 3, 3],
                 active=[True, True, False]),
        _make_run("mEDEA-fps", 0, localmaps=[(0, 5, 5, 9.0)], cells=[(1, 1), (0, 0), (2, 2)], fitness=[2, 1, 0]),
        _make_run("mEDEA-fps", 1, cells=[(0, 0), (0, 0), (0, 0)], fitness=[2, 2, 2]),
    ]
    paths = [_write_run(tmp_path / "runs", r) for r in runs]
    return runs, [p[0] for p in paths], [p[1] for p in paths]
