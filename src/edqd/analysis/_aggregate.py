"""From finished runs to the workflow's tables of numbers: the experiment's optimum and per-run metrics.

The workflow's ``optimum`` and ``metrics`` rules call these through ``edqd optimum`` and ``edqd metrics``.
Everything is computed from the record of each run (run.npz, read by ``edqd.record.read_run``; README,
"One run"); the definitions are in docs/metrics.md. A missing, truncated or incomplete run file raises
:class:`edqd._io.RunFileError` naming the file.

    load_history           one run's history.csv, checked against its run.npz
    is_edqd                True for the four EDQD variants (they have LocalMaps in the paper's account)
    optimum_of_runs        the experiment's optimum map (EDQD final LocalMaps, mEDEA-fps expressed maps)
    run_metrics            one row of metrics for one run
    swarm_map_of_run       the swarm-map of a run's stored LocalMaps, under the run's own merge rule (a check)
    METRIC_COLUMNS, HISTORY_COLUMNS_OUT   columns of the two CSV files
"""

from __future__ import annotations

import io
import logging
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from edqd._io import RunFileError
from edqd.analysis._metrics import expressed_map, median_localmap_precision, optimum, precision
from edqd.analysis._names import TREATMENTS, is_edqd
from edqd.maps import EMPTY, EliteRule, LocalMaps, filled_cells, map_metrics, n_occ, swarm_map
from edqd.record import RunRecord, read_history_bytes, read_run

log = logging.getLogger("edqd.analysis")

METRIC_COLUMNS: tuple[str, ...] = (
    "treatment",
    "seed",
    "generations",
    "n_robots",
    "n_active",
    "n_occ",
    "localmap_precision",
    "expressed_precision",
    "swarm_map_coverage",
    "swarm_map_precision",
    "swarm_map_qd_score",
    "expressed_qd_score",
    "mean_fitness",
    "max_fitness",
)
"""Columns of results/metrics/runs.csv, one row per run (docs/metrics.md, "The workflow's metrics")."""

HISTORY_COLUMNS_OUT: tuple[str, ...] = (
    "treatment",
    "seed",
    "generation",
    "active",
    "n_occ",
    "mean_fitness",
    "swarm_map_coverage",
    "qd_score",
)
"""Columns of results/metrics/n_occ_history.csv: history.csv of every run, in one long table."""

LOCALMAP_COLUMNS: tuple[str, ...] = ("treatment", "seed", "robot", "active", "filled_cells", "precision")
"""Columns of results/metrics/localmaps.csv: the precision of every LocalMap of every EDQD run."""

_HISTORY_NEEDED = ("generation", "active", "n_occ", "mean_fitness", "swarm_map_coverage", "qd_score")


def load_history(path: Path | str, generations: int | None = None) -> pd.DataFrame:
    """One run's history.csv, checked against its run.json (rows, sha256); with ``generations``, one row each.

    Raises:
        RunFileError: the file is missing, damaged (not what the run.json beside it records) or unreadable, lacks
            a column, or has the wrong number of rows.
    """
    path = Path(path)
    data = read_history_bytes(path)
    try:
        h = pd.read_csv(io.BytesIO(data))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise RunFileError(f"{path}: unreadable ({e})") from e
    missing = [c for c in _HISTORY_NEEDED if c not in h.columns]
    if missing:
        raise RunFileError(f"{path}: lacks columns {missing}; rerun the job that writes it")
    if generations is not None and len(h) != generations:
        raise RunFileError(f"{path}: {len(h)} rows, expected one per generation ({generations})")
    return h


def check_history_of_run(h: pd.DataFrame, d: RunRecord, history_path: Path | str,
                         run_path: Path | str) -> None:
    """A history.csv must be its run's: its last row is the lifetime that run.npz holds (run.py writes both).

    Compared: the active robots, n_occ, their mean fitness, the swarm-map's coverage and QD-score (floats as
    history.csv rounds them, to 6 significant digits). Histories given in another order than their runs, or
    of another run, differ in these; a metric computed from mismatched files would be silently wrong.

    Raises:
        RunFileError: naming both files and the first value that differs.
    """
    active = d.active.astype(bool)
    fit = np.asarray(d.behaviour_fitness, dtype=np.float64)[active]
    sm = map_metrics(d.swarm_map_fitness)
    expect = {
        "active": int(active.sum()),
        "n_occ": n_occ(d.behaviour_cell, active, d.n_bins),
        "mean_fitness": float(fit.mean()) if fit.size else np.nan,
        "swarm_map_coverage": sm["coverage"],
        "qd_score": sm["qd_score"],
    }
    last = h.iloc[-1]
    for column, want in expect.items():
        got = float(last[column])
        if not np.isclose(got, want, rtol=1e-5, atol=1e-6, equal_nan=True):
            raise RunFileError(f"{history_path}: not the history of {run_path}: its last {column} is {got:g}, "
                               f"the run's {want:g} (give --histories in the order of --runs)")


def expressed_genomes(d: RunRecord) -> np.ndarray:
    return expressed_map(d.behaviour_cell, d.behaviour_fitness, d.active, d.n_bins)


def swarm_map_of_run(d: RunRecord) -> np.ndarray:
    """The fitness of the swarm-map of a run's final LocalMaps, merged under the run's own elite rule.

    The one swarm-map (:func:`edqd.maps.swarm_map`), rebuilt from what run.npz keeps of the LocalMaps
    (fitness and position decide every merge; genomes are not needed): a check of the stored swarm-map.
    """
    rule = EliteRule.from_config(d.config.get("evo", {}))
    lm = LocalMaps.empty(d.n_robots, 0, d.n_bins, rule)
    lm.fitness[...] = d.localmap_fitness
    lm.position[...] = d.localmap_position
    return swarm_map(lm).fitness[0]


def optimum_maps(d: RunRecord) -> np.ndarray:
    """The maps one run contributes to the optimum: its final LocalMaps (EDQD) or its expressed map (mEDEA-fps).

    These are exactly the maps whose precision the paper reports (Figs. 7 and 9), so every precision is
    in [0, 1]. An EDQD run's swarm-map is the cell-wise maximum of its LocalMaps and adds nothing.
    """
    if is_edqd(d.treatment):
        return d.localmap_fitness
    return expressed_genomes(d)[None]


def optimum_of_runs(runs: Iterable[RunRecord]) -> np.ndarray:
    """Best fitness per cell over every run of every treatment (paper §5.2): see :func:`optimum_maps`.

    Raises:
        ValueError: no run is given, or the runs' maps differ in size.
    """
    return optimum(optimum_maps(d) for d in runs)


def run_metrics(d: RunRecord, opt: np.ndarray, path: Path | str = "run.npz") -> dict[str, object]:
    """One row of :data:`METRIC_COLUMNS` for one run (definitions in docs/metrics.md).

    n_occ, the expressed map's QD-score and the active robots' fitness are computed for every treatment.
    LocalMap precision (the median over the swarm's LocalMaps) and the swarm-map's coverage, precision and
    QD-score are EDQD-only (NaN for mEDEA-fps, which has no LocalMaps in the paper's account); the
    precision of the expressed map is mEDEA-fps-only (NaN for EDQD, whose expressed maps are not part of
    the optimum, so their precision could exceed 1).

    Raises:
        RunFileError: the stored swarm-map is not the swarm-map of the stored LocalMaps.
        ValueError: a map does not fit ``opt`` (the optimum was computed over other runs).
    """
    name = d.treatment
    lm = d.localmap_fitness
    n_bins = d.n_bins
    active = d.active
    fit = d.behaviour_fitness[active]
    expressed = expressed_genomes(d)
    row: dict[str, object] = {
        "treatment": name,
        "seed": d.seed,
        "generations": d.generations,
        "n_robots": d.n_robots,
        "n_active": int(active.sum()),
        "n_occ": n_occ(d.behaviour_cell, active, n_bins),
        "localmap_precision": np.nan,
        "expressed_precision": np.nan,
        "swarm_map_coverage": np.nan,
        "swarm_map_precision": np.nan,
        "swarm_map_qd_score": np.nan,
        "expressed_qd_score": map_metrics(expressed)["qd_score"],
        "mean_fitness": float(fit.mean()) if fit.size else np.nan,
        "max_fitness": float(fit.max()) if fit.size else np.nan,
    }
    if is_edqd(name):
        sm = d.swarm_map_fitness
        if not np.array_equal(sm, swarm_map_of_run(d)):
            raise RunFileError(f"{path}: swarm_map_fitness is not the swarm-map of localmap_fitness")
        scores = map_metrics(sm)
        row["localmap_precision"] = median_localmap_precision(lm, opt, n_bins=n_bins)
        row["swarm_map_coverage"] = scores["coverage"]
        row["swarm_map_precision"] = float(precision(sm, opt, n_bins))
        row["swarm_map_qd_score"] = scores["qd_score"]
    else:
        row["expressed_precision"] = float(precision(expressed, opt, n_bins))
    return row


def localmap_rows(d: RunRecord, opt: np.ndarray) -> pd.DataFrame:
    """The precision of each LocalMap of one EDQD run (:data:`LOCALMAP_COLUMNS`); no rows for mEDEA-fps.

    ``localmap_precision`` of :func:`run_metrics` is the median of the non-NaN ``precision`` values.
    """
    name = d.treatment
    if not is_edqd(name):
        return pd.DataFrame(columns=list(LOCALMAP_COLUMNS))
    lm = d.localmap_fitness
    n_bins = d.n_bins
    return pd.DataFrame({
        "treatment": name,
        "seed": d.seed,
        "robot": np.arange(d.n_robots),
        "active": d.active.astype(bool),
        "filled_cells": filled_cells(lm),
        "precision": np.asarray(precision(lm, opt, n_bins), dtype=np.float64),
    }, columns=list(LOCALMAP_COLUMNS))


def metrics_tables(
    run_paths: Sequence[Path | str], history_paths: Sequence[Path | str], opt: np.ndarray
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, np.ndarray], pd.DataFrame]:
    """Per-run metrics, the long n_occ history, the maps of every run and every LocalMap's precision.

    Args:
        run_paths: run.npz of every run.
        history_paths: the history.csv of each run, in the same order.
        opt: the optimum from :func:`optimum_of_runs` over the same runs.

    Returns:
        ``(metrics, history, maps, localmaps)``: the metrics in :data:`METRIC_COLUMNS`, sorted by treatment
        and seed; the history in :data:`HISTORY_COLUMNS_OUT`; arrays ``treatment`` (n_runs,), ``seed``
        (n_runs,), ``expressed`` and ``swarm_map`` (n_runs, n_bins, n_bins) fitness maps (the swarm-map is all
        EMPTY for mEDEA-fps), in the order of ``metrics``; and :func:`localmap_rows` of every run.

    Raises:
        ValueError: the two lists differ in length, or two files hold the same treatment and seed.
        RunFileError: a file is missing, truncated or inconsistent (its message names it).
    """
    if len(run_paths) != len(history_paths):
        raise ValueError(f"history_paths: got {len(history_paths)} files for {len(run_paths)} runs")
    if not run_paths:
        raise ValueError("run_paths: no runs given")
    rows, hists, maps, lms = [], [], [], []
    seen: dict[tuple[str, int], Path | str] = {}
    for rp, hp in zip(run_paths, history_paths, strict=True):
        d = read_run(rp)
        key = (d.treatment, d.seed)
        if key in seen:
            raise ValueError(f"runs: {rp} and {seen[key]} both hold {key[0]} seed {key[1]}")
        seen[key] = rp
        row = run_metrics(d, opt, rp)
        h = load_history(hp, row["generations"])
        check_history_of_run(h, d, hp, rp)
        rows.append(row)
        hists.append(h.assign(treatment=key[0], seed=key[1]))
        sm = d.swarm_map_fitness if is_edqd(key[0]) else np.full_like(d.swarm_map_fitness, EMPTY)
        maps.append((key, expressed_genomes(d), sm))
        lms.append(localmap_rows(d, opt))
    metrics = pd.DataFrame(rows, columns=list(METRIC_COLUMNS))
    metrics = sort_runs(metrics)
    history = pd.concat(hists, ignore_index=True)[list(HISTORY_COLUMNS_OUT)]
    history = sort_runs(history, extra=("generation",))
    order = {k: i for i, (k, _, _) in enumerate(maps)}
    idx = [order[(t, s)] for t, s in zip(metrics["treatment"], metrics["seed"], strict=True)]
    arrays = {
        "treatment": np.array([maps[i][0][0] for i in idx]),
        "seed": np.array([maps[i][0][1] for i in idx], dtype=np.int64),
        "expressed": np.stack([maps[i][1] for i in idx]).astype(np.float32),
        "swarm_map": np.stack([maps[i][2] for i in idx]).astype(np.float32),
    }
    nonempty = [x for x in lms if len(x)]
    localmaps = pd.concat(nonempty, ignore_index=True) if nonempty else pd.DataFrame(columns=list(LOCALMAP_COLUMNS))
    localmaps = sort_runs(localmaps, extra=("robot",))
    return metrics, history, arrays, localmaps


def sort_runs(df: pd.DataFrame, extra: tuple[str, ...] = ()) -> pd.DataFrame:
    """Rows in the paper's treatment order, then by seed (and ``extra``)."""
    rank = {t: i for i, t in enumerate(TREATMENTS)}
    key = df["treatment"].map(lambda t: rank.get(t, len(rank)))
    out = df.assign(_rank=key).sort_values(["_rank", "treatment", "seed", *extra], kind="stable")
    return out.drop(columns="_rank").reset_index(drop=True)


def drop_missing(metrics: pd.DataFrame, column: str, treatments: Sequence[str]) -> pd.DataFrame:
    """The ``treatment``/``value`` table of one metric for ``treatments``, without NaN values (logged).

    Raises:
        ValueError: ``column`` is not a column of ``metrics``.
    """
    if column not in metrics.columns:
        raise ValueError(f"metric {column!r} is not a column of the metrics table; columns: {list(metrics.columns)}")
    sub = metrics.loc[metrics["treatment"].isin(list(treatments)), ["treatment", "seed", column]]
    nan = sub[column].isna()
    if nan.any():
        log.warning("%s: leaving out %d runs with no value: %s", column, int(nan.sum()),
                    ", ".join(f"{t} seed {s}" for t, s in sub.loc[nan, ["treatment", "seed"]].itertuples(index=False)))
    return sub.loc[~nan].rename(columns={column: "value"}).reset_index(drop=True)


# --------------------------------------------------------------------------------------------------------
# statistics of the metrics table (the ``stats`` rule)
# --------------------------------------------------------------------------------------------------------

PAIRWISE: dict[str, tuple[str, bool, str]] = {
    "n_occ": ("n_occ", False, "Table 2 (tab:uniqB)"),
    "localmap_precision": ("localmap_precision", True, "Table 4 (tab:precisionLM)"),
    "swarm_map_precision": ("swarm_map_precision", True, "Table 5 (tab:swarmP)"),
}
"""The pairwise comparisons: name -> (metrics column, EDQD variants only, the paper's table)."""


def pairwise_columns() -> list[str]:
    """Columns of a pairwise table (:func:`edqd.analysis.pairwise_table`), also when it has no rows."""
    from dataclasses import fields

    from edqd.analysis._stats import PairResult

    cols = ["treatment_a", "treatment_b", *(f.name for f in fields(PairResult))]
    k = cols.index("p_kruskal") + 1
    return [*cols[:k], "p_holm", "significant_holm", *cols[k:]]


def comparison_treatments(name: str, treatments: Sequence[str]) -> list[str]:
    """The treatments of ``treatments`` that comparison ``name`` of :data:`PAIRWISE` covers, in order."""
    if name not in PAIRWISE:
        raise ValueError(f"comparison: got {name!r}, allowed: {list(PAIRWISE)}")
    edqd_only = PAIRWISE[name][1]
    return [t for t in treatments if is_edqd(t) or not edqd_only]


def pairwise_stats(metrics: pd.DataFrame, name: str, treatments: Sequence[str], alpha: float) -> pd.DataFrame:
    """The paper's test chain for every pair of treatments on one metric, with Holm and effect sizes.

    Runs without a value (NaN) are left out and logged. With fewer than two treatments that have values,
    the table has no rows (but all its columns).
    """
    from edqd.analysis._stats import pairwise_table

    names = comparison_treatments(name, treatments)
    values = drop_missing(metrics, PAIRWISE[name][0], names)
    present = [t for t in names if t in set(values["treatment"])]
    if len(present) < 2:
        log.warning("%s: fewer than two treatments with values (%s); the table is empty", name, present)
        return pd.DataFrame(columns=["metric", *pairwise_columns()])
    table = pairwise_table(values[["treatment", "value"]], alpha=alpha, order=present)
    table.insert(0, "metric", name)
    return table[["metric", *pairwise_columns()]]


def omnibus_stats(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float) -> pd.DataFrame:
    """Kruskal-Wallis over all the treatments of each comparison at once (not in the paper; a summary).

    Columns: metric, treatments (joined by ", "), n (runs), statistic (H; NaN when every value is equal),
    p (1.0 when every value is equal), significant.
    """
    from scipy import stats

    rows = []
    for name, (column, _, _) in PAIRWISE.items():
        values = drop_missing(metrics, column, comparison_treatments(name, treatments))
        groups = [g.to_numpy(dtype=np.float64) for _, g in values.groupby("treatment", sort=False)["value"]]
        if len(groups) < 2:
            continue
        allv = np.concatenate(groups)
        if np.all(allv == allv[0]):
            h, p = float("nan"), 1.0
        else:
            res = stats.kruskal(*groups)
            h, p = float(res.statistic), float(res.pvalue)
        rows.append({"metric": name, "treatments": ", ".join(pd.unique(values["treatment"])), "n": int(allv.size),
                     "statistic": h, "p": p, "significant": bool(p < alpha)})
    return pd.DataFrame(rows, columns=["metric", "treatments", "n", "statistic", "p", "significant"])
