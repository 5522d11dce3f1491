"""The paper's measurements as the authors' code makes them, beside today's (issue 33 item 1; docs/metrics.md).

Pure functions of what a run records in authors.npz and authors_history.csv (``edqd.authors_record``):

- **swarm-map (elite)**: the run-global elite map at the run's end (the authors' ``bestmap_*``, authors-code
  §16.1), beside today's swarm-map of the final LocalMaps (``edqd.maps.swarm_map``, run.npz);
- **optimum (elite)**: the best-in-any-run optimum built from the elite maps (and mEDEA-fps' expressed maps),
  beside today's from the final LocalMaps;
- **n_occ (eog)**: distinct start-normalised eog cells of the active robots (the authors' ``cell_id``, Q1),
  beside today's n_occ of the boundary insert's cells.

Today's definitions stay the defaults of every table; these are named alternatives.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd

from edqd.analysis._metrics import optimum, precision
from edqd.maps import N_BINS, check_maps, coverage, n_occ, qd_score

__all__ = ["AUTHORS_METRIC_COLUMNS", "authors_metrics", "authors_run_metrics", "elite_optimum", "elite_swarm_map",
           "eog_n_occ"]


def elite_swarm_map(elite_fitness: np.ndarray, n_bins: int = N_BINS) -> np.ndarray:
    """The swarm-map as the authors' logs keep it: the run-global elite map's fitness (B, B), checked.

    The elite map is a running best over the run (its updates: ``edqd.authors_record``), so a cell is never
    lower than in any LocalMap at an update; today's swarm-map is one snapshot, the final LocalMaps merged.

    Raises:
        ValueError: not one (n_bins, n_bins) map of EMPTY or fitness >= 0.
    """
    return check_maps("elite_fitness", elite_fitness, n_bins, single=True).astype(np.float32)


def elite_optimum(elite_maps: Iterable[np.ndarray], expressed_maps: Iterable[np.ndarray] = (),
                  n_bins: int = N_BINS) -> np.ndarray:
    """The best-in-any-run optimum (paper §5.2) built from every EDQD run's elite map (and mEDEA-fps' expressed maps).

    The authors' measurement of the swarm-map's precision divides by the best any run's elite map found; pass
    the elite map of every EDQD run of every treatment, and the expressed maps whose precision is reported
    beside them (mEDEA-fps'). A cell-wise maximum, ``optimum``'s own.
    """
    return optimum([*elite_maps, *expressed_maps], n_bins)


def eog_n_occ(eog_cell: np.ndarray, active: np.ndarray, n_bins: int = N_BINS) -> int:
    """n_occ as the authors' eog log gives it: distinct start-normalised cells of the active robots (Q1)."""
    return n_occ(eog_cell, active, n_bins)


def authors_metrics(elite_fitness: np.ndarray, eog_cell: np.ndarray, eog_active: np.ndarray,
                    elite_optimum_map: np.ndarray | None = None, n_bins: int = N_BINS) -> dict[str, float]:
    """One run's values under the authors' definitions, named apart from today's columns of runs.csv.

    ``swarm_map_precision_elite`` needs ``elite_optimum_map`` (from :func:`elite_optimum`); without it, NaN.
    """
    elite = elite_swarm_map(elite_fitness, n_bins)
    prec = float("nan") if elite_optimum_map is None else float(precision(elite, elite_optimum_map, n_bins))
    return {"n_occ_eog": eog_n_occ(eog_cell, eog_active, n_bins),
            "swarm_map_coverage_elite": float(coverage(elite)),
            "swarm_map_qd_score_elite": float(qd_score(elite)),
            "swarm_map_precision_elite": prec}


AUTHORS_METRIC_COLUMNS = ("treatment", "seed", "n_occ_eog", "n_occ_end", "swarm_map_coverage_elite",
                          "swarm_map_qd_score_elite", "swarm_map_precision_elite", "expressed_precision_elite")
"""Columns of :func:`authors_run_metrics`: a new table beside runs.csv, never in it."""


def authors_run_metrics(run_dirs: Iterable[Path | str]) -> pd.DataFrame:
    """One row per run of the authors' definitions, the optimum (elite) taken over exactly these runs.

    EDQD runs contribute their elite map, mEDEA-fps runs their expressed map (run.npz), as today's optimum
    takes the final LocalMaps and the expressed maps; ``swarm_map_*_elite`` are EDQD-only and
    ``expressed_precision_elite`` mEDEA-fps-only (NaN otherwise). ``n_occ_eog`` is the final generation's, and
    ``n_occ_end`` its n_occ with the end normaliser (runs.csv's n_occ), as the authors' arm has it from log.pipe.
    """
    from edqd.analysis._metrics import expressed_map
    from edqd.analysis._names import is_edqd
    from edqd.authors_record import read_authors
    from edqd.record import RUN_FILE, read_run

    runs = [(read_run(Path(d) / RUN_FILE), read_authors(d)) for d in run_dirs]
    if not runs:
        raise ValueError("run_dirs: no runs given")
    n_bins = runs[0][0].n_bins
    elite = [a.elite_fitness for r, a in runs if is_edqd(r.treatment)]
    expressed = {i: expressed_map(r.behaviour_cell, r.behaviour_fitness, r.active, n_bins)
                 for i, (r, _) in enumerate(runs) if not is_edqd(r.treatment)}
    opt = elite_optimum(elite, list(expressed.values()), n_bins)
    rows = []
    for i, (r, a) in enumerate(runs):
        edqd = i not in expressed  # mEDEA-fps' elite map (of the LocalMaps the simulator keeps) is not reported
        m = authors_metrics(a.elite_fitness, a.eog_cell, a.eog_active, opt if edqd else None, n_bins)
        row = {"treatment": r.treatment, "seed": r.seed, "n_occ_eog": m["n_occ_eog"],
               "n_occ_end": n_occ(r.behaviour_cell, r.active, n_bins)}  # runs.csv's n_occ (the end normaliser)
        for k in ("swarm_map_coverage_elite", "swarm_map_qd_score_elite", "swarm_map_precision_elite"):
            row[k] = m[k] if edqd else float("nan")
        row["expressed_precision_elite"] = float("nan") if edqd else float(precision(expressed[i], opt, n_bins))
        rows.append(row)
    return pd.DataFrame(rows, columns=list(AUTHORS_METRIC_COLUMNS))
