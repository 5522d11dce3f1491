"""Metrics, statistics, figures and the summary of the battery of changed worlds (edqd.battery, issue 12).

A changed world has its own best fitness: after ``poison`` every swarm earns less than before whatever it
does, so "fitness after / before" mixes the swarm's response with the change's size. Each change therefore
gets a **new-world reference**: the best ``reference_window``-generation mean of the mean fitness reached by
any run of any treatment, online or deployed, under that change (the best-in-any-run idea of the paper's
precision). Per run and change (docs/metrics.md, "The battery"):

- ``relative_fitness_after_change``: first lifetime after the change / the mean of the last
  ``baseline_window`` generations before it;
- ``fraction_after_change``: the first lifetime after the change / the reference;
- ``recovery_generations``: lifetimes until the mean fitness first reaches ``recovery_fraction`` x the
  reference (0: at once), censored at K (``recovered`` False);
- ``auc``: the mean of the K lifetimes' mean fitness / the reference (1: at the reference all along);
- ``library_best_fraction``: the library's best genome, evaluated once in the changed world / the reference;
- ``deployed_*``: the same for the library deployed (every robot starts from the library's best genome),
  and ``deploy_gain_auc`` = deployed ``auc`` - online ``auc`` of the same run;
- ``winner_cell``, ``winner_expected``: the map cell of the library's best genome and whether it lies in
  the cells the change should favour (Change.expected_cells), with ``library_expected_share``, the share of
  the library in those cells (what chance would give), and the best fitness in and outside them.
"""

from __future__ import annotations

import html
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from edqd.analysis._aggregate import sort_runs
from edqd.analysis._compare import a12_interval, bootstrap_stream
from edqd.analysis._names import is_edqd
from edqd.analysis._stats import compare_pair, pairwise_table

log = logging.getLogger("edqd.analysis")

METRICS: dict[str, tuple[str, str, bool]] = {
    "top10_relative_auc": ("top 10 % over the K lifetimes, relative (primary)", "mean over the K lifetimes of the "
                           "best 10 % of the swarm's fitness / the same in the final lifetime before the change",
                           True),
    "relative_auc": ("mean over the K lifetimes, relative", "mean fitness over the K lifetimes / the run's mean "
                     "over its last baseline_window generations", True),
    "best_relative_auc": ("best robot over the K lifetimes, relative", "the best robot's fitness over the K "
                          "lifetimes / the same over the last baseline_window generations", True),
    "relative_fitness_after_change": ("fitness just after the change, relative", "first lifetime's mean fitness / "
                                      "the run's own level before", True),
    "auc": ("area under the fitness curve", "mean fitness over the K lifetimes / the new-world reference", True),
    "top10_auc": ("top 10 % over the K lifetimes / reference", "mean of the top 10 % over the K lifetimes / the "
                  "change's top-10 % reference", True),
    "recovery_generations": ("generations to recover", "lifetimes until the mean fitness reaches the recovery "
                             "fraction of the reference (censored at K)", False),
    "deployed_top10_relative_auc": ("top 10 %, library deployed, relative", "as top10_relative_auc, every robot "
                                    "starting from the library's winner", True),
    "deploy_gain_relative": ("gain of deploying the library, relative", "(deployed - online mean fitness over the "
                             "K lifetimes) / the run's own level before", True),
    "deploy_gain_did": ("gain of deploying beyond the control's", "deploy_gain_relative under this change - the "
                        "same run's under scarcity (difference in differences)", True),
    "library_coverage_after": ("library's coverage in the changed world", "distinct cells of the library's "
                               "genomes by their behaviour in the changed world", True),
    "library_qd_retained": ("library's QD-score kept", "QD-score of the library in the changed world / its "
                            "QD-score before (each cell's best fitness, summed)", True),
    "winner_vs_best": ("library's winner vs the swarm's best robot", "the winner's mean fitness over the "
                       "re-evaluations / the online swarm's best robot in the first lifetime after the change",
                       True),
}
"""Metrics with a pairwise test per change: name -> (label, what it is, higher is better). The first is the
primary metric (``PRIMARY``), the only one a verdict reads; the others are described with A12 and its interval."""

PRIMARY: dict[str, str] = {k: "top10_relative_auc" for k in
                           ("vanish", "vanish_replace", "poison", "relocate", "scarcity", "neutral",
                            "relocate_distance")}
"""The pre-registered primary metric per change kind (docs/metrics.md, "The battery"): the same for every change."""

CONTROL = "scarcity"
"""The change whose deploy gain every other change's is compared with (``deploy_gain_did``)."""

RUN_COLUMNS = ("treatment", "seed", "change", "kind", "reference", "baseline_fitness", "fitness_after_change",
               "relative_fitness_after_change", "fraction_after_change", "recovery_generations", "recovered", "auc",
               "final_fraction", "relative_auc", "baseline_best", "best_relative_auc", "baseline_top10",
               "top10_relative_auc", "top10_reference", "top10_auc", "collapsed_lifetimes", "library_size",
               "library_best_fitness", "library_best_fraction", "library_coverage_before", "library_coverage_after",
               "library_qd_before", "library_qd_after", "library_qd_retained", "winner_fitness",
               "winner_fitness_reevaluated", "best_after_change", "winner_vs_best", "deployed_fraction_after_change",
               "deployed_recovery_generations", "deployed_recovered", "deployed_auc", "deployed_relative_auc",
               "deployed_top10_relative_auc", "deploy_gain_auc", "deploy_gain_relative", "deploy_gain_did",
               "winner_cell", "winner_ratio_bin", "winner_distance_bin", "winner_ties", "winner_expected",
               "library_expected_share", "library_best_expected", "library_best_other", "horizon")
N_RESAMPLES = 9999
"""Bootstrap resamples of every A12 interval."""

PRIMARY_COLUMNS = ("change", "metric", "variant", "baseline", "n_variant", "n_baseline", "median_variant",
                   "median_baseline", "test", "p", "p_holm", "significant_holm", "a12", "a12_low", "a12_high",
                   "favours")

CURVE_COLUMNS = ("treatment", "seed", "change", "arm", "since_change", "mean_fitness", "best_fitness",
                 "top10_fitness")
ARMS = ("online", "deployed")
LEVELS = ("mean_fitness", "best_fitness", "top10_fitness")


# ----------------------------------------------------------------------------------------------- shared measures
def _curve(curve: Sequence[float] | np.ndarray) -> np.ndarray:
    c = np.asarray(curve, dtype=np.float64)
    if c.ndim != 1 or c.size == 0:
        raise ValueError(f"curve: need a non-empty 1-D sequence of mean fitness values, got shape {c.shape}")
    return c


def recovery_generations(curve: Sequence[float] | np.ndarray, target: float) -> tuple[int, bool]:
    """Lifetimes after the change until ``curve`` first reaches ``target``: (k, True), or (K, False).

    ``curve[k]`` is the mean fitness of the k-th lifetime after the change (k = 0 is the first), so 0
    means recovered at once; a curve that never reaches the target is censored at its length K. NaN
    (no active robot) never counts as reached.
    """
    c = _curve(curve)
    hit = np.flatnonzero(c >= target)
    return (int(hit[0]), True) if hit.size else (int(c.size), False)


def baseline_fitness(history: pd.DataFrame, window: int, column: str = "mean_fitness") -> float:
    """Mean of one history column (the swarm's mean fitness) over the last ``window`` generations of a run."""
    if window < 1:
        raise ValueError(f"baseline_window: got {window!r}, allowed: an integer >= 1")
    return float(np.nanmean(history[column].to_numpy(dtype=np.float64)[-window:]))


def relative_level(curve: Sequence[float] | np.ndarray, before: float) -> float:
    """mean(curve) / before, a lifetime with no active robot counting 0 (kept, not dropped); NaN if before <= 0."""
    c = np.nan_to_num(_curve(curve), nan=0.0)
    return float(c.mean() / before) if before is not None and np.isfinite(before) and before > 0 else float("nan")


def stats_per_change(metrics: pd.DataFrame, changes: Sequence[str], metric_names: Sequence[str],
                     treatments: Sequence[str], alpha: float, label: str) -> pd.DataFrame:
    """The pairwise test chain for each of ``changes`` and ``metric_names``, one long table.

    Runs without a value are left out; a metric with fewer than two treatments with values has no rows
    (logged, under ``label``).
    """
    out = []
    for change in changes:
        sub = metrics.loc[metrics["change"] == change]
        for metric in metric_names:
            vals = sub.loc[sub["treatment"].isin(treatments), ["treatment", metric]].rename(columns={metric: "value"})
            vals = vals.loc[vals["value"].notna()].astype({"value": np.float64})
            present = [t for t in treatments if t in set(vals["treatment"])]
            if len(present) < 2:
                log.warning("%s %s, %s: fewer than two treatments with values", label, change, metric)
                continue
            dropped = int(sub.loc[sub["treatment"].isin(treatments), metric].isna().sum())
            if dropped:
                log.warning("%s %s, %s: %d runs without a value left out", label, change, metric, dropped)
            t = pairwise_table(vals, alpha=alpha, order=present)
            t.insert(0, "metric", metric)
            t.insert(0, "change", change)
            add_a12_intervals(t, vals, f"{label}/{change}/{metric}")
            out.append(t)
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame(columns=["change", "metric"])


def _interval(x: np.ndarray, y: np.ndarray, rng: np.random.Generator,
              n_resamples: int = N_RESAMPLES) -> tuple[float, float, float]:
    """``a12_interval``, NaN where a sample has fewer than 2 values (a pairwise table accepts n = 1)."""
    if x.size < 2 or y.size < 2:
        return float("nan"), float("nan"), float("nan")
    return a12_interval(x, y, rng, n_resamples)


def add_a12_intervals(table: pd.DataFrame, values: pd.DataFrame, comparison: str,
                      n_resamples: int = N_RESAMPLES) -> None:
    """Columns a12_low and a12_high (BCa 95 %) after a12 in a pairwise table, in place, each pair from its stream.

    Every comparison shown gets its interval (issue 34); the stream is named by ``comparison`` and the pair.
    """
    groups = {str(t): g.to_numpy(np.float64) for t, g in values.groupby("treatment", sort=False)["value"]}
    lo, hi = [], []
    for a, b in zip(table["treatment_a"], table["treatment_b"], strict=True):
        _, low, high = _interval(groups[a], groups[b], bootstrap_stream(comparison, a, b), n_resamples)
        lo.append(low)
        hi.append(high)
    at = table.columns.get_loc("a12") + 1
    table.insert(at, "a12_low", lo)
    table.insert(at + 1, "a12_high", hi)


def primary_tests(metrics: pd.DataFrame, changes: Sequence[str], primary: Mapping[str, str],
                  treatments: Sequence[str], alpha: float, label: str, baseline: str = "mEDEA-fps",
                  higher_is_better: Mapping[str, bool] | None = None) -> pd.DataFrame:
    """The comparisons that enter the verdicts: per change, each EDQD variant against ``baseline``, primary metric only.

    ``primary`` maps each change to its one pre-registered metric (docs/metrics.md). p is the paper's chain
    (``compare_pair``); Holm's adjustment runs over every row of this table, all changes together: the family
    is exactly the comparisons that some verdict reads, so no verdict of the experiment is wrong with
    probability above ``alpha`` when EDQD and mEDEA-fps do not differ. A12 (variant against baseline) with its
    BCa 95 % interval. ``favours`` names the side a significant row favours (higher is better unless
    ``higher_is_better`` says otherwise).
    """
    from statsmodels.stats.multitest import multipletests

    better = dict(higher_is_better or {})
    rows = []
    for change in changes:
        metric = primary[change]
        sub = metrics.loc[metrics["change"] == change]
        base = sub.loc[sub["treatment"] == baseline, metric].dropna().to_numpy(np.float64)
        for v in [t for t in treatments if is_edqd(t)]:
            x = sub.loc[sub["treatment"] == v, metric].dropna().to_numpy(np.float64)
            missing = int(sub.loc[sub["treatment"].isin([v, baseline]), metric].isna().sum())
            if missing:  # only a run whose level before was 0 or unknown has none (a collapse counts 0)
                log.warning("%s %s, %s: %d runs of %s or %s without a value left out", label, change, metric,
                            missing, v, baseline)
            if x.size == 0 or base.size == 0:
                continue
            r = compare_pair(x, base, alpha)
            _, low, high = _interval(x, base, bootstrap_stream(f"{label}/primary/{change}/{metric}", v, baseline))
            a12 = r.a12
            rows.append({"change": change, "metric": metric, "variant": v, "baseline": baseline,
                         "n_variant": int(x.size), "n_baseline": int(base.size), "median_variant": r.median_a,
                         "median_baseline": r.median_b, "test": r.test, "p": r.p, "a12": a12, "a12_low": low,
                         "a12_high": high, "direction": r.direction, "higher": better.get(metric, True)})
    table = pd.DataFrame(rows)
    if table.empty:
        return pd.DataFrame(columns=list(PRIMARY_COLUMNS))
    reject, p_holm, _, _ = multipletests(table["p"].to_numpy(np.float64), alpha=alpha, method="holm")
    table["p_holm"] = p_holm
    table["significant_holm"] = reject.astype(bool)
    # the side of a significant row: the chain's direction (variant vs baseline), read with higher-is-better
    up = table["direction"] == ">"
    table["favours"] = np.where(~table["significant_holm"], "",
                                np.where(up == table["higher"], "EDQD", baseline))
    return table[list(PRIMARY_COLUMNS)]


def _favours(row: Mapping[str, object], edqd_first: bool, metrics: Mapping[str, tuple[str, str, bool]],
             significant: str) -> str:
    """Which side a significant pair favours: 'EDQD', 'mEDEA-fps' or '' (not significant)."""
    if str(row[significant]).lower() != "true":
        return ""
    higher_better = metrics[str(row["metric"])][2]
    a_higher = row["direction"] == ">"
    edqd_higher = a_higher if edqd_first else not a_higher
    return "EDQD" if edqd_higher == higher_better else "mEDEA-fps"


def _against_baseline(stats: pd.DataFrame, baseline: str = "mEDEA-fps", *,
                         metrics: Mapping[str, tuple[str, str, bool]], significant: str = "significant",
                         p: str = "p") -> pd.DataFrame:
    """The rows of ``stats`` that compare an EDQD variant with ``baseline``, with the side each favours.

    ``metrics`` says for each metric whether higher is better; ``significant`` and ``p`` name the columns
    of ``stats`` to read (here the Holm-adjusted ones) and ``p`` the output's p column.
    """
    rows = []
    for r in stats.to_dict("records"):
        a, b = r["treatment_a"], r["treatment_b"]
        if baseline not in (a, b) or not (is_edqd(a) or is_edqd(b)):
            continue
        rows.append({"change": r["change"], "metric": r["metric"], "variant": a if b == baseline else b,
                     "favours": _favours(r, b == baseline, metrics, significant), p: r[p]})
    return pd.DataFrame(rows, columns=["change", "metric", "variant", "favours", p])


def verdict(comparisons: pd.DataFrame) -> str:
    """The hypothesis against the data, by a fixed rule over the EDQD vs mEDEA-fps comparisons.

    supported: some significant comparison favours EDQD and none favours mEDEA-fps; contradicted: the
    reverse; mixed: both occur; not supported: none is significant.
    """
    n_edqd = int((comparisons["favours"] == "EDQD").sum())
    n_base = int((comparisons["favours"] == "mEDEA-fps").sum())
    if n_edqd and not n_base:
        return "supported"
    if n_base and not n_edqd:
        return "contradicted"
    return "mixed" if n_edqd else "not supported"


def primary_table_html(primary: pd.DataFrame, caption: str) -> str:
    """The verdicts' family as an HTML table: medians, p, Holm p, A12 and its 95 % interval, the side favoured."""
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "change", "variant", "median (variant)", "median (mEDEA-fps)", "test", "p", "Holm p", "A12 [95% CI]",
        "favours"))
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in (
        r["change"], r["variant"], _fmt(r["median_variant"]), _fmt(r["median_baseline"]), r["test"],
        f"{r['p']:.3g}", f"{r['p_holm']:.3g}", f"{_fmt(r['a12'])} [{_fmt(r['a12_low'])}, {_fmt(r['a12_high'])}]",
        r["favours"] or "neither")) + "</tr>" for r in primary.to_dict("records"))
    return (f"<table><caption>{html.escape(caption)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>")


# ----------------------------------------------------------------------------------------------- metrics
def best_window_mean(curve: Sequence[float] | np.ndarray, window: int) -> float:
    """The best mean of ``window`` consecutive values of ``curve`` (all of it when shorter); NaN counts as 0."""
    c = np.nan_to_num(np.asarray(curve, np.float64), nan=0.0)
    if c.size == 0:
        return float("nan")
    w = max(1, min(int(window), c.size))
    s = np.concatenate([[0.0], np.cumsum(c)])
    return float(np.max((s[w:] - s[:-w]) / w))


def reference(curves: Sequence[np.ndarray], window: int) -> float:
    """The new-world reference of one change: the best ``window``-generation mean over every curve given."""
    vals = [best_window_mean(c, window) for c in curves if len(c)]
    return float(max(vals)) if vals else float("nan")


def _ratio(x: float, ref: float) -> float:
    return float(x / ref) if ref > 0 and np.isfinite(x) else float("nan")


def curve_metrics(curve: np.ndarray, ref: float, recovery_fraction: float, window: int) -> dict[str, object]:
    """fraction_after_change, recovery_generations, recovered, auc and final_fraction of one curve.

    A lifetime with no active robot (NaN) counts 0 in every one (so a collapsed run is kept and counted, not
    dropped by a NaN) and never counts as recovered.
    """
    if not 0 < recovery_fraction <= 1:
        raise ValueError(f"recovery_fraction: got {recovery_fraction!r}, allowed: a number in (0, 1]")
    raw = np.asarray(curve, np.float64)
    c = np.nan_to_num(raw, nan=0.0)
    k, hit = recovery_generations(raw, recovery_fraction * ref) if ref > 0 else (int(c.size), False)
    w = max(1, min(window, c.size))
    return {"fraction_after_change": _ratio(float(c[0]), ref), "recovery_generations": k, "recovered": hit,
            "auc": _ratio(float(c.mean()), ref), "final_fraction": _ratio(float(c[-w:].mean()), ref)}


def library_coverage_qd(cells: np.ndarray, fitness: np.ndarray) -> tuple[int, float]:
    """(coverage, QD-score) of a library as a map: its distinct cells, the sum of each cell's best fitness.

    Why: the library is the swarm's memory; in the changed world (cells and fitness of its evaluation there)
    these say whether it still spans behaviours and how good they are, the "future-proof library" question.
    """
    c, f = np.asarray(cells, np.int64), np.asarray(fitness, np.float64)
    if c.size == 0:
        return 0, 0.0
    best = pd.Series(f).groupby(c).max()
    return int(best.size), float(best.sum())


def winner_credit(fitness: np.ndarray, cells: np.ndarray, mask: np.ndarray | None) -> tuple[float | None, int]:
    """(the share of the library's tied-best genomes that lie in ``mask``, how many tie): credit split over ties.

    With integer fitness several genomes often tie at the best; counting only one of them (argmax: the lowest
    flat cell) would lean to the low ratio bins (issue 34). Each tied genome gets an equal share of the credit.
    None where there is no mask (scarcity) or no genome.
    """
    f = np.asarray(fitness, np.float64)
    if f.size == 0:
        return None, 0
    tied = np.flatnonzero(f == f.max())
    if mask is None:
        return None, int(tied.size)
    return float(mask.reshape(-1)[np.asarray(cells, np.int64)[tied]].mean()), int(tied.size)


def _levels(table: pd.DataFrame) -> dict[str, np.ndarray]:
    t = table.sort_values("since_change")
    return {c: (t[c].to_numpy(np.float64) if c in t else np.full(len(t), np.nan)) for c in LEVELS}


def collect(jobs: Sequence[tuple[str, int, dict, Path, Path]], recovery_fraction: float, reference_window: int,
            baseline_window: int, plot_before: int) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(metrics per run and change, curves around each change, the reference per change) of every job.

    ``jobs`` rows: (treatment, seed, experiment.json's content, the run's directory, the experiment's
    directory). Curves are long (CURVE_COLUMNS); negative ``since_change`` is before the change (the last
    ``plot_before`` generations of the run, arm "online"; the history has no top 10 %, NaN there).
    """
    from edqd.analysis._aggregate import load_history
    from edqd.changes import change_named
    from edqd.maps import cells_of_flat
    from edqd.record import RUN_FILE, read_run

    loaded = []
    histories: dict[Path, pd.DataFrame] = {}
    for treatment, seed, meta, run_dir, exp_dir in jobs:
        run_dir, exp_dir = Path(run_dir), Path(exp_dir)
        if run_dir not in histories:
            histories[run_dir] = load_history(run_dir / "history.csv")
        arms = {"online": pd.read_csv(exp_dir / "adaptation.csv")}
        if meta.get("deployed"):
            arms["deployed"] = pd.read_csv(exp_dir / "deployed.csv")
        curves = {a: _levels(t) for a, t in arms.items()}
        loaded.append((treatment, seed, meta, run_dir, exp_dir, curves, pd.read_csv(exp_dir / "library.csv")))
    refs, refs_top = {}, {}
    for change in dict.fromkeys(m["change"] for _, _, m, *_ in loaded):
        mine = [cs for _, _, m, _, _, cs, _ in loaded if m["change"] == change]
        refs[change] = reference([c["mean_fitness"] for cs in mine for c in cs.values()], reference_window)
        refs_top[change] = reference([c["top10_fitness"] for cs in mine for c in cs.values()
                                      if np.isfinite(c["top10_fitness"]).any()], reference_window)
    rows, curve_rows = [], []
    n_bins_of: dict[Path, int] = {}
    for treatment, seed, meta, run_dir, _, curves, lib in loaded:
        change = change_named(meta["change"], {k: meta[k] for k in ("poison_value",) if k in meta})
        ref, ref_top = refs[meta["change"]], refs_top[meta["change"]]
        hist = histories[run_dir]
        before = dict(meta.get("before_change") or {})
        base = baseline_fitness(hist, baseline_window)
        base_best = baseline_fitness(hist, baseline_window, "max_fitness")
        base_top = float(before.get("top10_fitness", np.nan))
        on_c = curves["online"]
        on = curve_metrics(on_c["mean_fitness"], ref, recovery_fraction, reference_window)
        dep_c = curves.get("deployed")
        dep = (curve_metrics(dep_c["mean_fitness"], ref, recovery_fraction, reference_window) if dep_c is not None
               else dict.fromkeys(("fraction_after_change", "recovery_generations", "recovered", "auc"), np.nan))
        if run_dir not in n_bins_of:
            n_bins_of[run_dir] = int(read_run(run_dir / RUN_FILE).n_bins)
        n_bins = n_bins_of[run_dir]
        fit = lib["fitness"].to_numpy(np.float64)
        cells = lib["cell"].to_numpy(np.int64)
        g = meta.get("deployed_genome")
        best = int(g) if g is not None else (int(np.argmax(fit)) if fit.size else -1)
        mask = change.expected_cells(n_bins)
        cell = int(cells[best]) if best >= 0 else -1
        ri, di = cells_of_flat(cell, n_bins)
        credit, ties = winner_credit(fit, cells, mask)
        inside = mask.reshape(-1)[cells] if mask is not None and fit.size else np.zeros(fit.size, bool)
        share = float(inside.mean()) if mask is not None and fit.size else float("nan")
        best_in = float(fit[inside].max()) if inside.any() else float("nan")
        best_out = float(fit[~inside].max()) if mask is not None and (~inside).any() else float("nan")
        cov_b, qd_b = library_coverage_qd(cells, lib["fitness_before"].to_numpy(np.float64))
        if "cell_after" in lib:
            cov_a, qd_a = library_coverage_qd(lib["cell_after"].to_numpy(np.int64), fit)
        else:
            cov_a, qd_a = np.nan, np.nan
        reeval = (float(lib["fitness_reevaluated"].iloc[best]) if best >= 0 and "fitness_reevaluated" in lib
                  else float("nan"))
        first_best = float(np.nan_to_num(on_c["best_fitness"][0], nan=0.0))
        mean_on = float(np.nan_to_num(on_c["mean_fitness"], nan=0.0).mean())
        mean_dep = float(np.nan_to_num(dep_c["mean_fitness"], nan=0.0).mean()) if dep_c is not None else np.nan
        first = float(np.nan_to_num(on_c["mean_fitness"][0], nan=0.0))
        rows.append({
            "treatment": treatment, "seed": seed, "change": meta["change"], "kind": change.kind, "reference": ref,
            "baseline_fitness": base, "fitness_after_change": first,
            "relative_fitness_after_change": _ratio(first, base), **on,
            "relative_auc": relative_level(on_c["mean_fitness"], base), "baseline_best": base_best,
            "best_relative_auc": relative_level(on_c["best_fitness"], base_best), "baseline_top10": base_top,
            "top10_relative_auc": relative_level(on_c["top10_fitness"], base_top), "top10_reference": ref_top,
            "top10_auc": relative_level(on_c["top10_fitness"], ref_top),
            "collapsed_lifetimes": int(np.isnan(on_c["mean_fitness"]).sum()),
            "library_size": int(fit.size), "library_best_fitness": float(fit.max()) if fit.size else np.nan,
            "library_best_fraction": _ratio(float(fit.max()), ref) if fit.size else np.nan,
            "library_coverage_before": cov_b, "library_coverage_after": cov_a, "library_qd_before": qd_b,
            "library_qd_after": qd_a, "library_qd_retained": _ratio(qd_a, qd_b),
            "winner_fitness": float(fit[best]) if best >= 0 else np.nan, "winner_fitness_reevaluated": reeval,
            "best_after_change": first_best, "winner_vs_best": _ratio(reeval, first_best),
            "deployed_fraction_after_change": dep["fraction_after_change"],
            "deployed_recovery_generations": dep["recovery_generations"], "deployed_recovered": dep["recovered"],
            "deployed_auc": dep["auc"],
            "deployed_relative_auc": relative_level(dep_c["mean_fitness"], base) if dep_c is not None else np.nan,
            "deployed_top10_relative_auc": (relative_level(dep_c["top10_fitness"], base_top) if dep_c is not None
                                            else np.nan),
            "deploy_gain_auc": dep["auc"] - on["auc"], "deploy_gain_relative": _ratio(mean_dep - mean_on, base),
            "deploy_gain_did": np.nan,
            "winner_cell": cell, "winner_ratio_bin": int(ri) if best >= 0 else -1,
            "winner_distance_bin": int(di) if best >= 0 else -1, "winner_ties": ties,
            "winner_expected": credit, "library_expected_share": share, "library_best_expected": best_in,
            "library_best_other": best_out, "horizon": int(on_c["mean_fitness"].size)})
        before_t = hist.tail(plot_before)
        curve_rows.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": meta["change"],
                                        "arm": "online", "since_change": before_t["generation"].to_numpy() - len(hist),
                                        "mean_fitness": before_t["mean_fitness"].to_numpy(),
                                        "best_fitness": before_t["max_fitness"].to_numpy(),
                                        "top10_fitness": np.nan}))
        for arm, c in curves.items():
            curve_rows.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": meta["change"],
                                            "arm": arm, "since_change": np.arange(c["mean_fitness"].size), **c}))
    metrics = pd.DataFrame(rows, columns=list(RUN_COLUMNS))
    metrics["deploy_gain_did"] = difference_in_differences(metrics)
    metrics = sort_runs(metrics, ("change",))
    curves_t = (pd.concat(curve_rows, ignore_index=True) if curve_rows
                else pd.DataFrame(columns=list(CURVE_COLUMNS)))
    refs_t = pd.DataFrame({"change": list(refs), "reference": list(refs.values()),
                           "top10_reference": [refs_top[c] for c in refs]})
    return metrics, curves_t, refs_t


def difference_in_differences(metrics: pd.DataFrame, column: str = "deploy_gain_relative",
                              control: str = CONTROL) -> pd.Series:
    """Each row's ``column`` minus the same run's (treatment, seed) under ``control``; NaN for the control itself.

    Why: deploying a library helps any swarm whose mean lies below its best genome, a diverse one most, under
    any change (the scarcity control too: issue 34). The gain beyond the control's, in the same run and the
    same units (the run's own level before), is the part that the change itself causes.
    """
    ctl = metrics.loc[metrics["change"] == control].set_index(["treatment", "seed"])[column]
    ctl = ctl[~ctl.index.duplicated()]
    keys = pd.MultiIndex.from_frame(metrics[["treatment", "seed"]])
    other = ctl.reindex(keys).to_numpy(np.float64)
    out = metrics[column].to_numpy(np.float64) - other
    out[(metrics["change"] == control).to_numpy()] = np.nan
    return pd.Series(out, index=metrics.index)


def changes_in(metrics: pd.DataFrame, order: Sequence[str] | None = None) -> list[str]:
    """The changes of ``metrics``, in ``order`` (the battery's) where given, else as they appear."""
    present = list(dict.fromkeys(metrics["change"]))
    return [c for c in order if c in present] if order else present


# ----------------------------------------------------------------------------------------------- statistics
def battery_stats(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float,
                  changes: Sequence[str] | None = None) -> pd.DataFrame:
    """The paper's pairwise test chain (Holm over each table's pairs, effect sizes) per change and metric.

    Columns: change, metric, then those of :func:`edqd.analysis.pairwise_table`.
    """
    return stats_per_change(metrics, changes_in(metrics, changes), list(METRICS), treatments, alpha, "battery")


def deploy_tests(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float,
                 changes: Sequence[str] | None = None) -> pd.DataFrame:
    """Deployed against online adaptation of the same runs, and that gain against the scarcity control's.

    Per change and treatment, Wilcoxon's signed-rank test of the paired AUCs (``p``) and of the difference in
    differences ``deploy_gain_did`` (``p_did``: is the gain larger than under scarcity, in the same run?), each
    Holm-adjusted over the treatments of the change.
    """
    from scipy import stats
    from statsmodels.stats.multitest import multipletests

    def signed_rank(d: np.ndarray) -> float:
        return float(stats.wilcoxon(d).pvalue) if d.size >= 2 and np.any(d != 0) else 1.0

    rows = []
    for change in changes_in(metrics, changes):
        part = []
        for t in treatments:
            sub = metrics.loc[(metrics["change"] == change) & (metrics["treatment"] == t)]
            d = (sub["deployed_auc"] - sub["auc"]).dropna().to_numpy(np.float64)
            if d.size == 0:
                continue
            did = sub["deploy_gain_did"].dropna().to_numpy(np.float64)
            part.append({"change": change, "treatment": t, "n": int(d.size), "median_online_auc":
                         float(sub["auc"].median()), "median_deployed_auc": float(sub["deployed_auc"].median()),
                         "median_gain": float(np.median(d)), "p": signed_rank(d),
                         "n_did": int(did.size), "median_did": float(np.median(did)) if did.size else np.nan,
                         "p_did": signed_rank(did) if did.size else np.nan})
        if part:
            reject, p_holm, _, _ = multipletests([r["p"] for r in part], alpha=alpha, method="holm")
            for r, rej, ph in zip(part, reject, p_holm, strict=True):
                r["p_holm"] = float(ph)
                r["significant_holm"] = bool(rej)
                r["p_did_holm"], r["significant_did_holm"] = np.nan, False
            with_did = [r for r in part if np.isfinite(r["p_did"])]
            if with_did:
                rej_d, p_d, _, _ = multipletests([r["p_did"] for r in with_did], alpha=alpha, method="holm")
                for r, rej, ph in zip(with_did, rej_d, p_d, strict=True):
                    r["p_did_holm"] = float(ph)
                    r["significant_did_holm"] = bool(rej)
            rows += part
    cols = ["change", "treatment", "n", "median_online_auc", "median_deployed_auc", "median_gain", "p", "p_holm",
            "significant_holm", "n_did", "median_did", "p_did", "p_did_holm", "significant_did_holm"]
    return pd.DataFrame(rows, columns=cols)


def primary_family(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float,
                   changes: Sequence[str] | None = None) -> pd.DataFrame:
    """Every comparison a verdict reads: per change, each EDQD variant vs mEDEA-fps on the change's PRIMARY metric.

    Holm over all rows, every change together (docs/metrics.md, "The battery": the family is the battery's
    verdicts), A12 with its BCa 95 % interval; ``primary_tests``.
    """
    from edqd.changes import change_named

    order = changes_in(metrics, changes)
    primary = {c: PRIMARY[change_named(c, {}).kind] for c in order}
    better = {m: METRICS[m][2] for m in set(primary.values())}
    return primary_tests(metrics, order, primary, treatments, alpha, "battery", higher_is_better=better)


def baseline_comparisons(stats: pd.DataFrame, baseline: str = "mEDEA-fps") -> pd.DataFrame:
    """The rows of ``stats`` that compare an EDQD variant with ``baseline``, with the side each favours after Holm.

    Descriptive (each table's own Holm); the verdicts read ``primary_family`` only.
    """
    return _against_baseline(stats, baseline, metrics=METRICS, significant="significant_holm", p="p_holm")


def verdicts(primary: pd.DataFrame, changes: Sequence[str]) -> dict[str, str]:
    """Each change's verdict by the rule of docs/metrics.md ("The battery"), fixed before any paper-size run.

    The rule of ``verdict`` over that change's rows of ``primary_family``.
    """
    return {c: verdict(primary.loc[primary["change"] == c]) for c in changes}


def _fmt(x: object, digits: int = 2) -> str:
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return "n/a"
    return f"{v:.{digits}f}" if np.isfinite(v) else "n/a"


def cell_table(metrics: pd.DataFrame, changes: Sequence[str] | None = None) -> pd.DataFrame:
    """Per change and EDQD variant: how often the library's winning genome lies in the expected cells.

    ``winner_expected`` sums each run's credit (the share of its tied-best genomes in those cells, ``winner_credit``).
    """
    rows = []
    for change in changes_in(metrics, changes):
        sub = metrics.loc[(metrics["change"] == change) & metrics["treatment"].map(is_edqd)
                          & metrics["winner_expected"].notna()]
        for t, g in sub.groupby("treatment", sort=False):
            won = g["winner_expected"].astype(np.float64)  # a share of the credit where genomes tie at the best
            rows.append({"change": change, "treatment": t, "runs": len(g), "winner_expected": float(won.sum()),
                         "share_expected": float(won.mean()),
                         "library_expected_share": float(g["library_expected_share"].median()),
                         "median_best_expected": float(g["library_best_expected"].median()),
                         "median_best_other": float(g["library_best_other"].median())})
    return pd.DataFrame(rows, columns=["change", "treatment", "runs", "winner_expected", "share_expected",
                                       "library_expected_share", "median_best_expected", "median_best_other"])


def _primary_of(metrics: pd.DataFrame, settings: Mapping[str, object], order: Sequence[str]) -> pd.DataFrame:
    ts = list(settings.get("treatments") or dict.fromkeys(metrics["treatment"]))
    return primary_family(metrics, ts, float(settings["alpha"]), order)


def summary_paragraph(metrics: pd.DataFrame, stats: pd.DataFrame, deploy: pd.DataFrame,
                      settings: Mapping[str, object], changes: Sequence[str] | None = None) -> str:
    """The result in plain text, one sentence group per change, every number computed from the tables.

    The verdicts read ``primary_family`` (from ``settings``' treatments and alpha) only; ``stats`` is for the
    tables of every metric.
    """
    from edqd.changes import change_named

    order = changes_in(metrics, changes)
    primary = _primary_of(metrics, settings, order)
    cells = cell_table(metrics, order)
    parts = []
    for change in order:
        sub = metrics.loc[metrics["change"] == change]
        g = sub.groupby("treatment", sort=False)
        ts = list(g.groups)
        top, rel = g["top10_relative_auc"].median(), g["relative_auc"].median()
        collapsed = g["collapsed_lifetimes"].agg(lambda x: int((x > 0).sum()))
        text = (f"{change}: over the K lifetimes after the change the top 10 % of the swarm keeps "
                + ", ".join(f"{_fmt(100 * top[t], 0)}% ({t})" for t in ts)
                + " of its level before (medians; the primary metric), the swarm's mean "
                + ", ".join(f"{_fmt(100 * rel[t], 0)}% ({t})" for t in ts)
                + "; runs with a lifetime of no active robot (kept, counted as 0): "
                + ", ".join(f"{collapsed[t]} ({t})" for t in ts))
        d = deploy.loc[deploy["change"] == change].set_index("treatment")
        if len(d) and d["n_did"].sum() > 0:
            text += ("; deploying the library gains, beyond the same run's gain under scarcity (in units of the "
                     "run's own level), a median of " + ", ".join(
                         f"{_fmt(d.loc[t, 'median_did'])} ({t}, Holm p = {_fmt(d.loc[t, 'p_did_holm'], 3)})"
                         for t in ts if t in d.index))
        cl = cells.loc[cells["change"] == change]
        expect = change_named(change, {}).expectation()
        if len(cl):
            text += (f". The library's best genome lies in the expected cells ({expect}) in "
                     + ", ".join(f"{_fmt(r['winner_expected'], 1)}/{r['runs']} runs of {r['treatment']} (ties "
                                 f"share the credit; library share {_fmt(100 * r['library_expected_share'], 0)}%)"
                                 for r in cl.to_dict("records")))
        c = primary.loc[primary["change"] == change]
        n_e, n_b = int((c["favours"] == "EDQD").sum()), int((c["favours"] == "mEDEA-fps").sum())
        text += (f". Of its {len(c)} primary comparisons of an EDQD variant with mEDEA-fps, {n_e} favour EDQD "
                 f"and {n_b} mEDEA-fps after Holm over all {len(primary)} of the battery: {verdict(c)}.")
        parts.append(text)
    return " ".join(parts)


# ----------------------------------------------------------------------------------------------- report
DEPLOY_MAPS_WORDS = {
    "library": "every robot's maps holding the library as re-evaluated (each genome in its changed-world cell at "
               "its changed-world fitness)",
    "clear": "every robot's maps emptied",
    "keep": "every robot's maps keeping the old world's elites at their old fitness",
}


def _deploy_maps_words(forms: object) -> str:
    """What the maps held at deployment (``battery.deploy_maps``, from experiment.json), for the design text."""
    if not isinstance(forms, list | tuple) or not forms:
        return ""
    if len(forms) > 1:
        return f", the maps at deployment differing between runs ({', '.join(map(str, forms))})"
    return ", " + DEPLOY_MAPS_WORDS.get(str(forms[0]), f"maps: {forms[0]}")


def summary_html(metrics: pd.DataFrame, stats: pd.DataFrame, deploy: pd.DataFrame, settings: Mapping[str, object],
                 changes: Sequence[str] | None = None) -> str:
    """The report's section: hypothesis, design, verdict rule, the generated result, the change x treatment table."""
    from edqd.viz.pages import page

    s = settings
    order = changes_in(metrics, changes)
    hyp = ("The paper (Discussion) keeps specialists that are &ldquo;sub-optimal in the current environment&rdquo; "
           "because &ldquo;they may be optimal in a different environment&rdquo;. Under a change that moves the best "
           "behaviour along an axis of the map (poison: the token ratio; relocate: the distance), a swarm evolved "
           "by EDQD should then recover better than one evolved by mEDEA-fps, and its library should hold the "
           "genome that wins, in the cells the change favours.")
    design = (f"After each run ({s['generations']} generations, {s['seeds']} seeds per treatment) one change at a "
              "time, after its final generation's collection and inserts: " + "; ".join(
                  f"<b>{html.escape(k)}</b>" for k in order) + f". Online adaptation: K = {s['battery_generations']} "
              "generations of evolution from the run's final state. Library reuse: every genome of the final "
              "swarm-map (EDQD) or every expressed genome (mEDEA-fps) for one lifetime in the changed world, in "
              "batches filled in an order drawn from a named stream, then again in 3 more lifetimes (new arenas, "
              "new orders) that measure the winner without the winner's curse; ties at the best are broken from "
              "a named stream. "
              "Library deployed: after the first selection in the changed world every robot runs the library's best "
              f"genome{_deploy_maps_words(s.get('deploy_maps'))}, then evolution goes on for K generations. "
              "Reference per change: the best "
              f"{s['reference_window']}-generation mean fitness of any run of any treatment (online or deployed); "
              f"recovered: the mean fitness reaches {s['recovery_fraction']} of it. Primary metric of every change, "
              "fixed before the paper-size runs: the mean fitness of the best 10 % of the swarm over the K "
              "lifetimes, relative to the same in the final lifetime before the change. Verdict per change: over "
              "its primary comparisons of an EDQD variant with mEDEA-fps, significant after Holm over the "
              "primary comparisons of every change, <i>supported</i> if some favours EDQD and none mEDEA-fps, "
              "<i>contradicted</i> for the reverse, <i>mixed</i> if both, <i>not supported</i> if none. The other "
              "metrics are described with A12 and its interval, not counted.")
    primary = _primary_of(metrics, settings, order)
    v = verdicts(primary, order)
    cols = ["top10_relative_auc", "relative_auc", "best_relative_auc", "auc", "recovered", "winner_vs_best",
            "library_coverage_after", "library_qd_retained", "deploy_gain_relative", "deploy_gain_did"]
    med = (metrics.groupby(["change", "treatment"], sort=False)[cols]
           .agg({c: ("mean" if c == "recovered" else "median") for c in cols}).reset_index())
    collapsed = metrics.groupby(["change", "treatment"], sort=False)["collapsed_lifetimes"].agg(
        lambda x: int((x > 0).sum()))
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "change", "verdict", "treatment", "top 10 % after / before (primary)", "mean after / before",
        "best robot after / before", "area / reference", "runs recovered", "library winner / best robot",
        "library coverage after", "library QD-score kept", "gain of deploying / before",
        "gain beyond scarcity's", "runs with a collapsed lifetime"))
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in (
            r["change"], v.get(r["change"], ""), r["treatment"], _fmt(r["top10_relative_auc"]),
            _fmt(r["relative_auc"]), _fmt(r["best_relative_auc"]), _fmt(r["auc"]), f"{100 * r['recovered']:.0f}%",
            _fmt(r["winner_vs_best"]), _fmt(r["library_coverage_after"], 0), _fmt(r["library_qd_retained"]),
            _fmt(r["deploy_gain_relative"]), _fmt(r["deploy_gain_did"]),
            collapsed[(r["change"], r["treatment"])])) + "</tr>"
        for r in med.to_dict("records"))
    table = (f"<table><caption>Change x treatment, medians over runs (runs recovered: share of runs). Per-run "
             f"values: battery/metrics.csv; tests of every metric with A12 and its 95% interval: "
             f"battery/stats.csv.</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    table = primary_table_html(primary, "The verdicts' family: per change, each EDQD variant against mEDEA-fps on "
                               "the primary metric (top 10 % after / before), Holm over every row of the battery; "
                               "A12 = P(variant > mEDEA-fps).") + table
    text = html.escape(summary_paragraph(metrics, stats, deploy, settings, order))
    return page("The battery: changes along each axis of the map",
                f"<h4>Hypothesis</h4><p>{hyp}</p><h4>Design</h4><p>{design}</p><h4>Result</h4><p>{text}</p>{table}")


def stats_html(stats: pd.DataFrame, alpha: float, changes: Sequence[str] | None = None) -> str:
    """Every change's pairwise tables, one per metric, in the layout of the paper's tables."""
    from edqd.analysis._tables import pairwise_table_html
    from edqd.viz.pages import page

    parts = []
    for change in [c for c in (changes or dict.fromkeys(stats.get("change", []))) if c in set(stats["change"])]:
        parts.append(f"<h3>{html.escape(change)}</h3>")
        for metric, (label, what, higher) in METRICS.items():
            sub = stats.loc[(stats["change"] == change) & (stats["metric"] == metric)]
            if len(sub):
                caption = f"{change}: {label} ({what}; {'higher' if higher else 'lower'} is better)."
                parts.append(pairwise_table_html(sub, caption, alpha))
    return page("The battery: pairwise tests", "".join(parts) or "<p>No comparisons.</p>")


# ----------------------------------------------------------------------------------------------- figures
def fig_change(curves: pd.DataFrame, references: pd.DataFrame, change: str, treatments: Sequence[str]):
    """One change: mean fitness around it (median and quartiles over runs), online and deployed, the reference."""
    from edqd.analysis._figures import curves_around_change, legend_right, light_grid, panels

    sub = curves.loc[curves["change"] == change]
    arms = [a for a in ARMS if a in set(sub["arm"])] or ["online"]
    ref = references.loc[references["change"] == change, "reference"]
    fig, axes = panels(len(arms), 3.6, 2.7)
    for ax, arm in zip(axes, arms, strict=True):
        curves_around_change(ax, sub.loc[(sub["arm"] == arm) | (sub["since_change"] < 0)], treatments)
        if len(ref) and np.isfinite(ref.iloc[0]):
            ax.axhline(float(ref.iloc[0]), color="0.2", linewidth=0.8, linestyle=":")
        ax.set_title(f"{change}, {'library deployed' if arm == 'deployed' else 'online adaptation'}", loc="left")
        ax.set_xlabel("generations since the change (dashed)")
        light_grid(ax)
    axes[0].set_ylabel("mean fitness (dotted: the reference)")  # not tokens: poison weighs them
    legend_right(axes)
    return fig


def write_figures(curves: pd.DataFrame, references: pd.DataFrame, treatments: Sequence[str],
                  paths: Sequence[Path | str], dpi: int = 200) -> None:
    """One figure per change, named by the path's stem (the change), in the path's format, written atomically."""
    from edqd.analysis._figures import STYLE, check_figure_paths
    from edqd.viz.figure import save_figures

    known = set(curves["change"])
    check_figure_paths(paths, known, f"a change of curves.csv ({sorted(known)})")
    save_figures(paths, lambda stem: fig_change(curves, references, stem, list(treatments)), dpi, STYLE)


__all__ = ["METRICS", "PRIMARY", "CONTROL", "RUN_COLUMNS", "CURVE_COLUMNS", "ARMS", "LEVELS", "best_window_mean",
           "reference", "curve_metrics", "library_coverage_qd", "winner_credit", "difference_in_differences",
           "primary_family", "collect", "battery_stats", "deploy_tests", "baseline_comparisons", "verdict",
           "verdicts", "cell_table",
           "summary_paragraph", "summary_html", "stats_html", "write_figures"]
