"""Metrics, statistics, figures and the summary of the robustness experiment (edqd.robustness).

Per run and change (a token colour vanishes), from the run's history.csv and run.npz and the
experiment's adaptation.csv and library.csv (definitions in docs/metrics.md, "Robustness"):

- ``baseline_fitness``: the swarm's mean fitness before the change, averaged over the last
  ``baseline_window`` generations (one lifetime's mean is noisy);
- ``fitness_after_change``: the mean fitness of the first lifetime in the changed world, and
  ``relative_fitness_after_change`` = that / baseline;
- ``recovery_generations``: lifetimes after the change until the mean fitness first reaches
  ``recovery_fraction`` x baseline (0: at once); censored at K (``recovered`` False) when never reached;
- ``fitness_auc``: the area under the mean-fitness curve of the K lifetimes after the change (each
  lifetime one unit wide) divided by K x baseline: 1 means no loss at all, 0.5 half the fitness lost;
- ``library_best_fitness``, ``library_median_fitness``, ``library_size`` and ``library_above_median``
  (genomes whose fitness in the changed world exceeds the pre-change median fitness of the swarm).

Censored recovery times all sit at K, ties at the top of the ranks; the paper's chain then takes the
rank test (Shapiro-Wilk rejects normality for a sample with a point mass), and a rank test with one
common censoring point is the generalised Wilcoxon (Gehan) test, the usual test for censored data.
"""

from __future__ import annotations

import html
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from edqd.analysis._aggregate import _sort_runs
from edqd.analysis._compare import a12_interval, bootstrap_stream
from edqd.analysis._names import is_edqd
from edqd.analysis._stats import compare_pair, pairwise_table

log = logging.getLogger("edqd.analysis")

N_RESAMPLES = 9999
"""Bootstrap resamples of every A12 interval."""

CHANGES = ("green", "red")
"""Name of each change: the colour that vanishes (token group 0 is displayed green, group 1 red)."""

METRICS: dict[str, tuple[str, str, bool]] = {
    "top10_relative_auc": ("top 10 % over the K lifetimes, relative (primary)", "mean over the K lifetimes of the "
                           "best 10 % of the swarm's fitness / the same in the final lifetime before the change",
                           True),
    "relative_fitness_after_change": ("fitness just after the change, relative", "mean fitness of the first "
                                      "lifetime after it / the run's own level before", True),
    "recovery_generations": ("generations to recover", "lifetimes until the mean fitness reaches the recovery "
                             "fraction of its pre-change level (censored at K)", False),
    "fitness_auc": ("area under the fitness curve", "mean fitness over the K lifetimes after the change, relative "
                    "to before (1: no loss)", True),
    "best_relative_auc": ("best robot over the K lifetimes, relative", "mean over the K lifetimes of the best "
                          "robot's fitness / the same over the last baseline_window generations before", True),
    "library_best_relative": ("library's best genome, relative", "best fitness of any library genome in one "
                              "lifetime of the changed world / the best robot's in the final lifetime before",
                              True),
}
"""Metrics with a pairwise table: name -> (label, what it is, higher is better). Each is relative to the run's own
level before the change: an absolute level compares where the swarms started (mEDEA-fps twice as high), not how
they cope (issue 34). The first is the primary metric, the only one a verdict reads (``PRIMARY``)."""

PRIMARY = "top10_relative_auc"
"""The pre-registered primary metric of each change (docs/metrics.md, "Robustness"): the paper's claim is that
"a subset of the swarm can continue to function", so the top 10 % of the swarm, relative to its own level."""

RUN_COLUMNS = ("treatment", "seed", "change", "baseline_fitness", "pre_change_median_fitness",
               "fitness_after_change", "relative_fitness_after_change", "recovery_generations", "recovered",
               "fitness_auc", "baseline_best", "best_relative_auc", "baseline_top10", "top10_relative_auc",
               "collapsed_lifetimes", "library_size", "library_best_fitness", "library_best_relative",
               "library_median_fitness", "library_above_median", "horizon")


# ----------------------------------------------------------------------------------------------- metrics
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


def fitness_auc(curve: Sequence[float] | np.ndarray, baseline: float) -> float:
    """Area under ``curve`` (each lifetime one unit wide) over the area of the baseline: mean(curve) / baseline.

    NaN values (lifetimes with no active robot) count as 0. NaN for a baseline that is not > 0.
    """
    c = np.nan_to_num(_curve(curve), nan=0.0)
    return float(c.sum() / (c.size * baseline)) if baseline > 0 else float("nan")


def baseline_fitness(history: pd.DataFrame, window: int, column: str = "mean_fitness") -> float:
    """Mean of one history column (the swarm's mean fitness) over the last ``window`` generations of a run."""
    if window < 1:
        raise ValueError(f"baseline_window: got {window!r}, allowed: an integer >= 1")
    return float(np.nanmean(history[column].to_numpy(dtype=np.float64)[-window:]))


def relative_level(curve: Sequence[float] | np.ndarray, before: float) -> float:
    """mean(curve) / before, a lifetime with no active robot counting 0 (kept, not dropped); NaN if before <= 0."""
    c = np.nan_to_num(_curve(curve), nan=0.0)
    return float(c.mean() / before) if before is not None and np.isfinite(before) and before > 0 else float("nan")


def _column(adaptation: pd.DataFrame, name: str) -> np.ndarray:
    """One level's curve in since_change order; NaN where an older file lacks the column."""
    t = adaptation.sort_values("since_change")
    return t[name].to_numpy(np.float64) if name in t else np.full(len(t), np.nan)


def run_metrics(history: pd.DataFrame, adaptation: pd.DataFrame, library: pd.DataFrame,
                pre_change_median: float, recovery_fraction: float, window: int,
                before: Mapping[str, float] | None = None) -> dict[str, object]:
    """The metrics of one run and change (module docstring); keys are RUN_COLUMNS but the first three.

    ``before``: the swarm's levels in the replayed final lifetime (experiment.json's ``before_change``). A
    lifetime with no active robot has no mean fitness (NaN in adaptation.csv): it counts 0 in every metric, so
    that a collapsed run is kept, and ``collapsed_lifetimes`` counts such lifetimes.
    """
    if not 0 < recovery_fraction <= 1:
        raise ValueError(f"recovery_fraction: got {recovery_fraction!r}, allowed: a number in (0, 1]")
    before = dict(before or {})
    base = baseline_fitness(history, window)
    raw = _column(adaptation, "mean_fitness")
    curve = np.nan_to_num(raw, nan=0.0)
    k, reached = recovery_generations(raw, recovery_fraction * base)
    lib = library["fitness"].to_numpy(dtype=np.float64)
    base_best = baseline_fitness(history, window, "max_fitness") if "max_fitness" in history else float("nan")
    base_top = float(before.get("top10_fitness", np.nan))
    lib_best = float(lib.max()) if lib.size else float("nan")
    before_best = float(before.get("best_fitness", np.nan))
    return {
        "baseline_fitness": base,
        "pre_change_median_fitness": float(pre_change_median),
        "fitness_after_change": float(curve[0]),
        "relative_fitness_after_change": float(curve[0] / base) if base > 0 else float("nan"),
        "recovery_generations": k,
        "recovered": reached,
        "fitness_auc": fitness_auc(raw, base),
        "baseline_best": base_best,
        "best_relative_auc": relative_level(_column(adaptation, "best_fitness"), base_best),
        "baseline_top10": base_top,
        "top10_relative_auc": relative_level(_column(adaptation, "top10_fitness"), base_top),
        "collapsed_lifetimes": int(np.isnan(raw).sum()),
        "library_size": int(lib.size),
        "library_best_fitness": lib_best,
        "library_best_relative": lib_best / before_best if before_best > 0 else float("nan"),
        "library_median_fitness": float(np.median(lib)) if lib.size else float("nan"),
        "library_above_median": int(np.sum(lib > pre_change_median)),
        "horizon": int(curve.size),
    }


def _experiment(exp_dir: Path) -> dict:
    """experiment.json of one experiment's directory ({} where there is none: hand-made tests, older outputs)."""
    import json

    p = Path(exp_dir) / "experiment.json"
    return json.loads(p.read_text()) if p.exists() else {}


def collect(jobs: Sequence[tuple[str, int, str, Path, Path]], recovery_fraction: float, window: int,
            plot_before: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(metrics per run and change, fitness curves around the change) of every job.

    ``jobs`` rows: (treatment, seed, change, the run's directory, the experiment's directory). The
    curves table is long: treatment, seed, change, since_change (negative: before the change; the
    last ``plot_before`` generations of the run), mean_fitness.
    """
    from edqd.analysis._aggregate import load_history
    from edqd.record import RUN_FILE, read_run

    rows, curves = [], []
    histories: dict[Path, pd.DataFrame] = {}
    for treatment, seed, change, run_dir, exp_dir in jobs:
        run_dir, exp_dir = Path(run_dir), Path(exp_dir)
        if run_dir not in histories:
            histories[run_dir] = load_history(run_dir / "history.csv")
        hist = histories[run_dir]
        ada = pd.read_csv(exp_dir / "adaptation.csv")
        lib = pd.read_csv(exp_dir / "library.csv")
        d = read_run(run_dir / RUN_FILE)
        fit = d.behaviour_fitness[d.active]
        pre_median = float(np.median(fit)) if fit.size else float("nan")
        before = _experiment(exp_dir).get("before_change")
        rows.append({"treatment": treatment, "seed": seed, "change": change,
                     **run_metrics(hist, ada, lib, pre_median, recovery_fraction, window, before)})
        before = hist.tail(plot_before)
        n = len(hist)
        curves.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": change,
                                    "since_change": before["generation"].to_numpy() - n,
                                    "mean_fitness": before["mean_fitness"].to_numpy()}))
        curves.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": change,
                                    "since_change": ada["since_change"].to_numpy(),
                                    "mean_fitness": ada["mean_fitness"].to_numpy()}))
    metrics = _sort_runs(pd.DataFrame(rows, columns=list(RUN_COLUMNS)), ("change",))
    curve = pd.concat(curves, ignore_index=True) if curves else pd.DataFrame(
        columns=["treatment", "seed", "change", "since_change", "mean_fitness"])
    return metrics, curve


# ----------------------------------------------------------------------------------------------- statistics
def robustness_stats(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float) -> pd.DataFrame:
    """The paper's pairwise test chain per metric of METRICS and per change: one long table.

    Columns: change, metric, then those of :func:`edqd.analysis.pairwise_table`. Runs without a value
    are left out (logged); a metric with fewer than two treatments with values has no rows.
    """
    changes = [c for c in CHANGES if c in set(metrics["change"])]
    return stats_per_change(metrics, changes, list(METRICS), treatments, alpha, "robustness")


def stats_per_change(metrics: pd.DataFrame, changes: Sequence[str], metric_names: Sequence[str],
                     treatments: Sequence[str], alpha: float, label: str) -> pd.DataFrame:
    """The pairwise test chain for each of ``changes`` and ``metric_names``, one long table (also the battery's).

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


PRIMARY_COLUMNS = ("change", "metric", "variant", "baseline", "n_variant", "n_baseline", "median_variant",
                   "median_baseline", "test", "p", "p_holm", "significant_holm", "a12", "a12_low", "a12_high",
                   "favours")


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


def baseline_comparisons(stats: pd.DataFrame, baseline: str = "mEDEA-fps", *,
                         metrics: Mapping[str, tuple[str, str, bool]] = METRICS, significant: str = "significant",
                         p: str = "p") -> pd.DataFrame:
    """The rows of ``stats`` that compare an EDQD variant with ``baseline``, with the side each favours.

    ``metrics`` says for each metric whether higher is better; ``significant`` and ``p`` name the columns
    of ``stats`` to read (the battery reads the Holm-adjusted ones) and ``p`` the output's p column.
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


def _fmt(x: float, digits: int = 2) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def robustness_primary(metrics: pd.DataFrame, treatments: Sequence[str], alpha: float) -> pd.DataFrame:
    """The verdict's family: per change, each EDQD variant against mEDEA-fps on ``PRIMARY``, Holm over all rows.

    The battery's rule (edqd.analysis._battery.primary_family), the same for both experiments (issue 34).
    """
    changes = [c for c in CHANGES if c in set(metrics["change"])]
    return primary_tests(metrics, changes, dict.fromkeys(changes, PRIMARY), treatments, alpha, "robustness")


def _which_primary(primary: pd.DataFrame, side: str) -> str:
    rows = primary.loc[primary["favours"] == side]
    return ", ".join(f"{r['variant']} ({r['change']}, A12 {_fmt(r['a12'])} [{_fmt(r['a12_low'])}, "
                     f"{_fmt(r['a12_high'])}])" for r in rows.to_dict("records"))


def summary_paragraph(metrics: pd.DataFrame, stats: pd.DataFrame, settings: Mapping[str, object]) -> str:
    """The result in one paragraph of plain text, every number computed from ``metrics`` and ``stats``.

    The verdicts read the primary family only (``robustness_primary``, from ``settings``' treatments and alpha);
    ``stats`` (every metric, every pair) is for the tables.
    """
    primary = robustness_primary(metrics, list(settings.get("treatments", dict.fromkeys(metrics["treatment"]))),
                                 float(settings["alpha"]))
    parts = []
    for change in [c for c in CHANGES if c in set(metrics["change"])]:
        sub = metrics.loc[metrics["change"] == change]
        med = sub.groupby("treatment", sort=False)
        rel = med["relative_fitness_after_change"].median()
        top = med["top10_relative_auc"].median()
        rec = med["recovered"].agg(lambda s: f"{int(s.sum())}/{len(s)}")
        collapsed = med["collapsed_lifetimes"].agg(lambda s: int((s > 0).sum()))
        edqd = [t for t in rel.index if is_edqd(t)]
        base = [t for t in rel.index if not is_edqd(t)]
        text = f"When the {change} tokens vanish, the mean fitness of the next lifetime falls to a median of "
        if edqd:
            text += (f"{_fmt(100 * rel[edqd].min(), 0)}-{_fmt(100 * rel[edqd].max(), 0)}% of its level before the "
                     "change for the EDQD variants")
        if base:
            text += f"{' and ' if edqd else ''}{_fmt(100 * rel[base[0]], 0)}% for {base[0]}"
        text += ("; over the next " f"{int(sub['horizon'].max())} generations the top 10 % of the swarm keeps "
                 + ", ".join(f"{_fmt(100 * top[t], 0)}% ({t})" for t in top.index)
                 + " of its level before (medians, the primary metric); the mean recovers to "
                 f"{_fmt(100 * float(settings['recovery_fraction']), 0)}% in "
                 + ", ".join(f"{rec[t]} runs of {t}" for t in rel.index)
                 + "; runs with a lifetime of no active robot (kept, counted as 0): "
                 + ", ".join(f"{collapsed[t]} ({t})" for t in rel.index)
                 + f". Verdict: {verdict(primary.loc[primary['change'] == change])}.")
        parts.append(text)
    n = len(primary)
    n_e, n_b = int((primary["favours"] == "EDQD").sum()), int((primary["favours"] == "mEDEA-fps").sum())
    e_txt, b_txt = _which_primary(primary, "EDQD"), _which_primary(primary, "mEDEA-fps")
    parts.append(f"Of the {n} primary comparisons of an EDQD variant with mEDEA-fps (the top 10 % relative to "
                 f"its own level, the paper's test chain, Holm over all {n} at alpha = {settings['alpha']}), "
                 f"{n_e} favour EDQD{' (' + e_txt + ')' if e_txt else ''} and {n_b} favour "
                 f"mEDEA-fps{' (' + b_txt + ')' if b_txt else ''}.")
    return " ".join(parts)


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


# ----------------------------------------------------------------------------------------------- report
def summary_html(metrics: pd.DataFrame, stats: pd.DataFrame, settings: Mapping[str, object]) -> str:
    """The report's section: hypothesis, design, the generated result paragraph, and a table of medians."""
    from edqd.viz.pages import page

    s = settings
    moved = "moves to the other colour" if s["move_to_other"] else "is gone (the other colour keeps its count)"
    design = (f"After the normal run ({s['generations']} generations), all tokens of one colour vanish and never "
              f"respawn; the vanished count {moved}. Each colour is tried, one change at a time, for every "
              f"treatment and seed ({s['seeds']} seeds). <b>Online adaptation</b>: evolution continues from the "
              f"run's final state for K = {s['robustness_generations']} generations in the changed world. "
              "<b>Library reuse</b>: every genome of the final swarm-map (EDQD) or every expressed genome "
              "(mEDEA-fps) is evaluated for one lifetime in the changed world, a swarm-sized batch at a time, "
              f"with no evolution. Recovery: the mean fitness reaches {s['recovery_fraction']} of its mean over "
              f"the last {s['baseline_window']} generations before the change. Primary metric, fixed before the "
              "runs: the "
              "mean fitness of the best 10 % of the swarm over the K lifetimes, relative to the same in the final "
              "lifetime before the change. Rule for the verdict per change, over its primary comparisons of an "
              "EDQD variant with mEDEA-fps, significant after Holm over the primary comparisons of both changes: "
              "<i>supported</i> if some favours EDQD and none mEDEA-fps; <i>contradicted</i> for the reverse; "
              "<i>mixed</i> if both; <i>not supported</i> if none is significant. The other metrics are "
              "described, not tested for the verdict.")
    hyp = ("The paper (Discussion) expects a functionally diverse swarm to be &ldquo;future proof&rdquo;: "
           "when the environment changes, for example when one token colour suddenly disappears, a swarm evolved "
           "by EDQD should cope better than one evolved by mEDEA-fps, by adapting faster or by holding genomes "
           "that already suit the new world.")
    cols = ["top10_relative_auc", "best_relative_auc", "relative_fitness_after_change", "recovery_generations",
            "recovered", "fitness_auc", "library_best_relative", "library_above_median", "collapsed_lifetimes"]
    med = (metrics.groupby(["change", "treatment"], sort=False)[cols]
           .agg({c: ("mean" if c == "recovered" else "median") for c in cols}).reset_index())
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "vanished", "treatment", "top 10 % after / before (primary)", "best robot after / before",
        "fitness after / before", "generations to recover", "runs recovered", "area under fitness curve",
        "library best / best robot before", "library genomes above pre-change median",
        "runs with a collapsed lifetime"))
    collapsed = metrics.groupby(["change", "treatment"], sort=False)["collapsed_lifetimes"].agg(
        lambda x: int((x > 0).sum()))
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in (
            r["change"], r["treatment"], _fmt(r["top10_relative_auc"]), _fmt(r["best_relative_auc"]),
            _fmt(r["relative_fitness_after_change"]),
            _fmt(r["recovery_generations"], 0), f"{100 * r['recovered']:.0f}%", _fmt(r["fitness_auc"]),
            _fmt(r["library_best_relative"]), _fmt(r["library_above_median"], 0),
            collapsed[(r["change"], r["treatment"])])) + "</tr>"
        for r in med.to_dict("records"))
    table = (f"<table><caption>Medians over runs (runs recovered: share of runs). Per-run values: "
             f"robustness/metrics.csv.</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    text = html.escape(summary_paragraph(metrics, stats, settings))
    primary = primary_table_html(robustness_primary(metrics, list(s.get("treatments", dict.fromkeys(
        metrics["treatment"]))), float(s["alpha"])), "The verdicts' family: each EDQD variant against mEDEA-fps on "
        "the primary metric (top 10 % after / before), Holm over all rows; A12 = P(variant > mEDEA-fps).")
    return page("Robustness: a token colour vanishes",
                     f"<h4>Hypothesis</h4><p>{hyp}</p><h4>Design</h4><p>{design}</p>"
                     f"<h4>Result</h4><p>{text}</p>{primary}{table}")


def metric_html(stats: pd.DataFrame, metric: str, alpha: float) -> str:
    """One metric's pairwise tables, one per change, in the layout of the paper's tables."""
    from edqd.analysis._tables import pairwise_table_html
    from edqd.viz.pages import page

    label, what, higher = METRICS[metric]
    parts = []
    for change in CHANGES:
        sub = stats.loc[(stats["change"] == change) & (stats["metric"] == metric)]
        if sub.empty:
            continue
        caption = (f"Robustness, {change} tokens vanish: {label} ({what}; {'higher' if higher else 'lower'} "
                   "is better).")
        parts.append(f"<h4>{html.escape(change)} tokens vanish</h4>" + pairwise_table_html(sub, caption, alpha))
    return page(f"Robustness: {label}", "".join(parts) or "<p>No comparisons.</p>")


# ----------------------------------------------------------------------------------------------- figures
def _changes(table: pd.DataFrame) -> list[str]:
    """The changes of ``table`` in CHANGES order; the first alone when there is none (an empty panel)."""
    return [c for c in CHANGES if c in set(table["change"])] or list(CHANGES[:1])


def fig_fitness_around_change(curves: pd.DataFrame, treatments: Sequence[str]):
    """Mean fitness over the generations around the change: median and quartiles over runs, per change."""
    from edqd.analysis._figures import LABELS, curves_around_change, legend_right, light_grid, panels

    changes = _changes(curves)
    fig, axes = panels(len(changes), 3.5, 2.7)
    for ax, change in zip(axes, changes, strict=True):
        curves_around_change(ax, curves.loc[curves["change"] == change], treatments)
        ax.set_title(f"{change} tokens vanish (dashed line)", loc="left")
        ax.set_xlabel("generations since the change")
        light_grid(ax)
    axes[0].set_ylabel("mean " + LABELS["fitness"])
    legend_right(axes)
    return fig


def fig_violins(metrics: pd.DataFrame, treatments: Sequence[str], column: str, ylabel: str):
    """Violins of one per-run metric, one panel per change (the paper's violin style)."""
    from edqd.analysis._figures import FigureData, _violins, panels

    changes = _changes(metrics)
    fig, axes = panels(len(changes), 3.5, 2.6)
    rng = np.random.default_rng(0)  # the jitter of the points: the same figure every time
    for ax, change in zip(axes, changes, strict=True):
        sub = metrics.loc[metrics["change"] == change]
        data = FigureData(metrics=sub, history=pd.DataFrame(), maps={}, treatments=tuple(treatments), drawn_seed=0)
        _violins(ax, data, treatments, column, rng)
        ax.set_title(f"{change} tokens vanish", loc="left")
        ax.tick_params(axis="x", labelrotation=30)
    axes[0].set_ylabel(ylabel)
    return fig


def not_recovered(metrics: pd.DataFrame, horizon: int) -> pd.DataFrame:
    """The share of runs not yet recovered after g = 0..horizon generations, per change and treatment.

    A run recovered at ``recovery_generations`` = k counts as recovered from g = k on; a censored run (never
    recovered within K, ``recovered`` False) stays unrecovered to the end. Columns: change, treatment,
    generation, not_recovered, runs.
    """
    rows = []
    g = np.arange(horizon + 1)
    for (change, treatment), sub in metrics.groupby(["change", "treatment"], sort=False):
        rec = sub["recovered"].to_numpy(dtype=bool)
        k = sub["recovery_generations"].to_numpy(dtype=np.float64)
        done = rec[None, :] & (k[None, :] <= g[:, None])
        rows.append(pd.DataFrame({"change": change, "treatment": treatment, "generation": g,
                                  "not_recovered": 1.0 - done.mean(axis=1), "runs": len(sub)}))
    cols = ["change", "treatment", "generation", "not_recovered", "runs"]
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=cols)


def fig_recovery_survival(metrics: pd.DataFrame, treatments: Sequence[str]):
    """Share of runs not yet recovered over the generations since the change (a survival curve), per change.

    Recovery times are censored at K, the adaptation's length: a violin of them says nothing when most
    runs never recover, while this curve shows both how soon runs recover and how many never do.
    """
    from edqd.analysis._figures import colour, legend_right, light_grid, panels

    changes = _changes(metrics)
    horizon = int(metrics["recovery_generations"].max()) if len(metrics) else 1
    curves = not_recovered(metrics, horizon)
    fig, axes = panels(len(changes), 3.5, 2.6)
    for ax, change in zip(axes, changes, strict=True):
        sub = curves.loc[curves["change"] == change]
        for k, t in enumerate(treatments):
            one = sub.loc[sub["treatment"] == t]
            if one.empty:
                continue
            # a small vertical offset per treatment keeps overlapping curves (e.g. all at 1) apart
            ax.step(one["generation"], one["not_recovered"] + 0.012 * (k - (len(treatments) - 1) / 2),
                    where="post", color=colour(t), label=t)
        never = metrics.loc[metrics["change"] == change, "recovered"]
        note = " (no run recovered)" if len(never) and not never.any() else ""
        ax.set_title(f"{change} tokens vanish{note}", loc="left")
        ax.set_xlabel(f"generations since the change (K = {horizon})")
        ax.set_ylim(-0.05, 1.05)
        light_grid(ax)
    axes[0].set_ylabel("runs not yet recovered")
    legend_right(axes)
    return fig


FIGURES = {
    "fitness_around_change": lambda m, c, t: fig_fitness_around_change(c, t),
    "recovery_survival": lambda m, c, t: fig_recovery_survival(m, t),
    "library_best_violin": lambda m, c, t: fig_violins(m, t, "library_best_fitness",
                                                       "library's best fitness (changed world)"),
}
"""Figure stem -> function of (metrics, curves, treatments)."""


def write_figures(metrics: pd.DataFrame, curves: pd.DataFrame, treatments: Sequence[str],
                  paths: Sequence[Path | str], dpi: int = 200) -> None:
    """Each figure named by a path's stem, in the path's format (PNG, PDF), written atomically."""
    from edqd.analysis._figures import STYLE, check_figure_paths
    from edqd.viz.figure import save_figures

    check_figure_paths(paths, FIGURES, str(sorted(FIGURES)))
    save_figures(paths, lambda stem: FIGURES[stem](metrics, curves, list(treatments)), dpi, STYLE)


__all__ = ["CHANGES", "METRICS", "RUN_COLUMNS", "recovery_generations", "fitness_auc", "baseline_fitness",
           "run_metrics", "collect", "robustness_stats", "baseline_comparisons", "verdict", "summary_paragraph",
           "PRIMARY", "PRIMARY_COLUMNS", "primary_tests", "robustness_primary", "add_a12_intervals",
           "relative_level", "primary_table_html",
           "summary_html", "metric_html", "not_recovered", "write_figures"]
