"""The tokens (authors-code §3.5, §7): where a collected token reappears, and which robot collects which token."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd._rng import draw_below
from edqd.sim._grid import gather, grid_insert, grid_remove


class Tokens(NamedTuple):
    """The tokens' colour groups and whether each is in the arena or waits to respawn."""

    tgroup: np.ndarray  # (T,) int64
    tvis: np.ndarray  # (T,) bool
    tpending: np.ndarray  # (T,) bool


TOKEN_MAX_TRIALS = 100_000  # the authors retry until success (authors-code §3.5); we stop and retry next step


@njit(cache=True, error_model="numpy", _nrt=False)
def place_token(t, rng, opos, tvis, grid, prm, cand):
    """Draw token ``t`` a new place with the authors' distribution and rejection rules (authors-code §3.5).

    Accepted only if its footprint lies in the arena, clear of every robot body and every other
    token's footprint (so footprints never overlap and no robot starts on a new footprint), and, when
    ``sim.token_min_radius`` > 0 (the battery's ``relocate``), beyond that ring: a draw inside it is redrawn.
    Returns False if no place was found in TOKEN_MAX_TRIALS draws (the token stays hidden).
    """
    n_robots = prm.n_robots
    o = n_robots + t
    cx = prm.cx
    cy = prm.cy
    tf = prm.footprint_r
    lim_w = (prm.arena_r - tf) * (prm.arena_r - tf)
    lim_r = (tf + prm.robot_r) * (tf + prm.robot_r)
    lim_t = 4.0 * tf * tf
    for _ in range(TOKEN_MAX_TRIALS):
        if prm.token_uniform:
            rad = (prm.arena_r - tf) * math.sqrt(rng.random())
            th = 2.0 * math.pi * rng.random()
            x = cx + rad * math.cos(th)
            y = cy + rad * math.sin(th)
        else:
            z1 = rng.standard_normal() / 3.0
            z2 = rng.standard_normal() / 3.0
            th = draw_below(rng, 1000) / 1000.0 * 2.0 * math.pi  # only 1000 angles, as the authors'
            x = prm.tinit_x + abs(z1) * prm.tinit_w * math.cos(th)
            y = prm.tinit_y + abs(z2) * prm.tinit_h * math.sin(th)
        ax = x - cx
        ay = y - cy
        if ax * ax + ay * ay > lim_w or ax * ax + ay * ay < prm.ring2:  # the ring: 0 (anywhere) by default
            continue
        n = gather(x, y, lim_t, o, grid, prm, cand)
        ok = True
        for c in range(n):
            q = cand[c]
            dx = x - opos[q, 0]
            dy = y - opos[q, 1]
            d2 = dx * dx + dy * dy
            if d2 < (lim_r if q < n_robots else lim_t):
                ok = False
                break
        if ok:
            opos[o, 0] = x
            opos[o, 1] = y
            tvis[t] = True
            grid_insert(o, opos, grid, prm)
            return True
    return False


@njit(cache=True, error_model="numpy", _nrt=False)
def token_step(rng, opos, tk, grid, prm, cand):
    """Relocate the tokens collected in the previous iteration, in id order (authors-code §2 step 1)."""
    tvis, tpending = tk.tvis, tk.tpending
    for t in range(tvis.shape[0]):
        if tpending[t]:
            if place_token(t, rng, opos, tvis, grid, prm, cand):
                tpending[t] = False


@njit(cache=True, error_model="numpy", _nrt=False)
def agent_step(order, ground, tokens, tk, grid, prm):
    """Token collection from each robot's last ground reading (authors-code §7), in the shuffled order.

    ``tokens`` are the robots' counts per group. A collected token is hidden at once and relocates at the
    next token step. With shared credit (Q29) a second robot on the same footprint in the same step counts
    the token too.
    """
    tgroup, tvis, tpending = tk
    n_robots = prm.n_robots
    shared = prm.shared_credit
    for k in range(order.shape[0]):
        i = order[k]
        g = ground[i]
        if g < 0:
            continue
        if tvis[g]:
            tokens[i, tgroup[g]] += 1
            tvis[g] = False
            tpending[g] = True
            grid_remove(n_robots + g, grid)
        elif shared and tpending[g]:
            tokens[i, tgroup[g]] += 1
