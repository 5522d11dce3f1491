"""Where an arena's robots and tokens start (authors-code §3.4-3.5), from the seed's own placement stream."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from edqd.sim._config import ConfigError
from edqd.sim._grid import grid_insert
from edqd.sim._tokens import TOKEN_MAX_TRIALS, place_token

if TYPE_CHECKING:
    from edqd.sim._swarm import Swarm


class PlacementError(ConfigError):
    """The initial robots or tokens could not be placed within the configured number of trials.

    A ValueError (a ConfigError): the config asks for more than fits, and the message names the field.
    """


def place(sw: Swarm, rng: np.random.Generator) -> None:
    """Tokens first (their draw-and-reject routine), then robots at integer positions."""
    c, st = sw.config, sw.state
    n = c.n_robots
    grid = sw.grid()
    for t in range(c.n_tokens):
        if not place_token(t, rng, st.opos, st.tvis, grid, sw.prm, sw.cand):
            raise PlacementError(f"sim.token_counts: got {c.token_counts}, allowed: as many tokens as fit the "
                                 f"arena (token {t} found no free place in {TOKEN_MAX_TRIALS} draws)")
    x0, y0, w, h = c.robot_init_area
    cx, cy = c.arena_centre
    tok = st.opos[n:]
    placed = np.empty((n, 2))
    for i in range(n):
        for _trial in range(c.placement_max_trials):
            px = math.trunc(rng.random() * (w - 10)) + 5 + x0
            py = math.trunc(rng.random() * (h - 10)) + 5 + y0
            prev = placed[:i]
            if np.any((np.abs(prev[:, 0] - px) <= c.robot_init_min_gap)
                      & (np.abs(prev[:, 1] - py) <= c.robot_init_min_gap)):
                continue
            if math.hypot(px - cx, py - cy) > c.arena_radius - c.robot_radius:
                continue
            if len(tok) and np.min(np.hypot(tok[:, 0] - px, tok[:, 1] - py)) < (
                    c.robot_radius + c.token_body_radius):
                continue
            placed[i] = px, py
            break
        else:
            raise PlacementError(f"sim.n_robots: got {n}, allowed: as many robots as find a start in "
                                 f"sim.robot_init_area (robot {i} found none in sim.placement_max_trials = "
                                 f"{c.placement_max_trials} trials)")
    st.opos[:n] = placed
    st.start[:] = placed
    st.heading[:] = rng.uniform(-180.0, 180.0, size=n)
    for i in range(n):
        grid_insert(i, st.opos, grid, sw.prm)
    for i in range(n):
        sw.refresh_sensors(i)
