"""The neighbour grid: slots sorted by cell give the candidates of a linked list per cell, in the same order.

``gather_at``'s body test (the moves' collision test) is checked against every object in the arena.

The order of ``gather``'s candidates decides ties between equal ray hits, so it is part of a run's bytes. The
reference below is the grid the simulator had before (a linked list per cell, insertion at the head, unlinking
in place), in plain Python; random inserts, moves, removals and compactions must leave both giving the same
lists for every query, in order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from edqd.sim import SimConfig, _grid, grid_from_lists
from edqd.sim._grid import empty_grid
from edqd.sim._params import kernel_params


class ListGrid:
    """The linked-list grid: ``head`` per cell, ``nxt`` per object, ``ocell`` -1 when not listed."""

    def __init__(self, n_cells: int, m: int) -> None:
        self.head = np.full(n_cells, -1, np.int64)
        self.nxt = np.full(m, -1, np.int64)
        self.ocell = np.full(m, -1, np.int64)

    def insert(self, o: int, c: int) -> None:
        self.nxt[o] = self.head[c]
        self.head[c] = o
        self.ocell[o] = c

    def remove(self, o: int) -> None:
        c = self.ocell[o]
        if c < 0:
            return
        prev, cur = -1, self.head[c]
        while cur >= 0:
            if cur == o:
                if prev < 0:
                    self.head[c] = self.nxt[cur]
                else:
                    self.nxt[prev] = self.nxt[cur]
                break
            prev, cur = cur, self.nxt[cur]
        self.nxt[o] = -1
        self.ocell[o] = -1

    def gather(self, x, y, r2, skip, opos, prm) -> list[int]:
        gw = prm.grid_w
        gx = min(max(int(x * prm.inv_cell), 0), gw - 1)
        gy = min(max(int(y * prm.inv_cell), 0), gw - 1)
        out = []
        for cy in range(max(gy - 1, 0), min(gy + 2, gw)):
            for cx in range(max(gx - 1, 0), min(gx + 2, gw)):
                o = self.head[cy * gw + cx]
                while o >= 0:
                    if o != skip and (opos[o, 0] - x) ** 2 + (opos[o, 1] - y) ** 2 <= r2:
                        out.append(int(o))
                    o = self.nxt[o]
        return out


def _kernel_grid(n_cells: int, m: int) -> _grid.Grid:
    g = empty_grid(n_cells, m)
    return _grid.Grid(g["gstart"], g["sobj"], g["sx"], g["sy"], g["oslot"], g["ocell"])


def _check_invariants(grid: _grid.Grid, opos, listed) -> None:
    start, sobj, sx, sy, oslot, ocell = grid
    m = len(sobj)
    assert start[0] == 0
    assert start[-1] == m
    assert np.all(np.diff(start) >= 0)
    assert sorted(sobj) == list(range(m))
    assert np.array_equal(oslot[sobj], np.arange(m))
    for c in range(len(start) - 1):
        assert np.all(ocell[sobj[start[c]:start[c + 1]]] == c)
    for o in range(m):
        s = oslot[o]
        if listed[o]:
            assert (sx[s], sy[s]) == (opos[o, 0], opos[o, 1])
        else:
            assert sx[s] == math.inf
            assert sy[s] == math.inf


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gather_gives_the_linked_lists_candidates_in_their_order_through_every_kind_of_change(seed):
    cfg = SimConfig(n_robots=40, token_counts=(30, 30), arena_radius=140.0, world_size=300.0,
                    arena_centre=(150.0, 150.0), robot_init_area=(100, 100, 100, 100), token_init_centre=(150, 150))
    prm = kernel_params(cfg)
    n_cells, m = prm.grid_w * prm.grid_w, 100
    rng = np.random.default_rng(seed)
    opos = np.zeros((m, 2))
    grid = _kernel_grid(n_cells, m)
    ref = ListGrid(n_cells, m)
    listed = np.zeros(m, bool)
    out = np.zeros(m, np.int64)

    def place(o: int, xy) -> None:
        opos[o] = xy
        if listed[o]:  # a move
            c = _grid._cell_of(opos[o, 0], opos[o, 1], prm)
            _grid.grid_moved(o, opos[o, 0], opos[o, 1], c, grid)
            if c != ref.ocell[o]:
                ref.remove(o)
                ref.insert(o, c)
        else:
            _grid.grid_insert(o, opos, grid, prm)
            ref.insert(o, _grid._cell_of(opos[o, 0], opos[o, 1], prm))
            listed[o] = True

    kinds = {"insert": 0, "small move": 0, "jump": 0, "remove": 0, "compact": 0, "same cell again": 0, "touch": 0}
    rng_body = np.random.default_rng(seed + 100)  # its own stream: the changes above stay those of the main one
    orad = rng_body.uniform(1.0, 4.0, m)  # bodies (the grid's cell is wider than any two of them and a robot)
    for o in range(m):  # clustered, so that cells hold several objects
        place(o, rng.normal(150, 40, 2).clip(0, 299.9))
    for _ in range(1500):
        o = int(rng.integers(m))
        u = rng.random()
        if u < 0.5 and listed[o]:
            place(o, (opos[o] + rng.normal(0, 4, 2)).clip(0, 299.9))
            kinds["small move"] += 1
        elif u < 0.65 and listed[o]:
            place(o, rng.normal(150, 40, 2).clip(0, 299.9))
            kinds["jump"] += 1
        elif u < 0.8 and listed[o]:
            _grid.grid_remove(o, grid)
            ref.remove(o)
            listed[o] = False
            kinds["remove"] += 1
        elif u < 0.82:
            _grid.grid_compact(grid)
            kinds["compact"] += 1
        elif not listed[o]:
            old = grid.ocell[o]
            place(o, opos[o] if rng.random() < 0.5 else rng.normal(150, 40, 2).clip(0, 299.9))
            kinds["insert"] += 1
            kinds["same cell again"] += int(grid.ocell[o] == old)
        for _q in range(3):
            x, y = rng.uniform(-5, 305, 2) if rng.random() < 0.3 else opos[int(rng.integers(m))]
            r2 = float(rng.choice([prm.gather_r2, 16.0 ** 2, 2.0 ** 2]))
            skip = int(rng.integers(-1, m))
            n = _grid.gather(x, y, r2, skip, grid, prm, out)
            assert list(out[:n]) == ref.gather(x, y, r2, skip, opos, prm)
            # the move's query: the same candidates, and whether a body there touches any object in the arena
            # (often from an object's own place, skipping it, as a robot's move does)
            on = int(rng_body.integers(m))
            if rng_body.random() < 0.5 and listed[on]:
                x, y, skip = opos[on, 0], opos[on, 1], on
            rr = float(rng_body.choice([2.5, 6.0]))
            gx, gy = _grid.cell_xy(x, y, prm)
            n2, touch = _grid.gather_at(x, y, gx, gy, prm.gather_r2, skip, grid, prm, out, orad, rr)
            assert list(out[:n2]) == ref.gather(x, y, prm.gather_r2, skip, opos, prm)
            near = [o for o in range(m) if listed[o] and o != skip
                    and (x - opos[o, 0]) ** 2 + (y - opos[o, 1]) ** 2 < (rr + orad[o]) ** 2]
            assert touch == bool(near)
            kinds["touch"] += bool(near)
    _check_invariants(grid, opos, listed)
    assert min(kinds.values()) > 0, kinds
    # the lists' order is the slots' order: converting the lists gives the same cells
    conv = grid_from_lists(ref.head, ref.nxt, ref.ocell, opos)
    for c in range(n_cells):
        a, b = grid.start[c], grid.start[c + 1]
        ca, cb = conv["gstart"][c], conv["gstart"][c + 1]
        assert list(grid.sobj[a:b][grid.sx[a:b] != math.inf]) == list(conv["sobj"][ca:cb])


def test_compact_parks_the_objects_out_of_the_arena_and_keeps_the_others_order():
    prm = kernel_params(SimConfig())
    n_cells, m = prm.grid_w * prm.grid_w, 12
    grid = _kernel_grid(n_cells, m)
    opos = np.zeros((m, 2))
    opos[:, 0] = 500.0 + np.arange(m) % 3  # all in one cell
    opos[:, 1] = 500.0
    for o in range(m):
        _grid.grid_insert(o, opos, grid, prm)
    c = grid.ocell[0]
    before = list(grid.sobj[grid.start[c]:grid.start[c + 1]])
    assert before == list(range(m - 1, -1, -1))  # newest first
    for o in (3, 7, 8):
        _grid.grid_remove(o, grid)
    _grid.grid_compact(grid)
    assert list(grid.sobj[grid.start[c]:grid.start[c + 1]]) == [o for o in before if o not in (3, 7, 8)]
    assert sorted(grid.sobj[grid.start[n_cells]:]) == [3, 7, 8]
    assert all(grid.ocell[o] == n_cells for o in (3, 7, 8))
    listed = np.ones(m, bool)
    listed[[3, 7, 8]] = False
    _check_invariants(grid, opos, listed)
    _grid.grid_insert(7, opos, grid, prm)  # placed again: first in its cell
    assert grid.sobj[grid.start[c]] == 7
