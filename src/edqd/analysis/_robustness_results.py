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
from edqd.analysis._names import is_edqd
from edqd.analysis._stats import pairwise_table

log = logging.getLogger("edqd.analysis")

CHANGES = ("green", "red")
"""Name of each change: the colour that vanishes (token group 0 is displayed green, group 1 red)."""

METRICS: dict[str, tuple[str, str, bool]] = {
    "fitness_after_change": ("fitness just after the change", "mean fitness of the first lifetime after it", True),
    "recovery_generations": ("generations to recover", "lifetimes until the mean fitness reaches the recovery "
                             "fraction of its pre-change level (censored at K)", False),
    "fitness_auc": ("area under the fitness curve", "mean fitness over the K lifetimes after the change, relative "
                    "to before (1: no loss)", True),
    "library_best_fitness": ("library's best fitness", "best fitness of any genome of the final library, "
                             "evaluated for one lifetime in the changed world", True),
}
"""Metrics with a pairwise table: name -> (label, what it is, higher is better)."""

RUN_COLUMNS = ("treatment", "seed", "change", "baseline_fitness", "pre_change_median_fitness",
               "fitness_after_change", "relative_fitness_after_change", "recovery_generations", "recovered",
               "fitness_auc", "library_size", "library_best_fitness", "library_median_fitness",
               "library_above_median", "horizon")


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


def baseline_fitness(history: pd.DataFrame, window: int) -> float:
    """Mean of the swarm's mean fitness over the last ``window`` generations of a run's history."""
    if window < 1:
        raise ValueError(f"baseline_window: got {window!r}, allowed: an integer >= 1")
    return float(np.nanmean(history["mean_fitness"].to_numpy(dtype=np.float64)[-window:]))


def run_metrics(history: pd.DataFrame, adaptation: pd.DataFrame, library: pd.DataFrame,
                pre_change_median: float, recovery_fraction: float, window: int) -> dict[str, object]:
    """The metrics of one run and change (module docstring); keys are RUN_COLUMNS but the first three."""
    if not 0 < recovery_fraction <= 1:
        raise ValueError(f"recovery_fraction: got {recovery_fraction!r}, allowed: a number in (0, 1]")
    base = baseline_fitness(history, window)
    curve = adaptation.sort_values("since_change")["mean_fitness"].to_numpy(dtype=np.float64)
    k, reached = recovery_generations(curve, recovery_fraction * base)
    lib = library["fitness"].to_numpy(dtype=np.float64)
    return {
        "baseline_fitness": base,
        "pre_change_median_fitness": float(pre_change_median),
        "fitness_after_change": float(curve[0]),
        "relative_fitness_after_change": float(curve[0] / base) if base > 0 else float("nan"),
        "recovery_generations": k,
        "recovered": reached,
        "fitness_auc": fitness_auc(curve, base),
        "library_size": int(lib.size),
        "library_best_fitness": float(lib.max()) if lib.size else float("nan"),
        "library_median_fitness": float(np.median(lib)) if lib.size else float("nan"),
        "library_above_median": int(np.sum(lib > pre_change_median)),
        "horizon": int(curve.size),
    }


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
        rows.append({"treatment": treatment, "seed": seed, "change": change,
                     **run_metrics(hist, ada, lib, pre_median, recovery_fraction, window)})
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
            t = pairwise_table(vals, alpha=alpha, order=present)
            t.insert(0, "metric", metric)
            t.insert(0, "change", change)
            out.append(t)
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame(columns=["change", "metric"])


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


def summary_paragraph(metrics: pd.DataFrame, stats: pd.DataFrame, settings: Mapping[str, object]) -> str:
    """The result in one paragraph of plain text, every number computed from ``metrics`` and ``stats``."""
    comp = baseline_comparisons(stats)
    v = verdict(comp)
    parts = []
    for change in [c for c in CHANGES if c in set(metrics["change"])]:
        sub = metrics.loc[metrics["change"] == change]
        med = sub.groupby("treatment", sort=False)
        rel = med["relative_fitness_after_change"].median()
        rec = med["recovered"].agg(lambda s: f"{int(s.sum())}/{len(s)}")
        lib = med["library_best_fitness"].median()
        edqd = [t for t in rel.index if is_edqd(t)]
        base = [t for t in rel.index if not is_edqd(t)]
        text = f"When the {change} tokens vanish, the mean fitness of the next lifetime falls to a median of "
        if edqd:
            text += (f"{_fmt(100 * rel[edqd].min(), 0)}-{_fmt(100 * rel[edqd].max(), 0)}% of its level before the "
                     "change for the EDQD variants")
        if base:
            text += f"{' and ' if edqd else ''}{_fmt(100 * rel[base[0]], 0)}% for {base[0]}"
        text += (f"; within {int(sub['horizon'].max())} generations it recovers to "
                 f"{_fmt(100 * float(settings['recovery_fraction']), 0)}% in "
                 + ", ".join(f"{rec[t]} runs of {t}" for t in rel.index)
                 + "; the library's best genome reaches a median fitness of "
                 + ", ".join(f"{_fmt(lib[t], 1)} ({t})" for t in rel.index) + ".")
        parts.append(text)
    n = len(comp)
    n_e, n_b = int((comp["favours"] == "EDQD").sum()), int((comp["favours"] == "mEDEA-fps").sum())
    favours_edqd = comp.loc[comp["favours"] == "EDQD"]
    favours_base = comp.loc[comp["favours"] == "mEDEA-fps"]

    def which(df: pd.DataFrame) -> str:
        if df.empty:
            return ""
        counts = df.groupby("metric", sort=False).size()
        return " (" + ", ".join(f"{METRICS[m][0]}: {k}" for m, k in counts.items()) + ")"

    parts.append(f"Of the {n} comparisons of an EDQD variant with mEDEA-fps ({len(METRICS)} metrics, "
                 f"{comp['change'].nunique()} changes, the paper's test chain at alpha = {settings['alpha']}), "
                 f"{n_e} favour EDQD significantly{which(favours_edqd)} and {n_b} favour "
                 f"mEDEA-fps{which(favours_base)}; "
                 f"by the rule stated above, the hypothesis is {v}.")
    return " ".join(parts)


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
              f"the last {s['baseline_window']} generations before the change. Rule for the verdict: "
              "<i>supported</i> if some significant EDQD vs mEDEA-fps comparison favours EDQD and none favours "
              "mEDEA-fps; <i>contradicted</i> for the reverse; <i>mixed</i> if both; <i>not supported</i> if "
              "none is significant.")
    hyp = ("The paper (Discussion) expects a functionally diverse swarm to be &ldquo;future proof&rdquo;: "
           "when the environment changes, for example when one token colour suddenly disappears, a swarm evolved "
           "by EDQD should cope better than one evolved by mEDEA-fps, by adapting faster or by holding genomes "
           "that already suit the new world.")
    cols = ["relative_fitness_after_change", "recovery_generations", "recovered", "fitness_auc",
            "library_best_fitness", "library_above_median"]
    med = (metrics.groupby(["change", "treatment"], sort=False)[cols]
           .agg({c: ("mean" if c == "recovered" else "median") for c in cols}).reset_index())
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "vanished", "treatment", "fitness after / before", "generations to recover", "runs recovered",
        "area under fitness curve", "library best fitness", "library genomes above pre-change median"))
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in (
            r["change"], r["treatment"], _fmt(r["relative_fitness_after_change"]),
            _fmt(r["recovery_generations"], 0), f"{100 * r['recovered']:.0f}%", _fmt(r["fitness_auc"]),
            _fmt(r["library_best_fitness"], 1), _fmt(r["library_above_median"], 0))) + "</tr>"
        for r in med.to_dict("records"))
    table = (f"<table><caption>Medians over runs (runs recovered: share of runs). Per-run values: "
             f"robustness/metrics.csv.</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    text = html.escape(summary_paragraph(metrics, stats, settings))
    return page("Robustness: a token colour vanishes",
                     f"<h4>Hypothesis</h4><p>{hyp}</p><h4>Design</h4><p>{design}</p>"
                     f"<h4>Result</h4><p>{text}</p>{table}")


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
           "summary_html", "metric_html", "not_recovered", "write_figures"]
