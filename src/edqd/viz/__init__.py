"""Pictures and pages, outside the simulator and evolution: nothing in ``edqd.sim`` or ``edqd.evo`` draws.

    arena        ``snapshot``: a PNG/PDF/SVG picture of the arena (robots, tokens, sensor rays)
    animation    ``animate`` (any swarm) and ``animate_run`` (one lifetime of a run, ``edqd animate``): GIF or MP4
    colours      the behaviour colour key: one colour per MAP-Elites cell
    figure       ``save_figure``, ``save_figures``: the one writer of figures (atomic; the same picture, the
                 same bytes), and each figure named by its files drawn once for all their formats
    pages        ``page``, ``config_page``, ``gif_svg``: the HTML pages and the SVG of a GIF

The names below are imported on first use, so ``import edqd.viz.pages`` (the analysis' tables) loads
neither matplotlib nor the simulator.
"""

from __future__ import annotations

import importlib

_HOME = {
    "snapshot": "arena",
    "animate": "animation",
    "animate_run": "animation",
    "cell_colours": "colours",
    "colour_of_cells": "colours",
    "colour_of_ratio": "colours",
    "save_figure": "figure",
    "save_figures": "figure",
    "page": "pages",
    "config_page": "pages",
    "gif_svg": "pages",
}

__all__ = sorted(_HOME)


def __getattr__(name: str) -> object:
    if name in _HOME:
        return getattr(importlib.import_module(f"edqd.viz.{_HOME[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
