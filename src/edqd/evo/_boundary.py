"""The generation boundary (authors-code §9): every robot's insert, then selection and variation in order.

The simulator records, per generation, who reached whom and, for mEDEA-fps, the sender's fitness at the
last contact: per receiver a list of senders in ascending id (``ptr``, ``sender``, ``fitness``: receiver i
heard ``sender[ptr[i]:ptr[i + 1]]``; see ``contacts_from_pairs``). Because a LocalMap changes
only at boundaries, "receiving a map" needs no copy: the receiver reads its senders' maps here, at its
own selection time (authors-code §8). This module turns that into the five treatments of authors-code §13:
one kernel per selection method (``select_random_map`` for EDQD-R, ``select_merged_map`` for EDQD-M1..M3,
``select_fps`` for mEDEA-fps), which ``Evolution`` chooses once from the treatment. They share the
helpers that load a child (``_load_child``) or restart a robot that received nothing (``_fresh_start``),
and read their switches from one ``EvoParams``.

Speed: the kernels compile without Numba's reference counting (``_nrt=False``), as the simulator's do
(``edqd.sim._loop``): with it, each merge paid an atomic increment and decrement per array it was passed,
about half of a merge of identical rows. So they allocate nothing (the caller passes the work arrays) and draw integers
with ``edqd._rng.draw_below``, the same numbers as ``rng.integers``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from edqd._hash import slot, table_shift
from edqd._rng import draw_below
from edqd.evo._variation import init_weights, vary
from edqd.maps import EMPTY, KernelRule, merge_cell, merge_row

# memory modes of the merged-map treatments (EvoParams.memory)
MEM_NONE = 0  # R, M1: the merged map is re-created empty at every reservoir clear
MEM_PERSISTENT = 1  # M2, M3: the merged map persists as the MemoryMap
MEM_PAPER_M3 = 2  # Q15 "paper": SelectMap = merge(received, LocalMap); LocalMap absorbs the received maps


class EvoParams(NamedTuple):
    """The switches and rates the selection kernels read, fixed once per run (``Evolution`` makes it).

    A NamedTuple of scalars, so that Numba passes it by value and the kernels read it by name.
    """

    # selection (authors-code §13; Q12, Q14, Q15)
    memory: int  # MEM_NONE, MEM_PERSISTENT or MEM_PAPER_M3
    m3_into_local: bool  # EDQD-M3: after selection the MemoryMap joins the LocalMap
    include_local: bool  # Q15 gEDQDIncludeLocalMapForSelectionMerge
    memory_requires_contact: bool  # Q14: a robot that heard nobody does not select from its MemoryMap
    fps_uniform: bool  # Q12: all senders' fitness 0 -> a uniform pick (else the lowest id)
    # merge rule (Q5), of the run's EliteRule
    merge_eps: float
    merge_tie_break: bool
    tie_mode: int
    # variation (authors-code §14; Q24, Q34)
    sigma_update_prob: float
    sigma_update_step: float
    sigma_min: float
    sigma_max: float
    bounds_mode: int
    # a robot that received nothing (authors-code §15; Q9, Q11, Q33)
    init_mode: int
    sigma_ref: float
    keep_sigma: bool
    stale_distance: bool


class Robots(NamedTuple):
    """The robots' state a boundary writes (the simulator's and the evolution's arrays, not copies)."""

    genome: np.ndarray  # (N, G) float64
    sigma: np.ndarray  # (N,) float64
    active: np.ndarray  # (N,) bool
    start: np.ndarray  # (N, 2): a robot that loads a genome starts its lifetime where it stands
    max_dist: np.ndarray  # (N,)
    birth: np.ndarray  # (N,) int64: the boundary iteration a genome was loaded at
    position: np.ndarray  # (N, 2) current positions


class Absorbed(NamedTuple):
    """What lets EDQD-M2's MemoryMap merges read only the cells they have not absorbed yet (``Evolution``).

    Under a merge rule that orders entries (``merge_eps`` = 0: fitness, then the tie-break), a merge leaves the
    target at least as good as the source in every cell, and a MemoryMap changes only by merges, so it only gets
    better. So once MemoryMap i has merged sender s's LocalMap at some selection, a cell of s not written since
    that selection began cannot win again: only the cells written since need the rule. In EDQD-M2 a LocalMap is
    written only by its robot's insert, one cell a generation at most, while its MemoryMap holds many entries the
    LocalMap lacks, so a whole-row merge walks many cells through the rule for nothing.

    ``epoch`` numbers the selections (this one's); ``log`` holds each LocalMap row's last L inserts with the epoch
    of each (an insert after selection e is logged at e); the table ``key`` (receiver * N + sender, -1 for a free
    slot) / ``last`` holds the epoch of each pair's last merge, ``count`` its records. A merge reads the sender's
    logged cells back to that epoch, or every cell if the log does not reach so far, or if the pair never merged.
    The result is the same bytes as merging every cell; ``use`` False merges every cell.

    Not for EDQD-M3: its MemoryMap joins the LocalMap at every selection, so the rows a pair merges share nearly
    every entry, and the whole-row merge's streaming pass (most cells decided from their bits) cost less than
    reading the cells written since, scattered (in 1000-generation runs; docs/performance.md).
    """

    use: bool
    epoch: int
    log: tuple  # (when (R, L) int64, cell (R, L) int64, inserts (R,) int64): ``Evolution.log``
    key: np.ndarray  # (P,) int64, P a power of two
    last: np.ndarray  # (P,) int64
    count: np.ndarray  # (1,) int64


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _pair_slot(key, table):
    """The slot of ``key`` in the pair table, or the free slot where it goes (linear probing)."""
    mask = table.shape[0] - 1
    h = slot(key, table_shift(table.shape[0]))
    while table[h] >= 0 and table[h] != key:
        h = (h + 1) & mask
    return h


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _merge_unabsorbed(dst, d, src, s, p, work, a, n_robots):
    """Row ``s`` of ``src`` into row ``d`` of ``dst`` (the MemoryMap), only the cells written since their last merge.

    See ``Absorbed``; records this merge in the pair table.
    """
    h = _pair_slot(d * n_robots + s, a.key)
    if a.key[h] < 0:  # never merged (since the table was last cleared): every cell
        _merge(dst, d, src, s, p, work)
        a.key[h] = d * n_robots + s
        a.count[0] += 1
    else:
        e0 = a.last[h]
        when, cell, writes = a.log
        n_log = when.shape[1]
        w = writes[s]
        k = w - 1
        while k >= 0 and k >= w - n_log and when[s, k % n_log] >= e0:
            k -= 1
        if k >= 0 and k < w - n_log:  # the log does not reach back to the last merge: every cell
            _merge(dst, d, src, s, p, work)
        else:
            nb = dst.fitness.shape[1]
            rule = _merge_rule(p)
            for q in range(k + 1, w):  # the cells written since, oldest first (a cell may come twice)
                c = cell[s, q % n_log]
                merge_cell(dst, d, src, s, (c // nb, c % nb), rule, None, 0)
    a.last[h] = a.epoch


@njit(cache=True, _nrt=False)
def _clear_row(f, r):
    for i in range(f.shape[1]):
        for j in range(f.shape[2]):
            f[r, i, j] = EMPTY


@njit(cache=True, _nrt=False)
def _has_entry(f, r):
    for i in range(f.shape[1]):
        for j in range(f.shape[2]):
            if f[r, i, j] != EMPTY:
                return True
    return False


@njit(cache=True, _nrt=False)
def select_filled_cell(fitness_row: np.ndarray, rng: np.random.Generator) -> tuple[int, int]:
    """Numba kernel: a cell drawn uniformly among the filled cells of one (B, B) map (authors-code §13.2).

    As the authors' code: i = trunc(U x B), then j = trunc(U x B), two ``rng.random()`` draws,
    repeated until the cell is filled (rejection sampling, uniform over filled cells). The map is
    scanned first, so an empty map returns (-1, -1) without drawing instead of looping forever.

    Args:
        fitness_row: (B, B) fitness of one map, e.g. ``maps.fitness[r]``.
        rng: a ``numpy.random.Generator``; advanced in place.

    Returns:
        (i, j), or (-1, -1) if no cell is filled.
    """
    n_bins = fitness_row.shape[0]
    filled = False
    for i in range(n_bins):
        for j in range(n_bins):
            if fitness_row[i, j] != EMPTY:
                filled = True
    if not filled:
        return -1, -1
    while True:
        i = min(int(rng.random() * n_bins), n_bins - 1)
        j = min(int(rng.random() * n_bins), n_bins - 1)
        if fitness_row[i, j] != EMPTY:
            return i, j


def contacts_from_pairs(n, pairs, fitness=None):
    """The contact lists of ``n`` robots from (sender, receiver) pairs; ``fitness`` {(receiver, sender): f}.

    The layout the selection kernels read (and ``edqd.sim.Swarm.contacts`` returns): (ptr, sender, fitness).
    For tests and hand-made boundaries.
    """
    pairs = sorted({(int(r), int(s)) for s, r in pairs})
    fitness = fitness or {}
    ptr = np.zeros(n + 1, np.int64)
    for r, _ in pairs:
        ptr[r + 1] += 1
    ptr = np.cumsum(ptr)
    sender = np.array([s for _, s in pairs], np.int64)
    fit = np.array([fitness.get((r, s), 0.0) for r, s in pairs], np.float32)
    return ptr, sender, fit


# ---------------------------------------------------------------------- shared by the selection kernels
@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _load_child(i, parent, parent_sigma, it, robots, rng_mut, p):
    """Robot i runs a mutated copy of ``parent`` from now on, active, its lifetime starting here (§14)."""
    r = robots
    r.sigma[i] = vary(parent, np.float64(parent_sigma), rng_mut, r.genome[i], p.sigma_update_prob,
                      p.sigma_update_step, p.sigma_min, p.sigma_max, p.bounds_mode)
    r.active[i] = True
    r.start[i, 0] = r.position[i, 0]
    r.start[i, 1] = r.position[i, 1]
    r.max_dist[i] = 0.0
    r.birth[i] = it


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _fresh_start(i, robots, rng_init, p):
    """Nothing to select: a fresh random genome, inactive until contacted (authors-code §15; Q9, Q11)."""
    r = robots
    if r.active[i]:
        init_weights(rng_init, r.genome.shape[1], r.genome[i], p.init_mode)
        if not p.keep_sigma:
            r.sigma[i] = p.sigma_ref
        if not p.stale_distance:
            r.max_dist[i] = 0.0
        r.active[i] = False


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _merge_rule(p):
    """The run's merge rule (§12) as ``edqd.maps``' kernels read it, from the switches in ``p``."""
    return KernelRule(p.merge_eps, p.merge_tie_break, p.tie_mode)


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _merge(dst, d, src, s, p, work):
    """Row ``s`` of the maps ``src`` (``edqd.maps.MapArrays``) into row ``d`` of ``dst``, by the run's merge rule (§12).

    ``edqd.maps.merge_row``, with the caller's ``work`` array (B * B uint64).
    """
    merge_row(dst, d, src, s, _merge_rule(p), work, None, 0)


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _merge_into_scratch(scratch, src, s, p, origin, tag, work):
    """Row ``s`` of ``src`` into the one-row ``scratch`` by the run's merge rule, genomes by reference.

    Records ``tag`` in ``origin`` for each cell taken instead of copying its genome (``merge_row``'s ``origin``).
    """
    merge_row(scratch, 0, src, s, _merge_rule(p), work, origin, tag)


# ---------------------------------------------------------------------- one kernel per selection method
# Each visits the robots in the boundary's shuffled ``order`` (authors-code §2; M3's choices depend on it,
# Q16); ``it`` is the boundary iteration, the birth date of every genome loaded; ``contacts`` is the ended
# generation's (ptr, sender, fitness); ``robots`` is written; rng_sel, rng_mut, rng_init are the
# selection, mutation and controller-init streams.
@njit(cache=True, _nrt=False)
def select_random_map(order, it, contacts, received, robots, rng_sel, rng_mut, rng_init, p):
    """EDQD-R (authors-code §13.3): one received map drawn uniformly, then one of its filled cells.

    ``received``: the maps receivers read (``edqd.maps.MapArrays``): the live LocalMaps (Q6), or a copy taken after
    this boundary's inserts.
    """
    ptr, sender, _ = contacts
    for k in range(order.shape[0]):
        i = order[k]
        ns = ptr[i + 1] - ptr[i]
        if ns == 0:
            _fresh_start(i, robots, rng_init, p)
            continue
        src = sender[ptr[i] + draw_below(rng_sel, ns)]
        ci, cj = select_filled_cell(received.fitness[src], rng_sel)
        if ci < 0:
            _fresh_start(i, robots, rng_init, p)
            continue
        _load_child(i, received.genome[src, ci, cj], received.sigma[src, ci, cj], it, robots, rng_mut, p)


@njit(cache=True, _nrt=False)
def select_merged_map(order, it, contacts, local, received, memory, scratch, robots, rng_sel, rng_mut, rng_init, p,
                      origin, work, absorbed):
    """EDQD-M1..M3 (authors-code §13.4-§13.6): one filled cell of the merge of every received map.

    The merge goes into the robot's MemoryMap where it persists (M2, M3: ``memory``); EDQD-M3's MemoryMap
    then joins the LocalMap after a selection. Otherwise (M1, and the paper's M3, which also merges the
    LocalMap in and then lets the LocalMap absorb the received maps, Q15) it goes into the one-row
    ``scratch``, cleared first, without genomes: each cell records which map it came from, and the one
    selected cell's genome is read from there. ``local``, ``received``, ``memory``, ``scratch``: ``MapArrays``
    each (``received`` as in ``select_random_map``); ``local`` and ``memory`` are written. ``origin`` ((B, B)
    int64) and ``work`` ((B * B,) uint64) are work arrays (this kernel allocates nothing: see module docstring).
    ``absorbed`` (``Absorbed``): a MemoryMap's merges read only the sender cells written since that pair's last
    merge; the pair table must have room for this selection's pairs.
    """
    a = absorbed
    n_robots = robots.genome.shape[0]
    ptr, sender, _ = contacts
    # origin: scratch cell -> the sender (0..ns-1) or the LocalMap (ns)
    for k in range(order.shape[0]):
        i = order[k]
        senders = sender[ptr[i]:ptr[i + 1]]  # ascending sender id, as the authors' lists are ordered
        ns = senders.shape[0]
        if p.memory == MEM_PERSISTENT:  # M2, M3: the MemoryMap accumulates
            if ns == 0 and (p.memory_requires_contact or not _has_entry(memory.fitness, i)):
                _fresh_start(i, robots, rng_init, p)
                continue
            for s in range(ns):
                if a.use:
                    _merge_unabsorbed(memory, i, received, senders[s], p, work, a, n_robots)
                else:
                    _merge(memory, i, received, senders[s], p, work)
            if p.include_local:
                _merge(memory, i, local, i, p, work)
            ci, cj = select_filled_cell(memory.fitness[i], rng_sel)
            if ci < 0:
                _fresh_start(i, robots, rng_init, p)
                continue
            _load_child(i, memory.genome[i, ci, cj], memory.sigma[i, ci, cj], it, robots, rng_mut, p)
            if p.m3_into_local:
                _merge(local, i, memory, i, p, work)
            continue
        if ns == 0:
            _fresh_start(i, robots, rng_init, p)
            continue
        _clear_row(scratch.fitness, 0)
        for s in range(ns):
            _merge_into_scratch(scratch, received, senders[s], p, origin, s, work)
        if p.include_local or p.memory == MEM_PAPER_M3:
            _merge_into_scratch(scratch, local, i, p, origin, ns, work)
        ci, cj = select_filled_cell(scratch.fitness[0], rng_sel)
        if ci >= 0:  # the parent is read before the LocalMap may change below
            tag = origin[ci, cj]
            parent = received.genome[senders[tag], ci, cj] if tag < ns else local.genome[i, ci, cj]
            _load_child(i, parent, scratch.sigma[0, ci, cj], it, robots, rng_mut, p)
        if p.memory == MEM_PAPER_M3:  # the LocalMap absorbs the received maps
            for s in range(ns):
                _merge(local, i, received, senders[s], p, work)
        if ci < 0:
            _fresh_start(i, robots, rng_init, p)


@njit(cache=True, inline="always")  # inlined: no call, no reference counting of its arrays
def _fps_pick(senders, fits, rng_sel, uniform):
    """The sender chosen fitness-proportionately (authors-code §13.7).

    The first whose running total reaches U x sum (float32 sums, as the authors'); all fitness 0 gives the
    lowest id, or with ``uniform`` (Q12) a uniform pick.
    """
    ns = senders.shape[0]
    total = np.float32(0.0)
    for s in range(ns):
        total += fits[s]
    if total == 0.0 and uniform:
        return senders[draw_below(rng_sel, ns)]
    target = rng_sel.random() * total
    run = np.float32(0.0)
    for s in range(ns):
        run += fits[s]
        if run >= target:
            return senders[s]
    return senders[ns - 1]


@njit(cache=True, _nrt=False)
def select_fps(order, it, contacts, genome_sent, sigma_sent, robots, rng_sel, rng_mut, rng_init, p):
    """mEDEA-fps (authors-code §13.7): a received genome chosen by the senders' fitness at the last contact.

    ``genome_sent``, ``sigma_sent``: what each robot ran in the generation that ended (what mEDEA
    broadcasts), copies, since ``robots`` is written in order.
    """
    ptr, sender, fit = contacts
    for k in range(order.shape[0]):
        i = order[k]
        a, b = ptr[i], ptr[i + 1]
        if b == a:
            _fresh_start(i, robots, rng_init, p)
            continue
        pick = _fps_pick(sender[a:b], fit[a:b], rng_sel, p.fps_uniform)
        _load_child(i, genome_sent[pick], sigma_sent[pick], it, robots, rng_mut, p)
