"""Metrics, statistics, figures and the summary of the battery of changed worlds (edqd.battery, issue 12).

A changed world has its own best fitness: after ``poison`` every swarm earns less than before whatever it
does, so "fitness after / before" mixes the swarm's response with the change's size. Each change therefore
gets a **new-world reference**: the best ``reference_window``-generation mean of the mean fitness reached by
any run of any treatment, online or deployed, under that change (the best-in-any-run idea of the paper's
precision). Per run and change (docs/metrics.md, "The battery"):

- ``relative_fitness_after_change``: first lifetime after the change / the mean of the last
  ``baseline_window`` generations before it (as the robustness experiment);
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

from edqd.analysis._aggregate import _sort_runs
from edqd.analysis._names import is_edqd
from edqd.analysis._robustness_results import baseline_comparisons as _robustness_comparisons
from edqd.analysis._robustness_results import baseline_fitness, recovery_generations, stats_per_change, verdict

log = logging.getLogger("edqd.analysis")

METRICS: dict[str, tuple[str, str, bool]] = {
    "fraction_after_change": ("fitness just after the change", "first lifetime's mean fitness / the new-world "
                              "reference", True),
    "recovery_generations": ("generations to recover", "lifetimes until the mean fitness reaches the recovery "
                             "fraction of the reference (censored at K)", False),
    "auc": ("area under the fitness curve", "mean fitness over the K lifetimes after the change / the reference",
            True),
    "library_best_fraction": ("library's best genome", "best fitness of any library genome in one lifetime of the "
                              "changed world / the reference", True),
    "deployed_auc": ("area under the curve, library deployed", "as auc, every robot starting from the library's "
                     "best genome", True),
    "deploy_gain_auc": ("gain of deploying the library", "deployed auc - online auc of the same run", True),
}
"""Metrics with a pairwise test per change: name -> (label, what it is, higher is better)."""

RUN_COLUMNS = ("treatment", "seed", "change", "kind", "reference", "baseline_fitness", "fitness_after_change",
               "relative_fitness_after_change", "fraction_after_change", "recovery_generations", "recovered", "auc",
               "final_fraction", "library_size", "library_best_fitness", "library_best_fraction",
               "deployed_fraction_after_change", "deployed_recovery_generations", "deployed_recovered",
               "deployed_auc", "deploy_gain_auc", "winner_cell", "winner_ratio_bin", "winner_distance_bin",
               "winner_expected", "library_expected_share", "library_best_expected", "library_best_other",
               "horizon")
CURVE_COLUMNS = ("treatment", "seed", "change", "arm", "since_change", "mean_fitness")
ARMS = ("online", "deployed")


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
    """fraction_after_change, recovery_generations, recovered, auc and final_fraction of one curve."""
    if not 0 < recovery_fraction <= 1:
        raise ValueError(f"recovery_fraction: got {recovery_fraction!r}, allowed: a number in (0, 1]")
    c = np.asarray(curve, np.float64)
    k, hit = recovery_generations(c, recovery_fraction * ref) if ref > 0 else (int(c.size), False)
    w = max(1, min(window, c.size))
    return {"fraction_after_change": _ratio(float(c[0]), ref), "recovery_generations": k, "recovered": hit,
            "auc": _ratio(float(np.nan_to_num(c, nan=0.0).mean()), ref),
            "final_fraction": _ratio(float(np.nan_to_num(c[-w:], nan=0.0).mean()), ref)}


def collect(jobs: Sequence[tuple[str, int, dict, Path, Path]], recovery_fraction: float, reference_window: int,
            baseline_window: int, plot_before: int) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(metrics per run and change, curves around each change, the reference per change) of every job.

    ``jobs`` rows: (treatment, seed, experiment.json's content, the run's directory, the experiment's
    directory). Curves are long (CURVE_COLUMNS); negative ``since_change`` is before the change (the last
    ``plot_before`` generations of the run, arm "online").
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
        curves = {a: t.sort_values("since_change")["mean_fitness"].to_numpy(np.float64) for a, t in arms.items()}
        loaded.append((treatment, seed, meta, run_dir, exp_dir, curves, pd.read_csv(exp_dir / "library.csv")))
    refs = {}
    for change in dict.fromkeys(m["change"] for _, _, m, *_ in loaded):
        refs[change] = reference([c for _, _, m, _, _, cs, _ in loaded if m["change"] == change
                                  for c in cs.values()], reference_window)
    rows, curve_rows = [], []
    n_bins_of: dict[Path, int] = {}
    for treatment, seed, meta, run_dir, _, curves, lib in loaded:
        change = change_named(meta["change"], {k: meta[k] for k in ("poison_value",) if k in meta})
        ref = refs[meta["change"]]
        hist = histories[run_dir]
        base = baseline_fitness(hist, baseline_window)
        on = curve_metrics(curves["online"], ref, recovery_fraction, reference_window)
        dep = (curve_metrics(curves["deployed"], ref, recovery_fraction, reference_window) if "deployed" in curves
               else dict.fromkeys(("fraction_after_change", "recovery_generations", "recovered", "auc"), np.nan))
        if run_dir not in n_bins_of:
            n_bins_of[run_dir] = int(read_run(run_dir / RUN_FILE).n_bins)
        n_bins = n_bins_of[run_dir]
        fit = lib["fitness"].to_numpy(np.float64)
        best = int(np.argmax(fit)) if fit.size else -1
        mask = change.expected_cells(n_bins)
        cell = int(lib["cell"].iloc[best]) if best >= 0 else -1
        ri, di = cells_of_flat(cell, n_bins)
        in_mask = None if mask is None or best < 0 else bool(mask.reshape(-1)[cell])
        inside = (mask.reshape(-1)[lib["cell"].to_numpy(np.int64)] if mask is not None and fit.size
                  else np.zeros(fit.size, bool))
        share = float(inside.mean()) if mask is not None and fit.size else float("nan")
        best_in = float(fit[inside].max()) if inside.any() else float("nan")
        best_out = float(fit[~inside].max()) if mask is not None and (~inside).any() else float("nan")
        first = float(curves["online"][0])
        rows.append({
            "treatment": treatment, "seed": seed, "change": meta["change"], "kind": change.kind, "reference": ref,
            "baseline_fitness": base, "fitness_after_change": first,
            "relative_fitness_after_change": _ratio(first, base), **on,
            "library_size": int(fit.size), "library_best_fitness": float(fit.max()) if fit.size else np.nan,
            "library_best_fraction": _ratio(float(fit.max()), ref) if fit.size else np.nan,
            "deployed_fraction_after_change": dep["fraction_after_change"],
            "deployed_recovery_generations": dep["recovery_generations"], "deployed_recovered": dep["recovered"],
            "deployed_auc": dep["auc"], "deploy_gain_auc": dep["auc"] - on["auc"],
            "winner_cell": cell, "winner_ratio_bin": int(ri) if best >= 0 else -1,
            "winner_distance_bin": int(di) if best >= 0 else -1,
            "winner_expected": in_mask, "library_expected_share": share, "library_best_expected": best_in,
            "library_best_other": best_out, "horizon": int(curves["online"].size)})
        before = hist.tail(plot_before)
        curve_rows.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": meta["change"],
                                        "arm": "online", "since_change": before["generation"].to_numpy() - len(hist),
                                        "mean_fitness": before["mean_fitness"].to_numpy()}))
        for arm, c in curves.items():
            curve_rows.append(pd.DataFrame({"treatment": treatment, "seed": seed, "change": meta["change"],
                                            "arm": arm, "since_change": np.arange(c.size), "mean_fitness": c}))
    metrics = _sort_runs(pd.DataFrame(rows, columns=list(RUN_COLUMNS)), ("change",))
    curves_t = (pd.concat(curve_rows, ignore_index=True) if curve_rows
                else pd.DataFrame(columns=list(CURVE_COLUMNS)))
    refs_t = pd.DataFrame({"change": list(refs), "reference": list(refs.values())})
    return metrics, curves_t, refs_t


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
    """Deployed against online adaptation of the same runs.

    Wilcoxon's signed-rank test of the paired AUCs, per change and treatment, Holm-adjusted over the treatments
    of each change.
    """
    from scipy import stats
    from statsmodels.stats.multitest import multipletests

    rows = []
    for change in changes_in(metrics, changes):
        part = []
        for t in treatments:
            sub = metrics.loc[(metrics["change"] == change) & (metrics["treatment"] == t)]
            d = (sub["deployed_auc"] - sub["auc"]).dropna().to_numpy(np.float64)
            if d.size == 0:
                continue
            p = float(stats.wilcoxon(d).pvalue) if d.size >= 2 and np.any(d != 0) else 1.0
            part.append({"change": change, "treatment": t, "n": int(d.size), "median_online_auc":
                         float(sub["auc"].median()), "median_deployed_auc": float(sub["deployed_auc"].median()),
                         "median_gain": float(np.median(d)), "p": p})
        if part:
            reject, p_holm, _, _ = multipletests([r["p"] for r in part], alpha=alpha, method="holm")
            for r, rej, ph in zip(part, reject, p_holm, strict=True):
                r["p_holm"] = float(ph)
                r["significant_holm"] = bool(rej)
            rows += part
    cols = ["change", "treatment", "n", "median_online_auc", "median_deployed_auc", "median_gain", "p", "p_holm",
            "significant_holm"]
    return pd.DataFrame(rows, columns=cols)


def baseline_comparisons(stats: pd.DataFrame, baseline: str = "mEDEA-fps") -> pd.DataFrame:
    """The rows of ``stats`` that compare an EDQD variant with ``baseline``, with the side each favours after Holm.

    The robustness experiment's rule (edqd.analysis._robustness_results) on the battery's metrics and its
    Holm-adjusted columns.
    """
    return _robustness_comparisons(stats, baseline, metrics=METRICS, significant="significant_holm", p="p_holm")


def verdicts(stats: pd.DataFrame, changes: Sequence[str]) -> dict[str, str]:
    """Each change's verdict by the rule of docs/metrics.md ("The battery"), fixed before any run.

    The robustness experiment's rule (``verdict``), over that change's EDQD vs mEDEA-fps comparisons.
    """
    comp = baseline_comparisons(stats)
    return {c: verdict(comp.loc[comp["change"] == c]) for c in changes}


def _fmt(x: object, digits: int = 2) -> str:
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return "n/a"
    return f"{v:.{digits}f}" if np.isfinite(v) else "n/a"


def cell_table(metrics: pd.DataFrame, changes: Sequence[str] | None = None) -> pd.DataFrame:
    """Per change and EDQD variant: how often the library's winning genome lies in the expected cells."""
    rows = []
    for change in changes_in(metrics, changes):
        sub = metrics.loc[(metrics["change"] == change) & metrics["treatment"].map(is_edqd)
                          & metrics["winner_expected"].notna()]
        for t, g in sub.groupby("treatment", sort=False):
            won = g["winner_expected"].astype(bool)
            rows.append({"change": change, "treatment": t, "runs": len(g), "winner_expected": int(won.sum()),
                         "share_expected": float(won.mean()),
                         "library_expected_share": float(g["library_expected_share"].median()),
                         "median_best_expected": float(g["library_best_expected"].median()),
                         "median_best_other": float(g["library_best_other"].median())})
    return pd.DataFrame(rows, columns=["change", "treatment", "runs", "winner_expected", "share_expected",
                                       "library_expected_share", "median_best_expected", "median_best_other"])


def summary_paragraph(metrics: pd.DataFrame, stats: pd.DataFrame, deploy: pd.DataFrame,
                      settings: Mapping[str, object], changes: Sequence[str] | None = None) -> str:
    """The result in plain text, one sentence group per change, every number computed from the tables."""
    from edqd.changes import change_named

    order = changes_in(metrics, changes)
    comp = baseline_comparisons(stats)
    cells = cell_table(metrics, order)
    parts = []
    for change in order:
        sub = metrics.loc[metrics["change"] == change]
        g = sub.groupby("treatment", sort=False)
        ts = list(g.groups)
        frac, auc, dep = g["fraction_after_change"].median(), g["auc"].median(), g["deployed_auc"].median()
        rec = g["recovered"].agg(lambda s: f"{int(s.sum())}/{len(s)}")
        c = comp.loc[comp["change"] == change]
        n_e, n_b = int((c["favours"] == "EDQD").sum()), int((c["favours"] == "mEDEA-fps").sum())
        text = (f"{change} (reference {_fmt(sub['reference'].iloc[0], 1)}): just after the change the swarms reach "
                + ", ".join(f"{_fmt(100 * frac[t], 0)}% ({t})" for t in ts)
                + " of the reference (medians); the area under the curve is "
                + ", ".join(f"{_fmt(auc[t])} ({t})" for t in ts)
                + f", they reach {_fmt(100 * float(settings['recovery_fraction']), 0)}% of it in "
                + ", ".join(f"{rec[t]} runs ({t})" for t in ts))
        if dep.notna().any():
            d = deploy.loc[deploy["change"] == change].set_index("treatment")
            text += ("; with the library deployed the area is " + ", ".join(
                f"{_fmt(dep[t])} ({t}{', Holm p = ' + _fmt(d.loc[t, 'p_holm'], 3) if t in d.index else ''})"
                for t in ts))
        cl = cells.loc[cells["change"] == change]
        expect = change_named(change, {}).expectation()
        if len(cl):
            text += (f". The library's best genome lies in the expected cells ({expect}) in "
                     + ", ".join(f"{r['winner_expected']}/{r['runs']} runs of {r['treatment']} (library share "
                                 f"{_fmt(100 * r['library_expected_share'], 0)}%; best fitness there "
                                 f"{_fmt(r['median_best_expected'], 1)}, elsewhere {_fmt(r['median_best_other'], 1)}, "
                                 "medians)" for r in cl.to_dict("records")))
        text += (f". Of {len(c)} comparisons of an EDQD variant with mEDEA-fps, {n_e} favour EDQD and {n_b} "
                 f"mEDEA-fps after Holm: {verdict(c)}.")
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
              "time, at the robustness experiment's point: " + "; ".join(
                  f"<b>{html.escape(k)}</b>" for k in order) + f". Online adaptation: K = {s['battery_generations']} "
              "generations of evolution from the run's final state. Library reuse: every genome of the final "
              "swarm-map (EDQD) or every expressed genome (mEDEA-fps) for one lifetime in the changed world. "
              "Library deployed: after the first selection in the changed world every robot runs the library's best "
              f"genome{_deploy_maps_words(s.get('deploy_maps'))}, then evolution goes on for K generations. "
              "Reference per change: the best "
              f"{s['reference_window']}-generation mean fitness of any run of any treatment (online or deployed); "
              f"recovered: the mean fitness reaches {s['recovery_fraction']} of it. Verdict per change, fixed before "
              "the runs: over that change's EDQD vs mEDEA-fps comparisons of the metrics below, significant after "
              "Holm, <i>supported</i> if some favours EDQD and none mEDEA-fps, <i>contradicted</i> for the reverse, "
              "<i>mixed</i> if both, <i>not supported</i> if none.")
    v = verdicts(stats, order)
    cols = ["relative_fitness_after_change", "fraction_after_change", "auc", "recovered", "library_best_fraction",
            "deployed_auc", "deploy_gain_auc"]
    med = (metrics.groupby(["change", "treatment"], sort=False)[cols]
           .agg({c: ("mean" if c == "recovered" else "median") for c in cols}).reset_index())
    head = "".join(f"<th>{html.escape(h)}</th>" for h in (
        "change", "verdict", "treatment", "after / before", "after / reference", "area (online)", "runs recovered",
        "library best / reference", "area (deployed)", "gain of deploying"))
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in (
            r["change"], v.get(r["change"], ""), r["treatment"], _fmt(r["relative_fitness_after_change"]),
            _fmt(r["fraction_after_change"]), _fmt(r["auc"]), f"{100 * r['recovered']:.0f}%",
            _fmt(r["library_best_fraction"]), _fmt(r["deployed_auc"]), _fmt(r["deploy_gain_auc"]))) + "</tr>"
        for r in med.to_dict("records"))
    table = (f"<table><caption>Change x treatment, medians over runs (runs recovered: share of runs). Per-run "
             f"values: battery/metrics.csv; tests: battery/stats.csv.</caption><thead><tr>{head}</tr></thead>"
             f"<tbody>{body}</tbody></table>")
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


__all__ = ["METRICS", "RUN_COLUMNS", "CURVE_COLUMNS", "ARMS", "best_window_mean", "reference", "curve_metrics",
           "collect", "battery_stats", "deploy_tests", "baseline_comparisons", "verdict", "verdicts", "cell_table",
           "summary_paragraph", "summary_html", "stats_html", "write_figures"]
