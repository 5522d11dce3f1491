"""A picture of the arena: robots, tokens and (optionally) the sensor rays, drawn with matplotlib.

Screen coordinates as in the authors' images: x to the right, y pointing down, headings in degrees
turning clockwise on screen. Only ``matplotlib.figure.Figure`` with the Agg canvas is used, so no
pyplot state is created or changed.

The drawing pieces (the arena axes, token and robot layers) are shared with the animation
(``edqd.viz.animation``), which updates the same artists frame by frame instead of redrawing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import to_rgba, to_rgba_array
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from edqd.sim import HIT_NONE, HIT_ROBOT, HIT_TOKEN0, HIT_TOKEN1, HIT_WALL, SimConfig, Swarm
from edqd.viz.figure import save_figure

_FORMATS = (".png", ".pdf", ".svg")
WALL = "#3b3b40"
FLOOR = "#fbfaf5"
_ROBOT = "#1f4e9e"
_ROBOT_EDGE = "#0b1e40"
INACTIVE = "#a8a8a8"
INACTIVE_EDGE = "#606060"
TOKEN = ("#1f9e3a", "#d62728")  # group 0 is displayed green, group 1 red (authors-code §1, Q22)
TOKEN_EDGE = "#202020"
_RAY = {  # what the ray hit (kernels.HIT_*): colour
    HIT_NONE: "#b9b9b9",
    HIT_TOKEN0: TOKEN[0],
    HIT_TOKEN1: TOKEN[1],
    HIT_ROBOT: "#7b2fbf",
    HIT_WALL: "#ff8c00",
}


# ---------------------------------------------------------------------- drawing pieces (snapshot, animation)
def line_scale(view: float, pixels: float = 1000.0) -> tuple[float, float]:
    """(px, lw) for a view ``view`` world px wide drawn ``pixels`` picture px wide.

    ``px`` is about one picture pixel in world units (to size markers that must stay visible) and
    ``lw`` a line width in points, thin for the whole arena and thicker when zoomed in.
    """
    px = view / pixels
    return px, min(1.2, max(0.25, 0.6 / (px * 2.0)))


def arena_axes(fig: Figure, rect: tuple[float, float, float, float], config: SimConfig,
               bounds: tuple[float, float, float, float], lw: float) -> Axes:
    """Square axes at ``rect`` showing world ``bounds`` (x0, x1, y0, y1), y down, wall around the floor."""
    x0, x1, y0, y1 = bounds
    ax = fig.add_axes(rect)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y1, y0)  # y down, as the authors' images
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_facecolor(WALL)
    for s in ax.spines.values():
        s.set_visible(False)
    ax.add_patch(Circle(config.arena_centre, config.arena_radius, facecolor=FLOOR, edgecolor="#202020",
                        linewidth=lw, zorder=0))
    return ax


def draw_discs(ax: Axes, p: np.ndarray, r: float, **kw) -> EllipseCollection | None:
    """Discs of radius ``r`` (world units) at the rows of ``p``; None when there are none."""
    if not len(p):
        return None
    d = np.full(len(p), 2.0 * r)
    coll = EllipseCollection(d, d, np.zeros(len(p)), units="xy", offsets=p, offset_transform=ax.transData, **kw)
    ax.add_collection(coll)
    return coll


def _rgba(colours: np.ndarray, alpha: np.ndarray | float) -> np.ndarray:
    out = np.array(colours, dtype=float, copy=True)
    out[:, 3] *= alpha
    return out


class TokenLayers:
    """The tokens as two layers of discs (footprint: faint fill and ring; body), updatable in place.

    Every token given is a disc for good; one not shown is made transparent, so an animation keeps
    the same artists while tokens are collected, relocated or change group.
    """

    def __init__(self, ax: Axes, config: SimConfig, pos: np.ndarray, groups: np.ndarray, shown: np.ndarray,
                 lw: float) -> None:
        """Draw every token in ``pos`` (groups, shown mask) on ``ax`` at the arena's scale; ``lw``: ring width."""
        c = config
        self._group_rgba = to_rgba_array(list(TOKEN))
        self._edge = np.array(to_rgba(TOKEN_EDGE))
        fill, ring, body, edge = self._colours(groups, shown)
        self.layers = (
            draw_discs(ax, pos, c.token_footprint_radius, facecolors=fill, edgecolors=ring, linewidths=0.7 * lw,
                       zorder=1),
            draw_discs(ax, pos, c.token_body_radius, facecolors=body, edgecolors=edge, linewidths=0.4 * lw,
                       zorder=2),
        )

    def _colours(self, groups: np.ndarray, shown: np.ndarray) -> tuple[np.ndarray, ...]:
        """RGBA of the footprint's fill and ring, the body and its edge; alpha 0 where not shown."""
        g = self._group_rgba[np.asarray(groups, dtype=np.int64)]
        a = np.asarray(shown, dtype=float)
        return _rgba(g, 0.12 * a), _rgba(g, 0.55 * a), _rgba(g, a), _rgba(np.tile(self._edge, (len(a), 1)), a)

    def update(self, pos: np.ndarray, groups: np.ndarray, shown: np.ndarray) -> None:
        """Move the tokens and recolour them (``shown`` False: transparent)."""
        foot, body = self.layers
        if foot is None:
            return
        fill, ring, body_c, edge = self._colours(groups, shown)
        for coll, face, line in ((foot, fill, ring), (body, body_c, edge)):
            coll.set_offsets(pos)
            coll.set_facecolor(face)
            coll.set_edgecolor(line)


def heading_segments(pos: np.ndarray, heading: np.ndarray, length: float) -> np.ndarray:
    """(n, 2, 2) segments from each robot's centre ``length`` along its heading (degrees, y down)."""
    h = np.radians(heading)
    return np.stack([pos, pos + length * np.stack([np.cos(h), np.sin(h)], axis=1)], axis=1)


class RobotLayer:
    """The robots as discs with a heading tick, recolourable and movable in place."""

    def __init__(self, ax: Axes, config: SimConfig, pos: np.ndarray, heading: np.ndarray, faces: np.ndarray,
                 edges: np.ndarray, lw: float, px: float, radius: float | None = None) -> None:
        """``radius``: the drawn radius, if not the robots' own (an animation enlarges them to be seen)."""
        r = config.robot_radius if radius is None else radius
        self.tick = max(1.5 * r, 8.0 * px)
        self.discs = draw_discs(ax, pos, r, facecolors=faces, edgecolors=edges, linewidths=0.5 * lw, zorder=5)
        self.ticks = None
        if len(pos):
            self.ticks = LineCollection(heading_segments(pos, heading, self.tick), colors="#000000",
                                        linewidths=max(0.6, 1.3 * lw), zorder=6, capstyle="round")
            ax.add_collection(self.ticks)

    def update(self, pos: np.ndarray, heading: np.ndarray, faces: np.ndarray, edges: np.ndarray) -> None:
        """Move the robots and recolour them."""
        if self.discs is None:
            return
        self.discs.set_offsets(pos)
        self.discs.set_facecolor(faces)
        self.discs.set_edgecolor(edges)
        self.ticks.set_segments(heading_segments(pos, heading, self.tick))


def legend_mark(color: str, label: str, edge: str = TOKEN_EDGE, marker: str = "o", ms: float = 6.0) -> Line2D:
    """A legend handle of one marker."""
    return Line2D([], [], linestyle="none", marker=marker, markersize=ms, markerfacecolor=color,
                  markeredgecolor=edge, markeredgewidth=0.5, label=label)


# ---------------------------------------------------------------------- the picture
def snapshot(swarm: Swarm, path: str | Path, *, rays: bool = False, title: str | None = None, dpi: int = 150,
             zoom: tuple[float, float, float] | None = None) -> Path:
    """Draw the arena of ``swarm`` as it is now and write it to ``path`` (PNG, PDF or SVG by suffix).

    Robots are discs of ``robot_radius`` with a heading tick (inactive robots grey), tokens discs of
    ``token_body_radius`` in their group's colour with their footprint as a faint ring; hidden tokens
    (collected, not yet relocated) are not drawn. Rays are drawn from their sensor origins to their
    last reading, coloured by what they hit. The readings are those of each robot's last cast, so a
    robot whose sensors were not refreshed (a collision below full speed, Q18) shows its stale
    readings along its new heading, and robots later in the update order may have moved since.

    Args:
        swarm: the arena to draw; it is only read.
        path: output file; the suffix (.png, .pdf, .svg) selects the format. Parent folders are created.
        rays: draw every robot's sensor rays.
        title: text above the arena.
        dpi: resolution of a PNG; the figure is 6.8 in square, about 1000 x 1000 px at 150 dpi.
        zoom: (centre x, centre y, half-width) in px of the world to show instead of the whole arena.

    Returns:
        The path written.

    Raises:
        ValueError: on an unknown suffix or a non-positive zoom half-width.
    """
    path = Path(path)
    if path.suffix.lower() not in _FORMATS:
        raise ValueError(f"snapshot: path must end in one of {_FORMATS}, got {path.name!r}")
    c, st = swarm.config, swarm.state
    n = c.n_robots
    if zoom is None:
        x0, x1, y0, y1 = 0.0, c.world_size, 0.0, c.world_size
    else:
        zx, zy, hw = (float(v) for v in zoom)
        if not hw > 0:
            raise ValueError(f"snapshot: zoom half-width must be > 0, got {hw!r}")
        x0, x1, y0, y1 = zx - hw, zx + hw, zy - hw, zy + hw
    # scale of the markers with the view: ~1 px of a 1000-px picture in data units
    px, lw = line_scale(x1 - x0)

    fig = Figure(figsize=(6.8, 6.8), dpi=dpi)
    FigureCanvasAgg(fig)
    # the arena square above a strip that holds the counters (left) and the legend (right)
    top, bottom = (0.955 if title else 0.995), 0.095
    side = top - bottom
    ax = arena_axes(fig, ((1.0 - side) / 2, bottom, side, side), c, (x0, x1, y0, y1), lw)
    if title:
        fig.suptitle(title, y=0.995, va="top", fontsize=11)

    def visible(p: np.ndarray, pad: float) -> np.ndarray:
        return (p[:, 0] > x0 - pad) & (p[:, 0] < x1 + pad) & (p[:, 1] > y0 - pad) & (p[:, 1] < y1 + pad)

    # tokens: footprint ring, then the body
    tpos = st.opos[n:]
    tshow = st.tvis & visible(tpos, c.token_footprint_radius)
    TokenLayers(ax, c, tpos[tshow], st.tgroup[tshow], np.ones(int(tshow.sum()), bool), lw)

    rpos = st.opos[:n]
    rshow = visible(rpos, c.ray_reach + 1.0)
    h = np.radians(st.heading)
    fwd = np.stack([np.cos(h), np.sin(h)], axis=1)
    right = np.stack([-np.sin(h), np.cos(h)], axis=1)

    if rays:
        idx = np.flatnonzero(rshow)
        fo, ro = np.asarray(c.sensor_origins, dtype=float).T  # (forward, right) offsets of the origins
        org = (rpos[idx, None, :] + fo[None, :, None] * fwd[idx, None, :]
               + ro[None, :, None] * right[idx, None, :])  # (m, S, 2)
        ang = h[idx, None] + np.radians(np.asarray(c.sensor_angles))[None, :]
        d = st.sdist[idx].astype(float)
        end = org + d[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        seg = np.stack([org, end], axis=2).reshape(-1, 2, 2)
        hit = st.stype[idx].reshape(-1)
        cols = np.array([_RAY[int(k)] for k in hit], dtype=object)
        miss = hit == HIT_NONE
        if miss.any():
            ax.add_collection(LineCollection(seg[miss], colors=list(cols[miss]), linewidths=0.6 * lw, alpha=0.7,
                                             zorder=3))
        if (~miss).any():
            ax.add_collection(LineCollection(seg[~miss], colors=list(cols[~miss]), linewidths=1.1 * lw, zorder=4))
            e = end.reshape(-1, 2)[~miss]
            draw_discs(ax, e, 2.2 * px, facecolors=list(cols[~miss]), edgecolors="none", zorder=4)

    # robots: body and heading tick
    act = st.active.astype(bool)
    shown = act[rshow]
    faces = np.where(shown[:, None], to_rgba(_ROBOT), to_rgba(INACTIVE))
    edges = np.where(shown[:, None], to_rgba(_ROBOT_EDGE), to_rgba(INACTIVE_EDGE))
    RobotLayer(ax, c, rpos[rshow], st.heading[rshow], faces, edges, lw, px)

    # legend and counters
    names = c.group_names
    handles = [legend_mark(_ROBOT, "active robot"), legend_mark(INACTIVE, "inactive robot", edge=INACTIVE_EDGE),
               legend_mark(TOKEN[0], f"{names[0]} token (group 0)"),
               legend_mark(TOKEN[1], f"{names[1]} token (group 1)")]
    if rays:
        labels = {HIT_NONE: "ray: nothing", HIT_TOKEN0: f"ray: {names[0]} token",
                  HIT_TOKEN1: f"ray: {names[1]} token", HIT_ROBOT: "ray: robot", HIT_WALL: "ray: wall"}
        handles += [Line2D([], [], color=_RAY[k], linewidth=1.6, label=lab) for k, lab in labels.items()]
    fig.legend(handles=handles, loc="lower right", bbox_to_anchor=(0.995, 0.004), ncol=3 if rays else 2,
               fontsize=7, frameon=False, handlelength=1.6, columnspacing=1.2, borderaxespad=0.2)

    got = st.tokens.sum(axis=0)
    info = (f"iteration {swarm.iteration}    active robots {int(act.sum())} / {n}\n"
            f"tokens collected this lifetime: {int(got[0])} {names[0]}, {int(got[1])} {names[1]}")
    if zoom is not None:
        info += f"\nview: x {x0:.0f}..{x1:.0f}, y {y0:.0f}..{y1:.0f} px"
    fig.text(0.01, 0.012, info, va="bottom", ha="left", fontsize=7.5, linespacing=1.5)

    save_figure(fig, path, dpi)
    return path
