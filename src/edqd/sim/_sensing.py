"""The robots' sensors (authors-code §4): twelve rays that report their first hit, and the ground sensor.

What a ray hit is one of the HIT_* codes, which is also the position of its input flag in the network
(authors-code §5.1). The rays' geometry is one table (``ray_table``) of constants in the robot's frame.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd.sim._config import SimConfig
from edqd.sim._grid import gather
from edqd.sim._params import DEG

# --- what a ray hit (authors-code §4.2, §5.1); the code is also the position of the input flag --------
HIT_NONE = 0
HIT_TOKEN0 = 1
HIT_TOKEN1 = 2
HIT_ROBOT = 3
HIT_WALL = 4


class Objects(NamedTuple):
    """Every object (robots 0..N-1, then tokens): where it is, its body, and what a ray that hits it reports.

    ``otype``/``oid`` have two more entries, for "nothing" (index N+T) and "wall" (N+T+1).
    """

    opos: np.ndarray  # (N+T, 2) float64
    orad: np.ndarray  # (N+T,) body radius
    otype: np.ndarray  # (N+T+2,) int8 HIT_* code
    oid: np.ndarray  # (N+T+2,) int32 robot or token id, -1


class Sensors(NamedTuple):
    """Each robot's ray readings and ground reading."""

    sdist: np.ndarray  # (N, S) int32
    stype: np.ndarray  # (N, S) int8 HIT_*
    sid: np.ndarray  # (N, S) int32
    ground: np.ndarray  # (N,) int32 token under the centre, -1


class Scratch(NamedTuple):
    """Work arrays of one robot's sensing; their contents mean nothing between calls."""

    cand: np.ndarray  # (N+T,) int64 objects near a point (``gather``)
    rbest: np.ndarray  # (S',) nearest hit per ray, as wide as the padded rays' table ``sens``
    rhit: np.ndarray  # (S',) int64 what each ray hit, as ``_hit_code``
    first: np.ndarray  # (N, 6) each robot's first move attempt: speed, heading, its cos and sin, target x, y
    first_cell: np.ndarray  # (N, 2) int64 the target's grid column and row (``moves``)


RAY_PAD = 8  # the rays' table ``sens`` has a multiple of this many columns (``ray_table``)


@njit(cache=True, inline="always", _nrt=False)
def _hit_code(o, otype, oid):
    """What a ray that hits object ``o`` reports, in one number: ``oid[o] * 8 + otype[o]``.

    ``code & 7`` is the HIT_* type and ``code >> 3`` the id (-1 included: the shift is arithmetic). Why: the rays
    keep the code of their nearest hit, so that their readings come out without a table lookup per ray.
    """
    return np.int64(oid[o]) * 8 + np.int64(otype[o])


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def cast_rays(i, ch, sh, ncand, near_wall, obj, sens, prm, sensors, scratch):
    """Refresh robot ``i``'s proximity sensors and its ground sensor (authors-code §4).

    Each ray starts at its sensor origin on the body (heading cos/sin ``ch``, ``sh``), runs
    ``sensor_range`` px, and reports only its first hit: the integer part of the distance, and what
    was hit (nothing, wall, token of a group, robot with its id). The ground sensor gives the token
    whose footprint holds the robot centre. ``scratch.cand[:ncand]`` holds every object near robot ``i``
    (``gather``); ``near_wall`` says whether a ray may reach the wall (``is_near_wall`` of the robot's place).

    Speed: the candidates are turned once into the robot's frame (forward, right), where every ray's
    origin and direction are constants (``sens`` rows: forward, right, cos, sin of the angle); the
    inner loop over the rays is branch-free so that it vectorises, and runs over the padded table's columns, a
    multiple of ``RAY_PAD`` the compiler can see, so that it has no scalar remainder (whose branch per ray
    mispredicted; ``benchmarks/ab_kernels.py``, docs/performance.md). ``obj.otype``/``obj.oid`` map an object
    index (plus "nothing" and "wall" at the end) to what a ray reports (``_hit_code``).
    """
    opos, orad, otype, oid = obj
    sdist, stype, sid, ground = sensors
    cand, rbest, rhit = scratch.cand, scratch.rbest, scratch.rhit
    n_robots = prm.n_robots
    n_obj = opos.shape[0]
    none_code = _hit_code(n_obj, otype, oid)
    ns = sens.shape[1] // RAY_PAD * RAY_PAD  # the rays' table, padded (``RAY_PAD``): the compiler sees a multiple
    nr = sdist.shape[1]  # the rays
    iu = np.uint64(i)  # unsigned: no test for a negative index per access
    x = opos[iu, 0]
    y = opos[iu, 1]
    ax = prm.cx - x
    ay = prm.cy - y
    if ncand == 0 and not near_wall:  # the common case of an empty neighbourhood: every ray sees nothing
        free = int(prm.sensor_range)
        for k in range(nr):
            sdist[iu, k] = free
            stype[iu, k] = HIT_NONE
            sid[iu, k] = -1
        ground[iu] = -1
        return
    limit = prm.sensor_range * (1.0 + 1e-12)  # a hit exactly at the ray end still counts
    for k in range(ns):
        rbest[k] = limit
        rhit[k] = none_code
    g = -1
    tf2 = prm.footprint_r * prm.footprint_r
    for c in range(ncand):
        o = cand[c]
        ou = np.uint64(o)  # unsigned: no test for a negative index per access
        dx = opos[ou, 0] - x
        dy = opos[ou, 1] - y
        u = dx * ch + dy * sh
        w = dy * ch - dx * sh
        rad2 = orad[ou] * orad[ou]
        code = _hit_code(ou, otype, oid)
        if o >= n_robots and dx * dx + dy * dy < tf2:
            g = o - n_robots  # footprints never overlap: at most one holds the centre
        for k in range(ns):
            mx = sens[0, k] - u
            my = sens[1, k] - w
            b = mx * sens[2, k] + my * sens[3, k]
            cc = mx * mx + my * my - rad2
            disc = b * b - cc
            t = max(-b - math.sqrt(max(disc, 0.0)), 0.0)
            ok = (disc >= 0.0) & ((b <= 0.0) | (cc <= 0.0))
            t = t if ok else math.inf
            better = t < rbest[k]  # strict: of two equal hits the first candidate stays
            rbest[k] = t if better else rbest[k]
            rhit[k] = code if better else rhit[k]
    ground[iu] = g
    if near_wall:
        wall_code = _hit_code(n_obj + 1, otype, oid)
        wu = ax * ch + ay * sh
        ww = ay * ch - ax * sh
        r2w = prm.arena_r * prm.arena_r
        for k in range(ns):
            mx = sens[0, k] - wu
            my = sens[1, k] - ww
            b = mx * sens[2, k] + my * sens[3, k]
            cc = mx * mx + my * my - r2w
            t = max(-b + math.sqrt(max(b * b - cc, 0.0)), 0.0)
            better = t < rbest[k]
            rbest[k] = t if better else rbest[k]
            rhit[k] = wall_code if better else rhit[k]
    rng_ = prm.sensor_range
    for k in range(nr):
        sdist[iu, k] = int(min(rbest[k], rng_))
        stype[iu, k] = rhit[k] & 7
        sid[iu, k] = rhit[k] >> 3


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def is_near_wall(x, y, prm):
    """May a ray of a robot at (x, y) reach the wall?"""
    ax = prm.cx - x
    ay = prm.cy - y
    return math.sqrt(ax * ax + ay * ay) + prm.reach >= prm.arena_r


@njit(cache=True, error_model="numpy", _nrt=False)
def refresh_sensors(i, obj, heading, grid, sens, prm, sensors, scratch):
    """Cast robot ``i``'s rays and read its ground sensor where it stands now."""
    opos = obj.opos
    x = opos[i, 0]
    y = opos[i, 1]
    n = gather(x, y, prm.gather_r2, i, grid, prm, scratch.cand)
    h = heading[i] * DEG
    cast_rays(i, math.cos(h), math.sin(h), n, is_near_wall(x, y, prm), obj, sens, prm, sensors, scratch)


def ray_table(c: SimConfig) -> np.ndarray:
    """The rays' constants as ``cast_rays`` reads them: (4, S') forward, right, cos, sin, one column per ray.

    S' is the rays' count rounded up to a multiple of ``RAY_PAD``; the columns past the last ray repeat
    the first, and their hits are never reported. Why: the loops over the rays then vectorise with no
    scalar remainder (12 rays in 8 lanes left 4 rays to a scalar loop with a branch per ray).
    """
    table = c.sensor_table().T
    width = -(-table.shape[1] // RAY_PAD) * RAY_PAD
    pad = np.repeat(table[:, :1], width - table.shape[1], axis=1)
    return np.ascontiguousarray(np.concatenate([table, pad], axis=1))
