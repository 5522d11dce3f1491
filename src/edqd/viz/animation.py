"""An animation of the arena: robots moving and collecting tokens, coloured by their current behaviour.

The picture is the snapshot's (``edqd.viz.arena``): the same arena axes, token layers and robot
layer, created once and updated in place every frame; only what moves is redrawn (blitting). Each
robot is coloured by the MAP-Elites cell of the behaviour it has expressed so far in this lifetime
(the colour key of ``edqd.viz.colours``). A key beside the arena shows the colours of all cells and marks the cells
the active robots occupy now.

Written as an animated GIF with Pillow (always available) or as an MP4 when matplotlib finds ffmpeg.
Only ``matplotlib.figure.Figure`` with the Agg canvas is used, so no pyplot state is created or changed.

:func:`animate` draws any swarm; :func:`animate_run` draws one lifetime of a run (``edqd animate``): the
run (an ``edqd.run.Run``) is brought to a generation by running it or from a checkpoint the run driver
wrote, and the animated lifetime is the next one, boundary included, so its robots carry the genomes
evolution just selected; each frame colours a robot by the cell of the behaviour it has expressed so
far in that lifetime (``Evolution.behaviours`` on the current tokens, maximum distance and the
lifetime's start), the cell it would be inserted into if the lifetime ended now.
"""

from __future__ import annotations

import contextlib
import logging
import math
from collections.abc import Callable
from io import BytesIO
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from PIL import Image

from edqd._io import atomic_write_bytes
from edqd.config import RunConfig
from edqd.evo import Evolution
from edqd.maps import N_BINS
from edqd.run import Run, load_state
from edqd.sim import SimConfig, Swarm
from edqd.viz.arena import (
    FLOOR,
    INACTIVE,
    INACTIVE_EDGE,
    TOKEN,
    TOKEN_EDGE,
    WALL,
    RobotLayer,
    TokenLayers,
    arena_axes,
    legend_mark,
    line_scale,
)
from edqd.viz.colours import (
    RATIO_LIGHTNESS,
    cell_colours,
    colour_of_cells,
    colour_of_ratio,
    hls_to_rgb,
    ratio_hue,
)

log = logging.getLogger("edqd.animate")

_SUFFIXES = (".gif", ".mp4")
# the figure (inches): the arena square on the left, the key and the counters on the right
_FIG_W, _ARENA, _MARGIN, _TITLE = 8.8, 6.5, 0.1, 0.34  # 880 x 704 px at 100 dpi (670 without title)
_ROBOT_MIN_PX = 4.0  # robots are drawn with at least this radius in picture pixels (their 2.5 px are tiny)
_ROBOT_EDGE_A = "#1a1a1a"  # robot outline in the animation
_TEXT = "#333333"
_MAX_EXACT = 245  # GIF palette entries kept for exact colours (the fixed ones, the key); 10 are fitted


def frame_count(iterations: int, every: int) -> int:
    """Frames :func:`animate` draws: the first state, then one after every ``every`` iterations and the last."""
    return 1 + math.ceil(iterations / every)


# ---------------------------------------------------------------------- writers
class _GifWriter(animation.PillowWriter):
    """Pillow's GIF writer with one fixed palette and no dithering.

    The palette holds the key's colours exactly (so a robot's colour still names its cell) and the
    first frame's other colours (floor, wall, tokens, text, edges). Flat, undithered colours that
    keep their palette index from frame to frame compress far better than dithered ones; 255 colours
    leave an index free, with which Pillow (``optimize``) makes unchanged pixels transparent, so only
    the moving robots and the changed text are coded. Frames are kept as palette images, a quarter of
    the memory of RGBA ones.
    """

    source: Callable[[], memoryview] | None = None  # the frame's RGBA pixels (blitted); None: savefig

    def __init__(self, fps: float, colours: np.ndarray) -> None:
        super().__init__(fps=fps)
        rgb = np.round(np.clip(colours, 0, 1) * 255).astype(int).reshape(-1, 3)
        _, first = np.unique(rgb, axis=0, return_index=True)  # distinct, in the order given
        self._extra = [int(v) for v in rgb[np.sort(first)][:_MAX_EXACT].reshape(-1)]

    def setup(self, fig: Figure, outfile: str, dpi: float | None = None) -> None:
        super().setup(fig, outfile, dpi=dpi)
        self._palette: Image.Image | None = None

    def grab_frame(self, **savefig_kwargs) -> None:
        if self.source is not None:
            rgba = self.source()
        else:
            buf = BytesIO()
            self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
            rgba = buf.getbuffer()
        im = Image.frombuffer("RGBA", self.frame_size, rgba, "raw", "RGBA", 0, 1).convert("RGB")
        if self._palette is None:
            n = 255 - len(self._extra) // 3
            base = im.quantize(colors=n, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
            self._palette = Image.new("P", (1, 1))
            self._palette.putpalette(base.getpalette()[: 3 * n] + self._extra)
        self._frames.append(im.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def finish(self) -> None:
        buf = BytesIO()  # written whole or not at all
        self._frames[0].save(buf, format="GIF", save_all=True, append_images=self._frames[1:],
                             duration=round(1000 / self.fps), loop=0, optimize=True)
        atomic_write_bytes(self.outfile, buf.getvalue())


class _Mp4Writer(animation.FFMpegWriter):
    """matplotlib's ffmpeg pipe, fed the frame's blitted RGBA pixels instead of a full redraw each frame."""

    source: Callable[[], memoryview] | None = None

    def grab_frame(self, **savefig_kwargs) -> None:
        if self.source is None:
            super().grab_frame(**savefig_kwargs)
        else:
            self._proc.stdin.write(self.source())


def check_path(path: str | Path) -> Path:
    """``path`` as a Path if :func:`animate` can write it (.gif; .mp4 when ffmpeg is found), else ValueError.

    Callers that simulate first (:func:`animate_run`) check before spending the time.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ValueError(f"animate: path must end in one of {_SUFFIXES}, got {path.name!r}")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ValueError(f"animate: {path.name}: writing MP4 needs ffmpeg, which matplotlib does not find; "
                         "write a .gif instead")
    return path


def _writer(path: Path, fps: float, colours: np.ndarray) -> _GifWriter | _Mp4Writer:
    """The writer of ``path``'s format; ``colours`` (RGB in [0, 1]) are kept exact in a GIF's palette, first first."""
    if path.suffix.lower() == ".gif":
        return _GifWriter(fps, colours)
    return _Mp4Writer(fps=fps, codec="h264")  # matplotlib adds yuv420p and makes the size even


# ---------------------------------------------------------------------- the animation
def animate(swarm: Swarm, path: str | Path, *, iterations: int = 800, every: int = 4, fps: float = 20,
            cell_of: Callable[[Swarm], np.ndarray] | None = None, title: str | None = None, dpi: int = 100,
            n_bins: int = N_BINS, lifetime: tuple[int, int] | None = None) -> Path:
    """Step ``swarm`` ``iterations`` times and write the animation of it to ``path`` (.gif, or .mp4 with ffmpeg).

    Frames: the state as given, then one after every ``every`` iterations, and the final state
    (:func:`frame_count` frames in all). The swarm is left ``iterations`` iterations on, exactly as
    ``swarm.step(iterations)`` would leave it: drawing only reads it.

    Args:
        swarm: the arena to animate; it is stepped.
        path: output file; .gif (Pillow) or .mp4 (needs ffmpeg). Parent folders are created.
        iterations: iterations to run (>= 0); a lifetime after its boundary is ``lifetime - 1``.
        every: iterations between frames (>= 1); 4 keeps a 200-robot lifetime's GIF at a few MB.
        fps: frames per second of the file.
        cell_of: the current behaviour's cell of every robot, ``cell_of(swarm) -> (N, 2)`` integer
            (ratio bin, distance bin), called once per frame; robots are coloured by cell. None:
            coloured by their token ratio alone.
        title: text above the arena.
        dpi: 100 gives 880 x 704 px frames (880 x 670 without a title).
        n_bins: bins per feature of the cells ``cell_of`` returns (the key's size).
        lifetime: (iterations of the lifetime already run before the first frame, the lifetime's length): the
            counter "lifetime" then shows k / L, 1 / 800 after a boundary to 800 / 800. None: "animated" shows
            the iterations animated so far of ``iterations``.

    Frames say "iteration": the number of the last iteration run, counted from 0 as docs/metrics.md's
    "Generation numbers" (generation g is iterations g L to g L + L - 1); "-" before the first.

    Returns:
        The path written.

    Raises:
        ValueError: on a bad suffix, argument, or ``cell_of`` result; on .mp4 without ffmpeg. On an
            error while animating, no file is written (the swarm may have been stepped part way).
    """
    path = check_path(path)
    for name, v, lo in (("iterations", iterations, 0), ("every", every, 1), ("dpi", dpi, 10)):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ValueError(f"animate: {name}: got {v!r}, allowed: an integer >= {lo}")
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not fps > 0:
        raise ValueError(f"animate: fps: got {fps!r}, allowed: a number > 0")
    if lifetime is not None and not (0 <= lifetime[0] and lifetime[0] + iterations == lifetime[1]):
        raise ValueError(f"animate: lifetime: got {lifetime!r}, allowed: (k, k + iterations) with k >= 0")
    frame = _Frame(swarm, cell_of, title, dpi, n_bins, lifetime)
    writer = _writer(path, fps, frame.key_colours)
    writer.source = frame.rgba
    path.parent.mkdir(parents=True, exist_ok=True)
    writer.setup(frame.fig, str(path), dpi)
    try:
        with mpl.rc_context({"savefig.bbox": None}):  # a user's "tight" would change the frame size
            done = 0
            frame.update(done, iterations)
            writer.grab_frame()
            while done < iterations:
                k = min(every, iterations - done)
                swarm.step(k)
                done += k
                frame.update(done, iterations)
                writer.grab_frame()
    except BaseException:
        if not isinstance(writer, _GifWriter):  # ffmpeg has started writing: stop it, remove the part
            with contextlib.suppress(Exception):
                writer.finish()
            path.unlink(missing_ok=True)
        raise
    writer.finish()
    return path


def _fixed_colours() -> np.ndarray:
    """RGB of the colours every frame draws: floor, wall, tokens (with their rings on the floor), greys, text."""
    floor = np.array(to_rgba(FLOOR)[:3])
    plain = [FLOOR, WALL, "#ffffff", "#000000", _ROBOT_EDGE_A, INACTIVE, INACTIVE_EDGE, *TOKEN, TOKEN_EDGE,
             _TEXT]
    rgb = [to_rgba(x)[:3] for x in plain]
    for t in TOKEN:  # footprint fill and ring over the floor
        tc = np.array(to_rgba(t)[:3])
        rgb += [0.12 * tc + 0.88 * floor, 0.55 * tc + 0.45 * floor, 0.55 * tc + 0.45 * (0.12 * tc + 0.88 * floor)]
    return np.array(rgb, dtype=float)


class _Frame:
    """The figure of one animation and the artists it updates each frame."""

    def __init__(self, swarm: Swarm, cell_of: Callable[[Swarm], np.ndarray] | None, title: str | None, dpi: int,
                 n_bins: int, lifetime: tuple[int, int] | None = None) -> None:
        self.swarm, self.cell_of, self.n_bins, self.lifetime = swarm, cell_of, n_bins, lifetime
        self.cells: np.ndarray | None = None
        c, st = swarm.config, swarm.state
        self.head = _TITLE if title else 0.0  # inches above the arena for the title
        self.height = _ARENA + 2 * _MARGIN + self.head
        self.fig = fig = Figure(figsize=(_FIG_W, self.height), dpi=dpi, facecolor="white")
        FigureCanvasAgg(fig)
        # the arena: its bounding square with a small margin of wall
        cx, cy = c.arena_centre
        half = 1.03 * c.arena_radius
        px, lw = line_scale(2 * half, _ARENA * dpi)  # px: world px per picture px
        ax = arena_axes(fig, self._rect(_MARGIN, self.head + _MARGIN, _ARENA, _ARENA), c,
                        (cx - half, cx + half, cy - half, cy + half), max(lw, 0.45))
        if title:
            fig.text(*self._xy(_MARGIN, 0.08), title, ha="left", va="top", fontsize=11.5)
        n = c.n_robots
        self.tokens = TokenLayers(ax, c, st.opos[n:], st.tgroup, st.tvis, max(lw, 0.45))
        grey = np.tile(np.array(to_rgba(INACTIVE)), (n, 1))  # coloured by update(): cell_of once a frame
        self.robots = RobotLayer(ax, c, st.opos[:n], st.heading, grey, grey, 1.0, px,
                                 radius=max(c.robot_radius, _ROBOT_MIN_PX * px))
        self._panel(fig, c)
        # what changes between frames: drawn over a cached picture of the rest (blitting)
        self.moving = [a for a in (*self.tokens.layers, self.robots.discs, self.robots.ticks, self.occupied,
                                   self.info) if a is not None]
        self.moving.sort(key=lambda a: a.get_zorder())
        for a in self.moving:
            a.set_animated(True)
        self._background = None

    def rgba(self) -> memoryview:
        """The frame's RGBA pixels now: the static picture (drawn once) with the moving artists over it.

        Redrawing only what moves is faster than a full draw (docs/performance.md), whose time goes mostly
        into the key's and the legend's text.
        """
        canvas = self.fig.canvas
        size = tuple(int(v) for v in canvas.get_width_height())
        if self._background is None or self._background[0] != size:  # first frame, or the writer resized it
            canvas.draw()
            self._background = (size, canvas.copy_from_bbox(self.fig.bbox))
        canvas.restore_region(self._background[1])
        for a in self.moving:
            self.fig.draw_artist(a)
        return canvas.buffer_rgba()

    def _rect(self, left: float, top: float, width: float, height: float) -> tuple[float, float, float, float]:
        """Figure fractions of a box given in inches from the figure's top-left corner."""
        return left / _FIG_W, 1 - (top + height) / self.height, width / _FIG_W, height / self.height

    def _xy(self, left: float, top: float) -> tuple[float, float]:
        """Figure fractions of a point given in inches from the figure's top-left corner."""
        return left / _FIG_W, 1 - top / self.height

    def _panel(self, fig: Figure, c: SimConfig) -> None:
        """The key, the legend and the counters on the right of the arena."""
        x = 2 * _MARGIN + _ARENA + 0.12  # left edge of the panel's text, inches
        kx, ks = x + 0.45, _FIG_W - x - 0.65  # the key leaves room for its tick labels
        y = self.head + _MARGIN + 0.15
        fig.text(*self._xy(x, y), "robot colour" if self.cell_of is None else "robot colour: its cell now",
                 ha="left", va="top", fontsize=9.5, weight="bold")
        y += 0.32
        nb, names = self.n_bins, c.group_names
        if self.cell_of is None:
            key = hls_to_rgb(ratio_hue(np.linspace(0, 1, 101)), RATIO_LIGHTNESS)
            kax = fig.add_axes(self._rect(kx, y, ks, 0.3))
            kax.imshow(key[None, :, :], extent=(0, 1, 0, 1), aspect="auto", interpolation="nearest")
            kax.set_yticks([])
            kax.set_xticks([0, 0.5, 1], ["0", "0.5", "1"])
            kax.set_xlabel(f"token ratio {names[0]} / all", fontsize=8)
            self.occupied = None
            y += 0.3 + 0.65
        else:
            key = cell_colours(nb)
            kax = fig.add_axes(self._rect(kx, y, ks, ks))
            kax.imshow(key.transpose(1, 0, 2), origin="lower", extent=(-0.5, nb - 0.5, -0.5, nb - 0.5),
                       interpolation="nearest")
            ends = [0, nb // 2, nb - 1]
            kax.set_xticks(ends, [f"0\n{names[1]}", str(nb // 2), f"{nb - 1}\n{names[0]}"])
            kax.set_yticks(ends)
            kax.set_xlabel("token-ratio bin", fontsize=8, labelpad=1)
            kax.set_ylabel("distance bin", fontsize=8, labelpad=1)
            self.occupied = kax.scatter([], [], s=7, marker="o", facecolors="#111111", edgecolors="white",
                                        linewidths=0.5, zorder=3)
            y += ks + 0.62
            fig.text(*self._xy(x, y), "\u25cf  cell of an active robot now", fontsize=7.5, ha="left", va="top",
                     color=_TEXT)
            y += 0.33
        kax.tick_params(labelsize=7.5, length=2)
        # colours a GIF's palette must hold exactly: the fixed ones first, then the key's
        self.key_colours = np.concatenate([_fixed_colours(), key.reshape(-1, 3)])
        handles = [legend_mark(TOKEN[0], f"{names[0]} token"), legend_mark(TOKEN[1], f"{names[1]} token"),
                   legend_mark(INACTIVE, "inactive robot", edge=INACTIVE_EDGE)]
        fig.legend(handles=handles, loc="upper left", bbox_to_anchor=self._xy(x - 0.05, y), fontsize=8,
                   frameon=False, handlelength=1.2, borderaxespad=0.0, labelspacing=0.5)
        # the counters: labels drawn once, the numbers (right-aligned beside them) every frame
        g0, g1 = (f"{name} tokens" for name in names)
        labels = ["iteration", "animated" if self.lifetime is None else "lifetime", "active",
                  "collected this lifetime:", g0, g1]
        if self.occupied is not None:
            labels.append("cells now")
        text = {"ha": "left", "va": "top", "fontsize": 8.5, "linespacing": 1.55, "family": "DejaVu Sans Mono"}
        fig.text(*self._xy(x, y + 0.95), "\n".join(labels), **text)
        self.info = fig.text(*self._xy(_FIG_W - 0.12, y + 0.95), "", **{**text, "ha": "right", "ma": "right"})

    def _colours(self) -> tuple[np.ndarray, np.ndarray]:
        """Face and edge RGBA of every robot now; keeps the cells of ``cell_of`` for the key's marks."""
        sw = self.swarm
        n = sw.config.n_robots
        act = sw.state.active.astype(bool)
        self.cells = None
        if self.cell_of is None:
            rgb = colour_of_ratio(sw.state.tokens)
        else:
            cells = np.asarray(self.cell_of(sw))
            if cells.shape != (n, 2):
                raise ValueError(f"cell_of must return shape (n_robots, 2) = ({n}, 2), got {cells.shape}")
            rgb = colour_of_cells(cells, self.n_bins)
            self.cells = cells
        faces = np.concatenate([rgb, np.ones((n, 1))], axis=1)
        faces[~act] = to_rgba(INACTIVE)
        edges = np.tile(np.array(to_rgba(_ROBOT_EDGE_A)), (n, 1))
        edges[~act] = to_rgba(INACTIVE_EDGE)
        return faces, edges

    def update(self, done: int, iterations: int) -> None:
        """Bring every artist to the swarm's state now, ``done`` of ``iterations`` iterations in."""
        sw = self.swarm
        c, st = sw.config, sw.state
        n = c.n_robots
        self.tokens.update(st.opos[n:], st.tgroup, st.tvis)
        faces, edges = self._colours()
        self.robots.update(st.opos[:n], st.heading, faces, edges)
        act = st.active.astype(bool)
        got = st.tokens.sum(axis=0)
        # the last iteration run, numbered from 0 as the title's range; k of the lifetime's L, boundary included
        done_of = f"{done} / {iterations}" if self.lifetime is None else \
            f"{self.lifetime[0] + done} / {self.lifetime[1]}"
        lines = [f"{sw.iteration - 1}" if sw.iteration else "-", done_of, f"{int(act.sum())} / {n}", " ",
                 f"{int(got[0])}", f"{int(got[1])}"]
        if self.cells is not None:
            occ = np.unique(self.cells[act], axis=0) if act.any() else np.zeros((0, 2), int)
            self.occupied.set_offsets(occ.astype(float))
            lines.append(f"{len(occ)} / {self.n_bins ** 2}")
        self.info.set_text("\n".join(lines))


# ---------------------------------------------------------------------- one lifetime of a run
def behaviour_cells(evolution: Evolution) -> Callable[[Swarm], np.ndarray]:
    """``cell_of`` for ``animate``: every robot's cell of its behaviour so far in this lifetime.

    The same descriptor the boundary inserts (``Evolution.behaviours``): tokens, maximum distance and
    the distance normaliser from the current (end) position or the lifetime's start, as configured.
    """

    def cell_of(swarm: Swarm) -> np.ndarray:
        st = swarm.state
        return evolution.behaviours(st.tokens, st.fitness, st.max_dist, st.active, swarm.robot_pos, st.start).cell

    return cell_of


def animate_run(config: RunConfig, treatment: str, seed: int, path: Path | str, *, generations: int | None = None,
                state: Path | str | None = None, every: int = 4, fps: float = 20, dpi: int = 100,
                title: str | None = None) -> Path:
    """Animate the lifetime of generation ``generations`` (after that many) of a run (treatment, seed) into ``path``.

    Args:
        config: the run's configuration.
        treatment: EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps.
        seed: the run's seed.
        path: .gif, or .mp4 where ffmpeg is found.
        generations: the generation whose lifetime is animated, numbered from 0 as history.csv's (that many
            generations are run first; 0: the first lifetime). Default: the run's last, ``config.generations - 1``
            (the lifetime final_state.npz replays), or the checkpoint's next when ``state`` is given; with a
            state, generations beyond the checkpoint's are run on from it.
        state: a checkpoint.npz or final_state.npz of ``edqd run`` (same config, treatment and seed) to start from.
        every: draw every ``every``-th iteration, as :func:`animate`.
        fps: frames per second, as :func:`animate`.
        dpi: resolution, as :func:`animate`.
        title: text above the arena; default: treatment, seed, generation and iterations.

    Returns:
        The path written.

    Raises:
        ValueError: bad treatment, seed, generations, path or animation settings, or a checkpoint of
            another run (all before any simulation). RunFileError: an unreadable checkpoint.
    """
    path = check_path(path)
    for name, v, lo in (("every", every, 1), ("dpi", dpi, 10)):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ValueError(f"animate: {name}: got {v!r}, allowed: an integer >= {lo}")
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not fps > 0:
        raise ValueError(f"animate: fps: got {fps!r}, allowed: a number > 0")
    if generations is not None and (isinstance(generations, bool) or not isinstance(generations, int)
                                    or generations < 0):
        raise ValueError(f"generations: got {generations!r}, allowed: an integer >= 0")
    r = Run(config, treatment, seed)  # checks treatment and seed
    if state is not None:
        load_state(r, state)
        log.info("loaded %s at generation %d", state, r.generation)
    last = max(config.generations - 1, 0)  # the run's last generation, the one its final_state.npz replays
    target = generations if generations is not None else (r.generation if state is not None else last)
    if target < r.generation:
        raise ValueError(f"generations: got {target}, but the checkpoint {state} is already at generation "
                         f"{r.generation}")
    if target > r.generation:
        log.info("running %s seed %d from generation %d to %d", r.treatment.name, r.seed, r.generation, target)
    while r.generation < target:
        r.step_generation()
    g, lifetime = r.generation, config.lifetime
    first = g * lifetime
    if title is None:
        title = (f"{r.treatment.name}, seed {r.seed}: the lifetime of generation {g} of 0\u2013{config.generations - 1}"
                 f" (iterations {first}\u2013{first + lifetime - 1})")
    left = r.boundary()  # the animated lifetime's boundary; the iterations left in it
    log.info("animating generation %d (iterations %d-%d): %d iterations after its boundary, a frame every %d -> %s",
             g, first, first + lifetime - 1, left, every, path)
    return animate(r.swarm, path, iterations=left, every=every, fps=fps, cell_of=behaviour_cells(r.evolution),
                   title=title, dpi=dpi, n_bins=config.evo.n_bins, lifetime=(lifetime - left, lifetime))


__all__ = ["animate", "animate_run", "behaviour_cells", "check_path", "frame_count"]
