"""An animation of one lifetime of a run: a run's swarm after some generations, coloured by behaviour cell.

The run is an ``edqd.run.Run``, brought to a generation either by running it or by loading a
checkpoint the run driver wrote. The animated lifetime is the next one, boundary included, so its
robots carry the genomes evolution just selected; each frame colours a robot by the MAP-Elites cell
of the behaviour it has expressed so far in that lifetime (``Evolution.behaviours`` on the current
tokens, maximum distance and the lifetime's start), the cell it would be inserted into if the
lifetime ended now.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np

from edqd.config import RunConfig
from edqd.evo import Evolution
from edqd.run import Run, load_state
from edqd.sim import Swarm

log = logging.getLogger("edqd.animate")


def behaviour_cells(evolution: Evolution) -> Callable[[Swarm], np.ndarray]:
    """``cell_of`` for ``animate``: every robot's cell of its behaviour so far in this lifetime.

    The same descriptor the boundary inserts (``Evolution.behaviours``): tokens, maximum distance and
    the distance normaliser from the current (end) position or the lifetime's start, as configured.
    """

    def cell_of(swarm: Swarm) -> np.ndarray:
        st = swarm.state
        return evolution.behaviours(st.tokens, st.fitness, st.max_dist, st.active, swarm.robot_pos, st.start).cell

    return cell_of


def start_lifetime(r: Run) -> int:
    """Begin the run's next lifetime (``Run.start_generation``); return the iterations left in it."""
    return r.start_generation()


def animate_run(config: RunConfig, treatment: str, seed: int, path: Path | str, *, generations: int | None = None,
                state: Path | str | None = None, every: int = 4, fps: float = 20, dpi: int = 100,
                title: str | None = None) -> Path:
    """Animate the lifetime after ``generations`` generations of a run (treatment, seed) into ``path``.

    Args:
        config: the run's configuration.
        treatment: EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps.
        seed: the run's seed.
        path: .gif, or .mp4 where ffmpeg is found.
        generations: generations run before the animated lifetime (0: the first lifetime). Default:
            ``config.generations``, or the checkpoint's generation when ``state`` is given; with a
            state, generations beyond the checkpoint's are run on from it.
        state: a checkpoint.pkl of ``edqd run`` (same config, treatment and seed) to start from.
        every, fps, dpi: as ``edqd.sim._animate.animate``.
        title: text above the arena; default: treatment, seed, generation and iterations.

    Returns:
        The path written.

    Raises:
        ValueError: bad treatment, seed, generations, path or animation settings, or a checkpoint of
            another run (all before any simulation). RunFileError: an unreadable checkpoint.
    """
    from edqd.sim._animate import animate, check_path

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
    target = generations if generations is not None else (r.generation if state is not None else config.generations)
    if target < r.generation:
        raise ValueError(f"generations: got {target}, but the checkpoint {state} is already at generation "
                         f"{r.generation}")
    if target > r.generation:
        log.info("running %s seed %d from generation %d to %d", r.treatment.name, r.seed, r.generation, target)
    while r.generation < target:
        r.step_generation()
    g, T = r.generation, config.lifetime
    first = g * T
    if title is None:
        title = (f"{r.treatment.name}, seed {r.seed}: the lifetime of generation {g} "
                 f"(iterations {first}\u2013{first + T - 1})")
    left = start_lifetime(r)
    log.info("animating generation %d: %d iterations, a frame every %d -> %s", g, left, every, path)
    return animate(r.swarm, path, iterations=left, every=every, fps=fps, cell_of=behaviour_cells(r.evolution),
                   title=title, dpi=dpi, n_bins=config.evo.n_bins)


def gif_svg(path: Path | str) -> str:
    """A self-contained SVG showing the GIF at ``path``, for Snakemake's report.

    The report shows no GIF by itself (only PNG, JPEG and SVG as images), and an HTML page holding the
    GIF reaches it as an iframe whose data: URL is longer than Chromium accepts (2 MB) for a full-size
    lifetime. An image's data: URL has no such limit, and an animated GIF inside an SVG plays when the
    SVG is shown as an image, in the report and in any browser.
    """
    import base64
    import html

    path = Path(path)
    data = path.read_bytes()
    if path.suffix.lower() != ".gif" or data[:6] not in (b"GIF87a", b"GIF89a"):
        raise ValueError(f"--svg: needs a .gif animation, got {path.name}")
    width, height = int.from_bytes(data[6:8], "little"), int.from_bytes(data[8:10], "little")
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
            f'viewBox="0 0 {width} {height}"><title>{html.escape(path.stem)}</title>'
            f'<image width="{width}" height="{height}" href="data:image/gif;base64,'
            f'{base64.b64encode(data).decode()}"/></svg>\n')


__all__ = ["animate_run", "behaviour_cells", "gif_svg", "load_state", "start_lifetime"]
