"""The uniform grid of the simulator's objects: where robots and tokens are, for every query of their neighbours.

Sensing, collisions and token placement all ask "which objects are near this point" (``gather``, ``gather_at``);
the grid answers with a 3 x 3 block of cells. Its arrays are ``SimState`` fields (``empty_grid``, and
``grid_from_lists`` for older run states); the kernels take them as one :class:`Grid`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit


class Grid(NamedTuple):
    """The uniform grid: every object has a slot, and the slots are sorted by cell (the comment above ``cell_xy``)."""

    start: np.ndarray  # (W*W+2,) int64: cell c holds slots start[c]:start[c+1]; cell W*W parks what was never placed
    sobj: np.ndarray  # (N+T,) int64 object in each slot
    sx: np.ndarray  # (N+T,) float64 position of the slot's object; +inf while it is not in the arena
    sy: np.ndarray  # (N+T,) float64
    oslot: np.ndarray  # (N+T,) int64 slot of each object
    ocell: np.ndarray  # (N+T,) int64 cell whose slots hold each object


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
# (``grid_insert``, ``grid_moved``), which update its slot too; writing ``opos`` alone would leave queries stale.
@njit(cache=True, inline="always", _nrt=False)
def cell_xy(x, y, prm):
    """The grid column and row of (x, y), clamped to the grid."""
    gw = prm.grid_w
    return min(max(int(x * prm.inv_cell), 0), gw - 1), min(max(int(y * prm.inv_cell), 0), gw - 1)


@njit(cache=True, inline="always", _nrt=False)
def _cell_of(x, y, prm):
    """The grid cell of (x, y), row-major."""
    gx, gy = cell_xy(x, y, prm)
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
def grid_moved(o, x, y, c, grid):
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
    holds every candidate. They come row by row, cell by cell, and in each cell's order (the comment above cell_xy).
    Speed: one loop over the three rows' runs of slots, branch-free (a far object is written and not counted).
    """
    gx, gy = cell_xy(x, y, prm)
    n, _ = gather_at(x, y, gx, gy, r2, skip, grid, prm, out, grid.sx, 0.0)  # no body test: compiled away
    return n


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def gather_at(x, y, gx, gy, r2, skip, grid, prm, out, orad, rr):
    """``gather`` with the point's cell given (``cell_xy``); also whether a body there touches one of them.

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


def empty_grid(n_cells: int, n_objects: int) -> dict[str, np.ndarray]:
    """The grid's arrays (``SimState`` fields) with every object parked: out of the arena, in no cell yet."""
    start = np.zeros(n_cells + 2, np.int64)
    start[-1] = n_objects
    return {"gstart": start, "sobj": np.arange(n_objects, dtype=np.int64), "sx": np.full(n_objects, math.inf),
            "sy": np.full(n_objects, math.inf), "oslot": np.arange(n_objects, dtype=np.int64),
            "ocell": np.full(n_objects, n_cells, np.int64)}


def grid_from_lists(head: np.ndarray, nxt: np.ndarray, ocell: np.ndarray, opos: np.ndarray) -> dict[str, np.ndarray]:
    """The grid's arrays from the linked lists per cell (``head``, ``nxt``, ``ocell``) of older run states.

    In the lists' order, so that such a state continues with the same bytes as it would have before.
    """
    n_cells, m = len(head), len(nxt)
    slots: list[int] = []
    cells = np.full(m, n_cells, np.int64)
    start = np.zeros(n_cells + 2, np.int64)
    for c in range(n_cells):
        start[c] = len(slots)
        o = int(head[c])
        while o >= 0:
            slots.append(o)
            cells[o] = c
            o = int(nxt[o])
    start[n_cells] = len(slots)
    slots += [o for o in range(m) if ocell[o] < 0]
    start[n_cells + 1] = m
    if len(slots) != m or len(set(slots)) != m:
        raise ValueError("a grid of linked lists that does not hold every object once")
    sobj = np.array(slots, np.int64)
    listed = cells[sobj] < n_cells
    sx = np.where(listed, opos[sobj, 0], math.inf)
    sy = np.where(listed, opos[sobj, 1], math.inf)
    oslot = np.empty(m, np.int64)
    oslot[sobj] = np.arange(m)
    return {"gstart": start, "sobj": sobj, "sx": sx, "sy": sy, "oslot": oslot, "ocell": cells}
