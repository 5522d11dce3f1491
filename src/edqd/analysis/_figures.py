"""The paper's figures from the workflow's metrics (PNG and PDF), one colour per treatment throughout.

Each figure matches one of the paper's (Results section; the paper's LaTeX labels in brackets):

    n_occ_violin                 Fig. 3 [fig:swarmdiversity]: n_occ per treatment, one point per run
    expressed_map_occupancy      Fig. 4 [fig:swarmdActiveArchive]: cells of the expressed behaviours, drawn run
    n_occ_generations            Fig. 5 [fig:swarmdiversityOneRun]: n_occ over generations (runs and drawn run)
    expressed_map_fitness        Fig. 6 [fig:swarmdActiveArchiveColour]: the same maps coloured by fitness
    precision_localmap_violin    Fig. 7 [fig:precisionLM]: median LocalMap precision (a), mEDEA-fps (b)
    swarm_map_fitness            Fig. 8 [fig:swarmMap]: the swarm-maps of the drawn run of each EDQD variant
    precision_swarm_map_violin   Fig. 9 [fig:precisionSM]: swarm-map precision (a), mEDEA-fps (b)

The workflow's ``figures`` rule calls :func:`write_figures` through ``edqd figures``; a file's name says
which figure it holds and its suffix the format. Map axes are the paper's two traits in their own units,
with the authors' bin edges (bin 14 is half as wide with the 14.5 scale, authors-code §10, quirk Q19).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.figure import Figure

from edqd.analysis._metrics import EMPTY
from edqd.analysis._names import is_edqd
from edqd.maps import BIN_SCALE_AUTHORS
from edqd.viz.figure import save_figure

log = logging.getLogger("edqd.analysis")
logging.getLogger("fontTools").setLevel(logging.WARNING)  # its PDF font subsetting logs every glyph at INFO

MIN_VIOLIN = 4
"""Fewest runs (with at least two distinct values) for which a violin (a density) is drawn."""

TREATMENT_COLOURS: dict[str, str] = {
    "EDQD-R": "#E69F00",  # orange
    "EDQD-M1": "#56B4E9",  # sky blue
    "EDQD-M2": "#009E73",  # bluish green
    "EDQD-M3": "#0072B2",  # blue
    "mEDEA-fps": "#D55E00",  # vermillion: the baseline
}
"""One colour per treatment in every figure (Okabe-Ito palette, readable with colour-vision deficiency)."""

OTHER_COLOUR = "#777777"
FITNESS_CMAP = "viridis"

LABELS = {
    "n_occ": r"$n_{occ}$ (unique behaviours of the active swarm)",
    "ratio": r"token ratio $n_0/(n_0+n_1)$",
    "distance": "max. distance from start (normalised)",
    "fitness": "fitness (tokens collected)",
    "generation": "generation",
    "localmap_precision": "median precision of the LocalMaps",
    "expressed_precision": "precision of the expressed map",
    "swarm_map_precision": "swarm-map precision",
}
"""Axis labels: the paper's names for its measures and traits."""

STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "legend.fontsize": 7,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.linewidth": 0.6,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "lines.linewidth": 1.2,
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.03,
    "pdf.fonttype": 42,
    "svg.fonttype": "none",
}


def colour(treatment: str) -> str:
    """The colour of ``treatment`` (grey for a name outside :data:`TREATMENT_COLOURS`)."""
    return TREATMENT_COLOURS.get(treatment, OTHER_COLOUR)


@dataclass(frozen=True)
class FigureData:
    """What the figures read: the workflow's metrics, history and maps, and the analysis settings.

    Attributes:
        metrics: one row per run (``edqd metrics``: results/metrics/runs.csv).
        history: the long history of every run (results/metrics/n_occ_history.csv).
        maps: arrays ``treatment``, ``seed``, ``expressed``, ``swarm_map`` (results/metrics/maps.npz).
        treatments: treatments to show, in order.
        drawn_seed: the seed of the single run drawn in the map figures and Fig. 5 (b).
        smoothing_span: fraction of the generations in the centred rolling mean of Fig. 5.
        n_bins, bin_scale: the maps' geometry, the runs' own (``edqd.record.map_geometry`` of the runs drawn):
            bins per feature and the features' scale (evo.bin_scale, 14.5 or 15), for the bin edges.
    """

    metrics: pd.DataFrame
    history: pd.DataFrame
    maps: dict[str, np.ndarray]
    treatments: tuple[str, ...]
    drawn_seed: int
    smoothing_span: float = 0.05
    n_bins: int = 15
    bin_scale: float = BIN_SCALE_AUTHORS

    @property
    def edqd(self) -> list[str]:
        return [t for t in self.treatments if is_edqd(t)]

    @property
    def baseline(self) -> list[str]:
        return [t for t in self.treatments if not is_edqd(t)]

    def values(self, treatment: str, column: str) -> np.ndarray:
        v = self.metrics.loc[self.metrics["treatment"] == treatment, column].to_numpy(dtype=np.float64)
        return v[~np.isnan(v)]

    def drawn_map(self, treatment: str, key: str) -> np.ndarray | None:
        hit = np.flatnonzero((self.maps["treatment"] == treatment) & (self.maps["seed"] == self.drawn_seed))
        return self.maps[key][hit[0]] if hit.size else None


# --------------------------------------------------------------------------------------------------------
# building blocks
# --------------------------------------------------------------------------------------------------------


def bin_edges(n_bins: int, bin_scale: float) -> np.ndarray:
    """Edges of the feature bins in the features' units [0, 1]: bin k is [k / scale, (k + 1) / scale).

    The last bin ends at 1 (with the authors' scale 14.5 it is half as wide as the others, Q19).
    """
    inner = np.arange(n_bins, dtype=np.float64) / bin_scale
    return np.append(np.minimum(inner, 1.0), 1.0)


def _violins(ax, data: FigureData, treatments: Sequence[str], column: str, rng: np.random.Generator) -> None:
    """One violin per treatment (where it has two distinct values), its quartiles, median and runs."""
    for k, t in enumerate(treatments):
        v = data.values(t, column)
        c = colour(t)
        if v.size == 0:
            ax.text(k, 0.5, "no runs", transform=ax.get_xaxis_transform(), ha="center", va="center", color="0.5")
            continue
        if v.size >= MIN_VIOLIN and np.unique(v).size >= 2:
            parts = ax.violinplot(v, positions=[k], widths=0.8, showextrema=False)
            for body in parts["bodies"]:
                body.set_facecolor(c)
                body.set_edgecolor(c)
                body.set_alpha(0.3)
                body.set_linewidth(0.8)
        q1, med, q3 = np.percentile(v, [25, 50, 75])
        ax.vlines(k, q1, q3, color=c, linewidth=4, alpha=0.9, zorder=3)
        ax.scatter([k], [med], s=16, color="white", edgecolor="black", linewidth=0.6, zorder=4)
        jitter = rng.uniform(-0.16, 0.16, v.size)
        ax.scatter(k + 0.28 + jitter * 0.5, v, s=5, color=c, edgecolor="none", alpha=0.8, zorder=2)
    ax.set_xticks(range(len(treatments)), treatments)
    ax.set_xlim(-0.6, len(treatments) - 0.4)
    ax.grid(axis="y", color="0.9", linewidth=0.5)
    ax.set_axisbelow(True)


def _map_axes(ax, n_bins: int, bin_scale: float) -> np.ndarray:
    edges = bin_edges(n_bins, bin_scale)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ticks = [0, 0.25, 0.5, 0.75, 1]
    ax.set_xticks(ticks, ["0", ".25", ".5", ".75", "1"])
    ax.set_yticks(ticks, ["0", ".25", ".5", ".75", "1"])
    for s in ("top", "right"):
        ax.spines[s].set_visible(True)
    return edges


def _draw_map(ax, m: np.ndarray | None, n_bins: int, bin_scale: float, *, cmap, norm) -> object:
    """A (n_bins, n_bins) map, cell (i, j) at (token ratio bin i, distance bin j); empty cells white."""
    if m is None:
        _map_axes(ax, n_bins, bin_scale)
        ax.text(0.5, 0.5, "no run", ha="center", va="center", color="0.5")
        return None
    if m.shape != (n_bins, n_bins):
        raise ValueError(f"maps: a map of shape {m.shape}, the runs' maps have {n_bins} x {n_bins} bins")
    edges = _map_axes(ax, n_bins, bin_scale)
    data = np.ma.masked_equal(np.asarray(m, dtype=np.float64).T, EMPTY)  # rows: distance (y), columns: ratio (x)
    mesh = ax.pcolormesh(edges, edges, data, cmap=cmap, norm=norm, edgecolors="0.88", linewidth=0.25)
    return mesh


FITNESS_CLIP_PERCENTILE = 95.0
"""The colour scale of the fitness maps ends at this percentile of the filled cells' fitness (all maps of a
figure together): one outstanding cell (a swarm-map keeps the best of 200 LocalMaps) would otherwise leave
every other cell in the darkest colour. Cells above it take the top colour; the colour bar says where it
was clipped and what the maximum is."""


def fitness_scale(maps: Sequence[np.ndarray | None], percentile: float = FITNESS_CLIP_PERCENTILE
                  ) -> tuple[float, float]:
    """(top of the colour scale, largest fitness) of the filled cells of ``maps``; (1, 1) when none is filled."""
    values = np.concatenate([np.asarray(m, dtype=np.float64)[np.asarray(m) != EMPTY].ravel()
                             for m in maps if m is not None] or [np.zeros(0)])
    if values.size == 0 or values.max() <= 0:
        return 1.0, float(values.max()) if values.size else 1.0
    top = float(np.percentile(values, percentile))
    return (top if top > 0 else float(values.max())), float(values.max())


def _smooth(y: np.ndarray, window: int) -> np.ndarray:
    """Centred rolling mean over ``window`` generations (shorter at the ends)."""
    if window <= 1:
        return y
    return pd.Series(y).rolling(window, center=True, min_periods=1).mean().to_numpy()


# --------------------------------------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------------------------------------


def fig_n_occ_violin(data: FigureData) -> Figure:
    """Fig. 3 [fig:swarmdiversity]: n_occ at the final generation, one violin per treatment."""
    fig, ax = plt.subplots(figsize=(4.6, 2.8))
    _violins(ax, data, data.treatments, "n_occ", np.random.default_rng(0))
    ax.set_ylabel(LABELS["n_occ"])
    ax.set_xlabel("treatment" + _final_generation(data))
    return fig


def _final_generation(data: FigureData) -> str:
    """'; n_occ at generation G-1, the last of 0-G-1': history.csv's and Fig. 5's number (docs/metrics.md)."""
    gens = sorted({int(g) for g in data.metrics.get("generations", pd.Series(dtype=int)).dropna()})
    return f"; n_occ at generation {gens[0] - 1}, the last of 0\u2013{gens[0] - 1}" if len(gens) == 1 else ""


def _map_row(data: FigureData, treatments: Sequence[str], key: str, *, fitness: bool, title: Callable) -> Figure:
    n = max(len(treatments), 1)
    fig, axes = plt.subplots(1, n, figsize=(1.75 * n + (0.5 if fitness else 0), 2.25), squeeze=False,
                             layout="constrained")
    maps = [data.drawn_map(t, key) for t in treatments]
    top, largest = fitness_scale(maps) if fitness else (1.0, 1.0)
    norm = Normalize(0.0, top)
    mesh = None
    for k, (ax, t, m) in enumerate(zip(axes[0], treatments, maps, strict=False)):
        cmap = plt.get_cmap(FITNESS_CMAP) if fitness else ListedColormap([colour(t)])
        shown = m if (fitness or m is None) else np.where(m != EMPTY, 1.0, EMPTY)
        mesh = _draw_map(ax, shown, data.n_bins, data.bin_scale, cmap=cmap, norm=norm) or mesh
        ax.set_title(title(t, m), color=colour(t) if not fitness else "black")
        ax.set_xlabel(LABELS["ratio"])
        if k == 0:
            ax.set_ylabel(LABELS["distance"])
        else:
            ax.tick_params(labelleft=False)
    if not treatments:
        axes[0, 0].text(0.5, 0.5, "no treatment to show", ha="center", va="center", color="0.5")
    if fitness and mesh is not None:
        clipped = largest > top
        cb = fig.colorbar(mesh, ax=axes[0].tolist(), shrink=0.85, pad=0.02, extend="max" if clipped else "neither")
        cb.set_label(LABELS["fitness"] + (f"\nscale clipped at {top:.3g} ({FITNESS_CLIP_PERCENTILE:g}th pct.),"
                                          f" max {largest:.3g}" if clipped else ""))
        cb.outline.set_linewidth(0.5)
    return fig


def _n_filled(m: np.ndarray | None) -> str:
    return "no run" if m is None else str(int((m != EMPTY).sum()))


def fig_expressed_map_occupancy(data: FigureData) -> Figure:
    """Fig. 4 [fig:swarmdActiveArchive]: cells occupied by the active robots' behaviours, drawn run."""
    return _map_row(data, data.treatments, "expressed", fitness=False,
                    title=lambda t, m: f"{t}\n" + r"$n_{occ}$ = " + _n_filled(m))


def fig_expressed_map_fitness(data: FigureData) -> Figure:
    """Fig. 6 [fig:swarmdActiveArchiveColour]: the same maps, each cell coloured by its best fitness."""
    return _map_row(data, data.treatments, "expressed", fitness=True,
                    title=lambda t, m: f"{t}\n" + r"$n_{occ}$ = " + _n_filled(m))


def fig_swarm_map_fitness(data: FigureData) -> Figure:
    """Fig. 8 [fig:swarmMap]: the swarm-map (cell-wise best of all LocalMaps) of each EDQD variant, drawn run."""
    return _map_row(data, data.edqd, "swarm_map", fitness=True,
                    title=lambda t, m: f"{t}\n{_n_filled(m)} of {m.size if m is not None else 225} cells")


def fig_n_occ_generations(data: FigureData) -> Figure:
    """Fig. 5 [fig:swarmdiversityOneRun]: n_occ over the generations.

    (a) median and quartiles over runs, (b) the drawn run; both smoothed with a centred rolling mean.
    """
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(7.0, 2.7), sharey=True, layout="constrained")
    h = data.history
    n_gen = int(h["generation"].max()) + 1 if len(h) else 1
    window = max(1, round(data.smoothing_span * n_gen))
    n_runs = []
    for t in data.treatments:
        sub = h.loc[h["treatment"] == t]
        if sub.empty:
            continue
        c = colour(t)
        wide = sub.pivot_table(index="generation", columns="seed", values="n_occ")
        n_runs.append(wide.shape[1])
        g = wide.index.to_numpy()
        q1, med, q3 = (np.nanpercentile(wide.to_numpy(dtype=np.float64), q, axis=1) for q in (25, 50, 75))
        ax_a.fill_between(g, _smooth(q1, window), _smooth(q3, window), color=c, alpha=0.2, linewidth=0)
        ax_a.plot(g, _smooth(med, window), color=c, label=t)
        one = sub.loc[sub["seed"] == data.drawn_seed].sort_values("generation")
        if not one.empty:
            y = one["n_occ"].to_numpy(dtype=np.float64)
            ax_b.plot(one["generation"], y, color=c, alpha=0.25, linewidth=0.6)
            ax_b.plot(one["generation"], _smooth(y, window), color=c, label=t)
    runs = f"{min(n_runs)}" if n_runs and min(n_runs) == max(n_runs) else "/".join(map(str, sorted(set(n_runs))))
    ax_a.set_title(f"(a) median and quartiles over {runs} runs", loc="left")
    ax_b.set_title(f"(b) one run (seed {data.drawn_seed}); thin: not smoothed", loc="left")
    smooth = f"smoothed: centred mean over {window} generations" if window > 1 else "not smoothed"
    ax_a.text(0.99, 0.02, smooth, transform=ax_a.transAxes, ha="right", va="bottom", color="0.4", fontsize=6)
    for ax in (ax_a, ax_b):
        ax.set_xlabel(LABELS["generation"])
        ax.grid(color="0.92", linewidth=0.5)
        ax.set_axisbelow(True)
        ax.set_xlim(0, max(n_gen - 1, 1))
    ax_a.set_ylabel(LABELS["n_occ"])
    handles, labels = ax_a.get_legend_handles_labels()
    if handles:
        ax_b.legend(handles, labels, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    return fig


def _precision_figure(data: FigureData, column_a: str, column_b: str) -> Figure:
    """Violins of an EDQD precision (a) beside the precision of mEDEA-fps' expressed map (b)."""
    left, right = data.edqd, data.baseline
    widths = [max(len(left), 1) + 0.4, max(len(right), 1) + 0.4] if right else [1]
    fig, axes = plt.subplots(1, len(widths), figsize=(1.0 * sum(widths) + 1.2, 2.8), sharey=True,
                             gridspec_kw={"width_ratios": widths}, squeeze=False, layout="constrained")
    rng = np.random.default_rng(0)
    ax_a = axes[0, 0]
    _violins(ax_a, data, left, column_a, rng)
    ax_a.set_title("(a) EDQD variants", loc="left")
    ax_a.set_ylabel(LABELS[column_a])
    if right:
        ax_b = axes[0, 1]
        _violins(ax_b, data, right, column_b, rng)
        ax_b.set_title(f"(b) {', '.join(right)}", loc="left")
        ax_b.set_ylabel(LABELS[column_b])
        ax_b.tick_params(labelleft=True)
    lo = min([float(np.min(v)) for v in (data.values(t, c) for t, c in
             [*((t, column_a) for t in left), *((t, column_b) for t in right)]) if v.size] + [1.0])
    ax_a.set_ylim(max(0.0, lo - 0.05 * (1.0 - lo) - 0.02), 1.0 + 0.02)
    return fig


def fig_precision_localmap_violin(data: FigureData) -> Figure:
    """Fig. 7 [fig:precisionLM]: the precision of the swarm's LocalMaps and of mEDEA-fps' behaviours.

    (a) median precision of the swarm's LocalMaps, one value per run; (b) precision of the map of mEDEA-fps'
    expressed behaviours.
    """
    return _precision_figure(data, "localmap_precision", "expressed_precision")


def fig_precision_swarm_map_violin(data: FigureData) -> Figure:
    """Fig. 9 [fig:precisionSM]: (a) swarm-map precision; (b) precision of mEDEA-fps' expressed map."""
    return _precision_figure(data, "swarm_map_precision", "expressed_precision")


FIGURES: dict[str, Callable[[FigureData], Figure]] = {
    "n_occ_violin": fig_n_occ_violin,
    "expressed_map_occupancy": fig_expressed_map_occupancy,
    "n_occ_generations": fig_n_occ_generations,
    "expressed_map_fitness": fig_expressed_map_fitness,
    "precision_localmap_violin": fig_precision_localmap_violin,
    "swarm_map_fitness": fig_swarm_map_fitness,
    "precision_swarm_map_violin": fig_precision_swarm_map_violin,
}
"""Figure file stem -> the function that draws it."""

FORMATS = (".png", ".pdf")


def figure_name(path: Path | str) -> tuple[str, str]:
    """``(stem, suffix)`` of a figure file, checked against :data:`FIGURES` and :data:`FORMATS`.

    Raises:
        ValueError: unknown figure or format.
    """
    p = Path(path)
    if p.stem not in FIGURES:
        raise ValueError(f"--out: {p.name}: unknown figure {p.stem!r}; allowed: {sorted(FIGURES)}")
    if p.suffix.lower() not in FORMATS:
        raise ValueError(f"--out: {p.name}: format {p.suffix!r} not allowed; allowed: {list(FORMATS)}")
    return p.stem, p.suffix.lower()


def write_figures(data: FigureData, paths: Sequence[Path | str], dpi: int = 200) -> None:
    """Draw each figure named in ``paths`` once and save it in every format asked for.

    Each file is written by :func:`edqd.viz.figure.save_figure` (atomically; the same data, the same bytes).
    A PDF saved after its PNG from the one figure has other bytes than saved alone (the PNG's save runs the
    layout at its dpi); the workflow always asks for both, so its files do not change from run to run. Drawing
    afresh per file (``viz.figure.save_figures``, as the experiments' figures do) would change the PDFs' bytes
    of every existing results/ once, so it is left as is.
    """
    wanted: dict[str, list[Path]] = {}
    for p in paths:
        stem, _ = figure_name(p)
        wanted.setdefault(stem, []).append(Path(p))
    for stem, files in wanted.items():
        with plt.rc_context(STYLE):
            fig = FIGURES[stem](data)
            for f in files:
                save_figure(fig, f, dpi)
            plt.close(fig)
        log.info("figure %s: %s", stem, ", ".join(map(str, files)))


# --------------------------------------------------------------------------------------------------------
# figures around a change: the parts of the battery's figures
# --------------------------------------------------------------------------------------------------------


def check_figure_paths(paths: Sequence[Path | str], known: Iterable[str], allowed: str) -> None:
    """Refuse, before anything is drawn, a path whose stem is not in ``known`` or whose format is not in FORMATS.

    ``allowed`` says in the message what the names may be.
    """
    known = set(known)
    for p in map(Path, paths):
        if p.stem not in known or p.suffix.lower() not in FORMATS:
            raise ValueError(f"--out: {p.name}: allowed: {allowed} as {' or '.join(FORMATS)}")


def panels(n: int, width: float, height: float) -> tuple[Figure, np.ndarray]:
    """A row of ``n`` panels sharing the y axis, each ``width`` x ``height`` inches: (figure, axes[0] of 1 x n)."""
    fig, axes = plt.subplots(1, n, figsize=(width * n, height), sharey=True, squeeze=False, layout="constrained")
    return fig, axes[0]


def curves_around_change(ax, curves: pd.DataFrame, treatments: Sequence[str]) -> None:
    """Mean fitness per generation since the change: median and quartiles over seeds per treatment; dashed: the change.

    ``curves`` holds the rows to draw (columns treatment, seed, since_change, mean_fitness; negative
    since_change is before the change).
    """
    for t in treatments:
        one = curves.loc[curves["treatment"] == t]
        if one.empty:
            continue
        wide = one.pivot_table(index="since_change", columns="seed", values="mean_fitness")
        g = wide.index.to_numpy()
        q1, med, q3 = (np.nanpercentile(wide.to_numpy(dtype=np.float64), q, axis=1) for q in (25, 50, 75))
        ax.fill_between(g, q1, q3, color=colour(t), alpha=0.2, linewidth=0)
        ax.plot(g, med, color=colour(t), label=t)
    ax.axvline(-0.5, color="0.3", linewidth=0.8, linestyle="--")


def light_grid(ax) -> None:
    """The light grid behind the curves of a figure around a change."""
    ax.grid(color="0.92", linewidth=0.5)
    ax.set_axisbelow(True)


def legend_right(axes: Sequence) -> None:
    """The first panel's legend, right of the last panel (nothing when no curve was drawn)."""
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        axes[-1].legend(handles, labels, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
