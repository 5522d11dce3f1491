"""Numba kernels of the swarm simulator: one iteration of the authors' world loop over flat arrays.

Objects share one index space: robots are 0..N-1 and token t is object N+t, so one position array
``opos`` (N+T, 2), one radius array ``orad`` and one uniform grid (slots sorted by cell) serve
sensing, collisions and token placement alike. Kernels trust their inputs; ``_world.Swarm`` checks them.

Interfaces: the kernels take the swarm's arrays in small named tuples, one per concept (:class:`Objects`,
:class:`Grid`, :class:`Motion`, :class:`Controllers`, :class:`Sensors`, :class:`Tokens`, :class:`Contacts`,
:class:`Scratch`), and the arena's constants as one :class:`Params` of named scalars, built from the
config by ``_world.kernel_params``. Numba passes a named tuple as a struct of its fields, so reading
``prm.sensor_range`` or ``grid.start`` costs what the flat arrays and the indexed parameter vectors did.

The order of one iteration follows the authors' world loop (authors-code §2): token step, agent step
(collection), controller step (broadcast, distance sample, network), moves (dynamics, collision,
ray casts, ground read), each robot pass in the same shuffled order.

Speed: the kernels compile without Numba's reference counting (``_nrt=False``). With it, a helper that
takes arrays and has a loop or branches inside costs an atomic increment and decrement per array per
call, in the hot loop (LLVM's pruning of those pairs fails across a loop); that was a large share of a
robot-step. These kernels only read and write arrays their caller owns and keeps alive, and allocate
nothing; the two that allocate (the contact table's growth and its lists) keep it. Numba compiles a kernel
that another calls first with the caller's settings, so no kernel below may need it: ``draw_below`` (``edqd._rng``)
stands in for ``rng.integers``, which allocates inside Numba. ``run_iterations`` stops early when the contact table
must grow, so that the growth, which allocates, happens in Python between calls.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd._hash import slot as _slot
from edqd._hash import table_shift as _table_shift
from edqd._rng import draw_below
from edqd.sim._exp import CLAMP, exp_clamped

# --- what a ray hit (authors-code §4.2, §5.1); the code is also the position of the input flag --------
HIT_NONE = 0
HIT_TOKEN0 = 1
HIT_TOKEN1 = 2
HIT_ROBOT = 3
HIT_WALL = 4



class Params(NamedTuple):
    """The arena's constants and the authors'-code switches, as the kernels read them (``_world.kernel_params``)."""

    cx: float  # arena centre
    cy: float
    arena_r: float  # radius of the free disc
    robot_r: float  # robot body radius
    token_body_r: float  # token body radius (an obstacle)
    footprint_r: float  # token footprint radius (collection)
    sensor_range: float  # ray length
    vmax: float  # maximum speed
    dv_max: float  # maximum speed change per iteration
    rot_max: float  # maximum rotation per iteration, degrees
    inv_cell: float  # 1 / grid cell side
    gather_r2: float  # squared radius of a robot's ray neighbourhood (``gather``)
    radio_r: float  # radio disc radius (disc mode)
    tinit_x: float  # the authors' token distribution: centre and half-sizes (authors-code §3.5)
    tinit_y: float
    tinit_w: float
    tinit_h: float
    reach: float  # farthest a ray reaches from the robot centre
    value0: float  # fitness per token of group 0 and 1 (the battery's poison: negative)
    value1: float
    value_dist: float  # fitness per pixel of the maximum distance from the start (the battery's relocate_distance)
    ring2: float  # squared inner radius of the token ring (the battery's relocate; 0: anywhere)
    double_rot: bool  # Q17: a collision at full speed re-runs the move, rotating twice
    skip_refresh: bool  # Q18: no sensor refresh after a collision below full speed
    radio_disc: bool  # Q8: radio to every robot within radio_r, not along the rays
    floor_display: bool  # Q22/Q30: the ground sensor reads the displayed colour, not the token id code
    maxdist_int: bool  # Q32: distances from the start truncated to integers
    shared_credit: bool  # Q29: a second robot on a footprint in the same step counts the token too
    token_uniform: bool  # tokens uniform on the disc instead of the authors' distribution
    grid_w: int  # grid cells per side
    n_robots: int


class Objects(NamedTuple):
    """Every object (robots 0..N-1, then tokens): where it is, its body, and what a ray that hits it reports.

    ``otype``/``oid`` have two more entries, for "nothing" (index N+T) and "wall" (N+T+1).
    """

    opos: np.ndarray  # (N+T, 2) float64
    orad: np.ndarray  # (N+T,) body radius
    otype: np.ndarray  # (N+T+2,) int8 HIT_* code
    oid: np.ndarray  # (N+T+2,) int32 robot or token id, -1


class Grid(NamedTuple):
    """The uniform grid: every object has a slot, and the slots are sorted by cell (see "the grid" below)."""

    start: np.ndarray  # (W*W+2,) int64: cell c holds slots start[c]:start[c+1]; cell W*W parks what was never placed
    sobj: np.ndarray  # (N+T,) int64 object in each slot
    sx: np.ndarray  # (N+T,) float64 position of the slot's object; +inf while it is not in the arena
    sy: np.ndarray  # (N+T,) float64
    oslot: np.ndarray  # (N+T,) int64 slot of each object
    ocell: np.ndarray  # (N+T,) int64 cell whose slots hold each object


class Motion(NamedTuple):
    """The robots' dynamics: heading, speed, and what their controllers asked for."""

    heading: np.ndarray  # (N,) degrees in (-180, 180]
    speed: np.ndarray  # (N,)
    des_v: np.ndarray  # (N,)
    des_rot: np.ndarray  # (N,)


class Controllers(NamedTuple):
    """What the controller step reads and updates per robot, besides its sensors and motion."""

    active: np.ndarray  # (N,) bool
    genome: np.ndarray  # (N, n_weights) float64
    tokens: np.ndarray  # (N, 2) int64 collected per group in this lifetime
    fitness: np.ndarray  # (N,) float64
    start: np.ndarray  # (N, 2) start of the lifetime
    max_dist: np.ndarray  # (N,) maximum distance from the start


class Sensors(NamedTuple):
    """Each robot's ray readings and ground reading."""

    sdist: np.ndarray  # (N, S) int32
    stype: np.ndarray  # (N, S) int8 HIT_*
    sid: np.ndarray  # (N, S) int32
    ground: np.ndarray  # (N,) int32 token under the centre, -1


class Tokens(NamedTuple):
    """The tokens' colour groups and whether each is in the arena or waits to respawn."""

    tgroup: np.ndarray  # (T,) int64
    tvis: np.ndarray  # (T,) bool
    tpending: np.ndarray  # (T,) bool


class Contacts(NamedTuple):
    """This generation's radio contacts (see "radio contacts" below); rebuilt when the table grows."""

    ckey: np.ndarray  # (C,) int64
    cfit: np.ndarray  # (C,) float32
    ccount: np.ndarray  # (1,) int64


class Scratch(NamedTuple):
    """Work arrays of one robot's sensing; their contents mean nothing between calls."""

    cand: np.ndarray  # (N+T,) int64 objects near a point (``gather``)
    rbest: np.ndarray  # (S',) nearest hit per ray, as wide as the padded rays' table ``sens``
    rhit: np.ndarray  # (S',) int64 what each ray hit, as ``_hit_code``
    first: np.ndarray  # (N, 6) each robot's first move attempt: speed, heading, its cos and sin, target x, y
    first_cell: np.ndarray  # (N, 2) int64 the target's grid column and row (``moves``)


RAY_PAD = 8  # the rays' table ``sens`` has a multiple of this many columns (``_world.ray_table``)

TOKEN_MAX_TRIALS = 100_000  # the authors retry until success (authors-code §3.5); we stop and retry next step

DEG = math.pi / 180.0


# ============================================================================== the grid
# The objects' slots are sorted by cell, row by row, so that the cells of one grid row that a query reads are one
# run of slots: a 3 x 3 query reads three runs, as one loop, with the positions beside the slots and no branch per
# object (a linked list per cell cost a dependent load and a mispredicted loop exit per cell; the measurement:
# docs/performance.md). Within a cell the slots keep the order that a linked list with insertion at the head would have:
# an object entering a cell goes to the front of its slots, and a move between cells shifts only the slots
# between the two. That order is the order of ``gather``'s candidates, on which ties between equal ray hits
# depend, so it is part of a run's result.
# An object that leaves the arena (a collected token) keeps its slot, with its position +inf so that no query finds
# it, until it is placed again; ``grid_compact`` moves such slots to the parking cell W*W at the end.
# The slots' positions are copies of ``opos``: an object in the arena moves only through the kernels here
# (``grid_insert``, ``_grid_moved``), which update its slot too; writing ``opos`` alone would leave queries stale.
@njit(cache=True, inline="always", _nrt=False)
def _cell_xy(x, y, prm):
    """The grid column and row of (x, y), clamped to the grid."""
    gw = prm.grid_w
    return min(max(int(x * prm.inv_cell), 0), gw - 1), min(max(int(y * prm.inv_cell), 0), gw - 1)


@njit(cache=True, inline="always", _nrt=False)
def _cell_of(x, y, prm):
    """The grid cell of (x, y), row-major."""
    gx, gy = _cell_xy(x, y, prm)
    return gy * prm.grid_w + gx


@njit(cache=True, error_model="numpy", _nrt=False)
def _to_front(o, b, x, y, grid):
    """Move object ``o``'s slot to the front of cell ``b``'s slots, at (x, y); every other slot keeps its order."""
    start, sobj, sx, sy, oslot, ocell = grid
    p = oslot[o]
    a = ocell[o]
    # Unsigned indices (no test for a negative index): the three shifts and the cells' starts become vector
    # loops and only the back-pointers ``oslot`` are written one by one.
    if b > a:  # the slots after o's, up to cell b's first, move down by one; cells a+1..b start one earlier
        q = start[b] - 1
        lo = np.uint64(p)
        hi = np.uint64(q)
        for s in range(lo, hi):
            sobj[s] = sobj[s + np.uint64(1)]
        for s in range(lo, hi):
            sx[s] = sx[s + np.uint64(1)]
        for s in range(lo, hi):
            sy[s] = sy[s + np.uint64(1)]
        for s in range(lo, hi):
            oslot[sobj[s]] = s
        for c in range(np.uint64(a + 1), np.uint64(b + 1)):
            start[c] -= 1
    else:  # the slots from cell b's first up to o's move up by one; cells b+1..a start one later
        q = start[b]
        lo = np.uint64(q)
        hi = np.uint64(p)
        for k in range(hi - lo):
            s = hi - np.uint64(k)
            sobj[s] = sobj[s - np.uint64(1)]
        for k in range(hi - lo):
            s = hi - np.uint64(k)
            sx[s] = sx[s - np.uint64(1)]
        for k in range(hi - lo):
            s = hi - np.uint64(k)
            sy[s] = sy[s - np.uint64(1)]
        for s in range(lo + np.uint64(1), hi + np.uint64(1)):
            oslot[sobj[s]] = s
        for c in range(np.uint64(b + 1), np.uint64(a + 1)):
            start[c] += 1
    sobj[q] = o
    sx[q] = x
    sy[q] = y
    oslot[o] = q
    ocell[o] = b


@njit(cache=True, error_model="numpy", _nrt=False)
def grid_insert(o, opos, grid, prm):
    """Put object ``o`` into the cell of its current position, first in that cell's order."""
    x = opos[o, 0]
    y = opos[o, 1]
    _to_front(o, _cell_of(x, y, prm), x, y, grid)


@njit(cache=True, error_model="numpy", _nrt=False)
def grid_remove(o, grid):
    """Take object ``o`` out of every query (a collected token): its slot stays, its position becomes +inf."""
    s = grid.oslot[o]
    grid.sx[s] = math.inf
    grid.sy[s] = math.inf


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _grid_moved(o, x, y, c, grid):
    """Object ``o`` now at (x, y), in cell ``c`` (``_cell_of``): its slot follows."""
    if c != grid.ocell[o]:
        _to_front(o, c, x, y, grid)
    else:
        s = grid.oslot[o]
        grid.sx[s] = x
        grid.sy[s] = y


@njit(cache=True)
def grid_compact(grid):
    """Move every slot whose object is out of the arena to the parking cell, the others' order kept.

    For tokens that leave for good (the robustness experiment's and the battery's changes): left in their cells
    they would cost every query that reads them. Allocates (called from Python, not from the loop).
    """
    start, sobj, sx, sy, oslot, ocell = grid
    n_cells = start.shape[0] - 2
    m = sobj.shape[0]
    nobj = np.empty(m, np.int64)
    nx = np.empty(m)
    ny = np.empty(m)
    ncell = np.empty(m, np.int64)
    k = 0
    for c in range(n_cells + 1):
        for s in range(start[c], start[c + 1]):
            if sx[s] != math.inf and c < n_cells:
                nobj[k] = sobj[s]
                nx[k] = sx[s]
                ny[k] = sy[s]
                ncell[k] = c
                k += 1
    for c in range(n_cells + 1):
        for s in range(start[c], start[c + 1]):
            if sx[s] == math.inf or c == n_cells:
                nobj[k] = sobj[s]
                nx[k] = math.inf
                ny[k] = math.inf
                ncell[k] = n_cells
                k += 1
    for c in range(n_cells + 2):
        start[c] = 0
    for s in range(m):
        sobj[s] = nobj[s]
        sx[s] = nx[s]
        sy[s] = ny[s]
        oslot[nobj[s]] = s
        ocell[nobj[s]] = ncell[s]
        start[ncell[s] + 1] += 1
    for c in range(n_cells + 1):
        start[c + 1] += start[c]


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def gather(x, y, r2, skip, grid, prm, out):
    """Write into ``out`` the objects within sqrt(r2) of (x, y), except ``skip``; return their count.

    The grid's cell is at least the largest interaction distance, so the 3 x 3 block around the point's cell
    holds every candidate. They come row by row, cell by cell, and in each cell's order (see "the grid").
    Speed: one loop over the three rows' runs of slots, branch-free (a far object is written and not counted).
    """
    gx, gy = _cell_xy(x, y, prm)
    n, _ = gather_at(x, y, gx, gy, r2, skip, grid, prm, out, grid.sx, 0.0)  # no body test: compiled away
    return n


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def gather_at(x, y, gx, gy, r2, skip, grid, prm, out, orad, rr):
    """``gather`` with the point's cell given (``_cell_xy``); also whether a body there touches one of them.

    Returns (count, touch): ``touch`` says whether a body of radius ``rr`` at (x, y) overlaps an object it read
    (radii ``orad``), ``skip`` left out: the authors' collision test with robots and token bodies (authors-code
    §6.2; the wall apart). It needs ``r2`` at least the largest squared sum of radii (``prm.gather_r2`` is),
    and adds no branch. A caller that does not use it passes any array of N+T numbers as ``orad``.
    """
    start, sobj, sx, sy = grid.start, grid.sobj, grid.sx, grid.sy
    gw = prm.grid_w
    c0 = max(gx - 1, 0)
    c1 = min(gx + 2, gw)
    mid = gy * gw
    lo = mid - gw if gy > 0 else mid  # the rows above and below; at the border the middle row, made empty below
    hi = mid + gw if gy < gw - 1 else mid
    a0 = start[lo + c0]
    b0 = start[lo + c1] if gy > 0 else a0
    a1 = start[mid + c0]
    b1 = start[mid + c1]
    a2 = start[hi + c0]
    b2 = start[hi + c1] if gy < gw - 1 else a2
    l0 = b0 - a0
    l1 = l0 + b1 - a1
    l2 = l1 + b2 - a2
    n = 0
    touch = False
    for j in range(l2):
        s = np.uint64((a0 + j) if j < l0 else ((a1 - l0 + j) if j < l1 else (a2 - l1 + j)))  # unsigned: no
        o = sobj[s]  # test for a negative index per access
        dx = sx[s] - x
        dy = sy[s] - y
        d2 = dx * dx + dy * dy
        counts = o != skip
        out[np.uint64(n)] = o
        n += (d2 <= r2) & counts
        d = rr + orad[np.uint64(o)]
        touch |= (d2 < d * d) & counts
    return n, touch


# ============================================================================== sensing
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
    (``gather``); ``near_wall`` says whether a ray may reach the wall (``_near_wall`` of the robot's place).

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
def _near_wall(x, y, prm):
    """May a ray of a robot at (x, y) reach the wall?"""
    ax = prm.cx - x
    ay = prm.cy - y
    return math.sqrt(ax * ax + ay * ay) + prm.reach >= prm.arena_r


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _outside(x, y, prm):
    """Would a robot's body at (x, y) cross the arena's wall (authors-code §6.2)?"""
    ax = x - prm.cx
    ay = y - prm.cy
    lim = prm.arena_r - prm.robot_r
    return ax * ax + ay * ay > lim * lim


@njit(cache=True, error_model="numpy", _nrt=False)
def refresh_sensors(i, obj, heading, grid, sens, prm, sensors, scratch):
    """Cast robot ``i``'s rays and read its ground sensor where it stands now."""
    opos = obj.opos
    x = opos[i, 0]
    y = opos[i, 1]
    n = gather(x, y, prm.gather_r2, i, grid, prm, scratch.cand)
    h = heading[i] * DEG
    cast_rays(i, math.cos(h), math.sin(h), n, _near_wall(x, y, prm), obj, sens, prm, sensors, scratch)


# ============================================================================== motion
@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _dynamics(speed, des_v, heading, des_rot, dvmax, vmax, rmax):
    """One move attempt's speed and heading (authors-code §6): the speed change and the rotation clamped."""
    dv = des_v - speed
    dv = min(max(dv, -dvmax), dvmax)
    v = min(max(speed + dv, -vmax), vmax)
    rot = min(max(des_rot, -rmax), rmax)
    hd = heading + rot
    if hd > 180.0:
        hd -= 360.0
    elif hd <= -180.0:
        hd += 360.0
    return v, hd


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def move_robot(i, obj, motion, grid, sens, prm, sensors, scratch):
    """One move of robot ``i`` (authors-code §6): dynamics, collision, then ray casts and the ground read.

    Speed approaches the desired speed by at most ``max_speed_delta`` and is clamped; the rotation is
    applied at once and the displacement uses the new heading. On a collision the robot stays where it
    was, the speed drops to 0 and the rotation is kept; the authors' code then re-runs the move at full
    speed, rotating twice (Q17), and skips the sensor refresh below full speed (Q18).

    The first attempt's speed, heading, their cos and sin, its target and the target's grid cell come from
    ``scratch.first[i]`` and ``scratch.first_cell[i]`` (``moves`` fills them); a re-run after a collision
    computes its own.
    """
    opos, orad = obj.opos, obj.orad
    heading, speed, des_v, des_rot = motion
    cand = scratch.cand
    vmax = prm.vmax
    dvmax = prm.dv_max
    rmax = prm.rot_max
    iu = np.uint64(i)  # unsigned: no test for a negative index per access
    x = opos[iu, 0]
    y = opos[iu, 1]
    first = scratch.first
    for _pass in range(3):
        if _pass == 0:  # computed beforehand (``moves``)
            v = first[iu, 0]
            hd = first[iu, 1]
            ch = first[iu, 2]
            sh = first[iu, 3]
            nx = first[iu, 4]
            ny = first[iu, 5]
            gx = scratch.first_cell[iu, 0]
            gy = scratch.first_cell[iu, 1]
        else:
            v, hd = _dynamics(speed[iu], des_v[iu], heading[iu], des_rot[iu], dvmax, vmax, rmax)
            h = hd * DEG
            ch = math.cos(h)
            sh = math.sin(h)
            nx = x + v * ch
            ny = y + v * sh
            gx, gy = _cell_xy(nx, ny, prm)
        heading[iu] = hd
        speed[iu] = v
        n, touch = gather_at(nx, ny, gx, gy, prm.gather_r2, i, grid, prm, cand, orad, prm.robot_r)
        if v == 0.0 or not (_outside(nx, ny, prm) or touch):  # the wall, a robot or a token body (authors-code §6.2)
            opos[iu, 0] = nx
            opos[iu, 1] = ny
            if v != 0.0:
                _grid_moved(i, nx, ny, gy * prm.grid_w + gx, grid)
            cast_rays(i, ch, sh, n, _near_wall(nx, ny, prm), obj, sens, prm, sensors, scratch)
            return
        # collision: stay, desired speed 0, speed one step towards 0 (authors-code §6.2)
        des_v[iu] = 0.0
        if v > 0.0:
            v = max(v - 1.0, 0.0)
        else:
            v = min(v + 1.0, 0.0)
        if abs(v) < 1.0:
            v = 0.0
        speed[iu] = v
        if v != 0.0 and prm.double_rot:
            continue  # the authors' recursive second pass: speed -> 0, rotation again, rays cast
        speed[iu] = 0.0
        if v != 0.0 or not prm.skip_refresh:
            refresh_sensors(i, obj, heading, grid, sens, prm, sensors, scratch)
        return


# ============================================================================== tokens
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


# ============================================================================== the network
@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _tanh(x):
    """Tanh from one exp: about twice as fast as libm's tanh here, within 1e-16 of it in absolute terms.

    The exp is ``_exp.exp_clamped``, libm's own bits compiled inline. It clamps its argument to [-40, 40]; beyond,
    ``1 - 2 / (exp(y) + 1)`` rounds to exactly +-1 for any exp of ``y`` (``exp(40) > 2^57``), and is set so.
    """
    y = 2.0 * x
    t = 1.0 - 2.0 / (exp_clamped(y) + 1.0)
    t = 1.0 if y >= CLAMP else t
    return -1.0 if y <= -CLAMP else t


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def perceptron(i, genome, sensors, tgroup, prm):
    """The 63-input, 2-output tanh perceptron without bias (authors-code §5); returns (v, rotation) desired.

    Inputs per sensor: distance / range and four flags (token group 0, token group 1, robot, wall);
    then the three ground values. The weight from input ii to output j is genome[2 ii + j].

    Speed: the sums are one chain of dependent additions, in the authors' input order, and its length sets
    the cost. A flag that is 0 adds 0 * w = +-0, which leaves a sum that is not -0 unchanged (the sums start
    at +0 and round to nearest, so they never become -0); a flag of 1 adds w itself. So only the one flag
    that is set on a hit is added, and the sums are the same bits as adding all four (for finite weights).
    """
    sdist, stype, ground = sensors.sdist, sensors.stype, sensors.ground
    ns = sdist.shape[1]
    inv_range = 1.0 / prm.sensor_range
    s0 = 0.0
    s1 = 0.0
    for k in range(ns):
        w = 10 * k
        d = sdist[i, k] * inv_range
        s0 += d * genome[i, w]
        s1 += d * genome[i, w + 1]
        ty = stype[i, k]
        if ty != HIT_NONE:  # the flag that is set; the other flags add +-0 (see above)
            s0 += genome[i, w + 2 * ty]
            s1 += genome[i, w + 2 * ty + 1]
    g = ground[i]
    if g < 0:
        cr = 1.0
        cg = 1.0
        cb = 1.0
    elif prm.floor_display:  # group 0 is displayed green, group 1 red (Q22, Q30)
        cr = 1.0 if tgroup[g] == 1 else 0.0
        cg = 1.0 if tgroup[g] == 0 else 0.0
        cb = 0.0
    else:  # the footprint colour encodes the token id + 1 (authors-code §4.3)
        code = g + 1
        cr = ((code >> 16) & 255) / 255.0
        cg = ((code >> 8) & 255) / 255.0
        cb = (code & 255) / 255.0
    w = 10 * ns
    s0 += cr * genome[i, w] + cg * genome[i, w + 2] + cb * genome[i, w + 4]
    s1 += cr * genome[i, w + 1] + cg * genome[i, w + 3] + cb * genome[i, w + 5]
    return prm.vmax * _tanh(s0), prm.rot_max * _tanh(s1)


# ============================================================================== radio contacts
# Who reached whom in this generation: one open-addressing hash table keyed by (receiver, sender), each slot
# holding the sender's fitness at the last contact. A robot hears few others per lifetime, so the table grows
# with the contacts, not with n^2 (an n x n matrix was 125 MB at 5000 robots, and its writes scattered), and
# a contact costs one or two probes of a small table, not a walk along the receiver's list.
CONTACT_ROOM = 4  # slots per record the table keeps at least (load <= 1/4: short probe runs; load 1/2 made a
                  # contact dearer, benchmarks/contacts.py, docs/performance.md)


@njit(cache=True)
def grow_contacts(ckey, cfit, need):
    """The table rebuilt with room for ``need`` records at load at most 1/CONTACT_ROOM (a power of two), contents kept.

    Empty slots are key -1, fitness 0, so two swarms that made the same contacts in the same order have
    equal arrays.
    """
    cap = 64
    while cap < CONTACT_ROOM * need or cap < ckey.shape[0]:
        cap *= 2
    nk = np.full(cap, -1, np.int64)
    nf = np.zeros(cap, np.float32)
    shift = _table_shift(cap)
    mask = cap - 1
    for c in range(ckey.shape[0]):
        key = ckey[c]
        if key >= 0:
            h = _slot(key, shift)
            while nk[h] >= 0:
                h = (h + 1) & mask
            nk[h] = key
            nf[h] = cfit[c]
    return nk, nf


@njit(cache=True, inline="always", _nrt=False)
def _add_contact(key, f, ckey, cfit, ccount, shift):
    """Record ``key`` = receiver * N + sender with the sender's fitness ``f``: a new slot, or the fitness updated.

    Linear probing; the caller keeps the load below 1/CONTACT_ROOM, so a free slot is always found.
    """
    mask = ckey.shape[0] - 1
    h = _slot(key, shift)
    while True:
        k = ckey[h]
        if k == key:
            cfit[h] = f
            return
        if k < 0:
            ckey[h] = key
            cfit[h] = f
            ccount[0] += 1
            return
        h = (h + 1) & mask


@njit(cache=True, _nrt=False)
def insert_contacts(receiver, sender, fitness, n_robots, ckey, cfit, ccount):
    """Add (receiver, sender, fitness) rows to a table with room for them (restoring a checkpoint)."""
    shift = _table_shift(ckey.shape[0])
    for m in range(receiver.shape[0]):
        _add_contact(receiver[m] * n_robots + sender[m], fitness[m], ckey, cfit, ccount, shift)


@njit(cache=True)
def contact_lists(ckey, cfit, n_robots):
    """The table as per-receiver lists in ascending sender id: (ptr (N+1), sender, fitness).

    Receiver i's senders are ``sender[ptr[i]:ptr[i + 1]]``, ascending as the authors' lists are ordered
    (authors-code §8), with the fitness each had at its last contact. Keys sort as (receiver, sender).

    Speed: a counting pass by receiver, then each record put into its receiver's list by insertion (a
    receiver hears a few others a generation: 9.5 on average, 31 at most, in an evolved EDQD-M3 swarm), instead
    of sorting every key (``np.argsort``), which was slower for evolved swarms' tables (docs/performance.md).
    """
    ptr = np.zeros(n_robots + 1, np.int64)
    for c in range(ckey.shape[0]):
        if ckey[c] >= 0:
            ptr[ckey[c] // n_robots + 1] += 1
    for r in range(n_robots):
        ptr[r + 1] += ptr[r]
    sender = np.empty(ptr[n_robots], np.int64)
    fit = np.empty(ptr[n_robots], np.float32)
    end = ptr[:n_robots].copy()  # where receiver r's next record goes
    for c in range(ckey.shape[0]):
        key = ckey[c]
        if key < 0:
            continue
        r = key // n_robots
        s = key - r * n_robots
        j = end[r]
        end[r] = j + 1
        while j > ptr[r] and sender[j - 1] > s:  # keys are distinct: no equal sender
            sender[j] = sender[j - 1]
            fit[j] = fit[j - 1]
            j -= 1
        sender[j] = s
        fit[j] = cfit[c]
    return ptr, sender, fit


@njit(cache=True, error_model="numpy", _nrt=False)
def contact_need(opos, active, stype, ccount, grid, prm, cand):
    """How many records the table may hold after the next controller step: today's plus an upper bound.

    With the rays a sender reaches at most the robots its rays hit (counted here, a pass over the ray
    types); with the disc, every robot within the radio radius (counted here). Robots do not move, and
    the rays are not recast, between an iteration's start and its controller step. A tight bound keeps
    the table small (a few times the records), so that its probes stay in the cache.
    """
    n_robots = prm.n_robots
    need = ccount[0]
    if not prm.radio_disc:
        # Every robot's rays in one flat pass, then the inactive robots' taken back: a row of 12 rays is too short
        # for a vector loop, so a pass per robot ran scalar (2-3 % of a robot-step); the flat one vectorises.
        flat = stype.reshape(stype.size)  # a view: the sensor arrays are C-contiguous
        hits = 0
        for q in range(flat.shape[0]):
            hits += flat[q] == HIT_ROBOT
        for i in range(n_robots):
            if not active[i]:
                for k in range(stype.shape[1]):
                    hits -= stype[i, k] == HIT_ROBOT
        return need + hits
    r2 = prm.radio_r * prm.radio_r
    for i in range(n_robots):
        if active[i]:
            n = gather(opos[i, 0], opos[i, 1], r2, i, grid, prm, cand)
            for c in range(n):
                if cand[c] < n_robots:
                    need += 1
    return need


# ============================================================================== controller
@njit(cache=True, error_model="numpy", _nrt=False)
def controller_step(boundary, opos, ctl, motion, sensors, tgroup, contacts, grid, prm, cand):
    """The controllers of all robots (authors-code §8, §9 step 4, §10.2).

    Between boundaries an active robot broadcasts to the robots its rays hit first (or, in disc mode,
    to every robot within the radio radius), samples its distance from the start, runs its network and
    updates its fitness; broadcasts use the fitness of the previous step (Q31, Q13). At a boundary the
    token counters and fitness restart and nothing is sent. Inactive robots stand still.

    The contact table must have room for what this step adds (``contact_need``; the caller grows it).
    """
    active, genome, tokens, fitness, start, max_dist = ctl
    des_v, des_rot = motion.des_v, motion.des_rot
    stype, sid = sensors.stype, sensors.sid
    ckey, cfit, ccount = contacts
    n_robots = prm.n_robots
    disc = prm.radio_disc
    r2 = prm.radio_r * prm.radio_r
    shift = _table_shift(ckey.shape[0])
    for i in range(n_robots):
        if boundary:
            tokens[i, 0] = 0
            tokens[i, 1] = 0
            fitness[i] = 0.0
        if not active[i]:
            des_v[i] = 0.0
            des_rot[i] = 0.0
            continue
        if not boundary:
            f = np.float32(fitness[i])
            if disc:
                n = gather(opos[i, 0], opos[i, 1], r2, i, grid, prm, cand)
                for c in range(n):
                    j = cand[c]
                    if j < n_robots:
                        _add_contact(j * n_robots + i, f, ckey, cfit, ccount, shift)
            else:
                for k in range(stype.shape[1]):
                    if stype[i, k] == HIT_ROBOT:
                        _add_contact(np.int64(sid[i, k]) * n_robots + i, f, ckey, cfit, ccount, shift)
            dx = opos[i, 0] - start[i, 0]
            dy = opos[i, 1] - start[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            if prm.maxdist_int:
                d = math.floor(d)
            if d > max_dist[i]:
                max_dist[i] = d
        v, rot = perceptron(i, genome, sensors, tgroup, prm)
        des_v[i] = v
        des_rot[i] = rot
        if not boundary:
            earned = tokens[i, 0] * prm.value0 + tokens[i, 1] * prm.value1  # values 1, 1: t0 + t1
            if prm.value_dist != 0.0:  # off in the paper's world: the same arithmetic as before
                earned += prm.value_dist * max_dist[i]
            fitness[i] = max(earned, 0.0)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def shuffle_order(rng, order):
    """Fisher-Yates shuffle of the robots' update order from the run's seeded stream (Q23)."""
    for k in range(order.shape[0] - 1, 0, -1):
        j = int(rng.random() * (k + 1))  # one double per draw; the bias is below 1e-13
        tmp = order[k]
        order[k] = order[j]
        order[j] = tmp


@njit(cache=True, error_model="numpy", _nrt=False)
def moves(order, obj, motion, grid, sens, prm, sensors, scratch):
    """All robots move one after the other; each sees the earlier ones at their new places (authors-code §2).

    Speed: a robot's first move attempt (speed, heading, their cos and sin, the target and its grid cell)
    does not depend on the others' moves, so all of them are computed first, in one loop of independent
    iterations. The loop of moves is one chain of dependent steps (each move reads the grid the last one
    wrote); libm's sin and cos and the target's arithmetic no longer stand at the start of each link
    (``benchmarks/ab_kernels.py``; precomputing the target's wall tests too was slower; the measurements:
    docs/performance.md).
    """
    heading, speed, des_v, des_rot = motion
    opos = obj.opos
    first, first_cell = scratch.first, scratch.first_cell
    for i in range(first.shape[0]):
        v, hd = _dynamics(speed[i], des_v[i], heading[i], des_rot[i], prm.dv_max, prm.vmax, prm.rot_max)
        h = hd * DEG
        ch = math.cos(h)
        sh = math.sin(h)
        nx = opos[i, 0] + v * ch
        ny = opos[i, 1] + v * sh
        first[i, 0] = v
        first[i, 1] = hd
        first[i, 2] = ch
        first[i, 3] = sh
        first[i, 4] = nx
        first[i, 5] = ny
        first_cell[i, 0], first_cell[i, 1] = _cell_xy(nx, ny, prm)
    for k in range(order.shape[0]):
        move_robot(order[k], obj, motion, grid, sens, prm, sensors, scratch)


@njit(cache=True, error_model="numpy", _nrt=False)
def run_iterations(n_iter, rng_order, rng_tokens, order, obj, motion, ctl, sensors, tk, contacts, grid, sens, prm,
                   scratch):
    """Run ``n_iter`` whole iterations that are not generation boundaries (authors-code §2).

    Returns (iterations run, records needed): it stops early, before an iteration whose contacts might not
    fit in the table (``contact_need``), for the caller to grow it (``grow_contacts``) and go on.
    """
    opos, cand = obj.opos, scratch.cand
    for it in range(n_iter):
        need = contact_need(opos, ctl.active, sensors.stype, contacts.ccount, grid, prm, cand)
        if CONTACT_ROOM * need > contacts.ckey.shape[0]:
            return it, need
        token_step(rng_tokens, opos, tk, grid, prm, cand)
        shuffle_order(rng_order, order)
        agent_step(order, sensors.ground, ctl.tokens, tk, grid, prm)
        controller_step(False, opos, ctl, motion, sensors, tk.tgroup, contacts, grid, prm, cand)
        moves(order, obj, motion, grid, sens, prm, sensors, scratch)
    return n_iter, 0
