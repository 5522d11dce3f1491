"""The generation boundary (authors-code §9): every robot's insert, then selection and variation in order.

The simulator records, per generation, who reached whom and, for mEDEA-fps, the sender's fitness at the
last contact: per receiver a list of senders in ascending id (``ptr``, ``sender``, ``fitness``: receiver i
heard ``sender[ptr[i]:ptr[i + 1]]``; see ``contacts_from_pairs``). Because a LocalMap changes
only at boundaries, "receiving a map" needs no copy: the receiver reads its senders' maps here, at its
own selection time (authors-code §8). This module turns that into the five treatments of authors-code §13.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from edqd.evo._config import METHOD_FPS, METHOD_RANDOM_MAP
from edqd.evo._variation import init_weights, vary
from edqd.maps import EMPTY, merge_row

# memory modes of the EDQD treatments
MEM_NONE = 0  # R, M1: the merged map is re-created empty at every reservoir clear
MEM_PERSISTENT = 1  # M2, M3: the merged map persists as the MemoryMap
MEM_PAPER_M3 = 2  # Q15 "paper": SelectMap = merge(received, LocalMap); LocalMap absorbs the received maps

# indices into the integer option vector of ``select_all``
O_METHOD, O_MEMORY, O_M3_INTO_LOCAL, O_INCLUDE_LOCAL, O_REQUIRES_CONTACT = range(5)
O_FPS_UNIFORM, O_KEEP_SIGMA, O_STALE_DIST, O_BOUNDS, O_INIT, O_TIE, O_MERGE_TIE = range(5, 12)
N_OPTIONS = 12
# indices into the float option vector
X_MERGE_EPS, X_SIGMA_REF, X_PROB, X_STEP, X_SMIN, X_SMAX = range(6)
N_XOPTIONS = 6


@njit(cache=True)
def _clear_row(f, r):
    for i in range(f.shape[1]):
        for j in range(f.shape[2]):
            f[r, i, j] = EMPTY


@njit(cache=True)
def _has_entry(f, r):
    for i in range(f.shape[1]):
        for j in range(f.shape[2]):
            if f[r, i, j] != EMPTY:
                return True
    return False


@njit(cache=True)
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

    The layout ``select_all`` reads (and ``edqd.sim.Swarm.contacts`` returns): (ptr, sender, fitness).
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


@njit(cache=True)
def select_all(order, it, cptr, csender, cfit, genome_prev, sigma_prev, L, R, M, S, genome, sigma, active, start,
               pos, max_dist, birth, rng_sel, rng_mut, rng_init, opt, xopt):
    """Selection, variation and (in)activation of every robot, one at a time in the update order.

    Args:
        order: (N,) the boundary's shuffled order (authors-code §2); M3's choices depend on it (Q16).
        it: the boundary iteration, the birth date of every genome loaded here.
        cptr, csender, cfit: the contacts of the generation that ended: receiver i heard
            ``csender[cptr[i]:cptr[i + 1]]`` (ascending ids), each with its fitness (float32) at the
            last contact.
        genome_prev, sigma_prev: what each robot ran in the generation that ended (mEDEA sends these).
        L: the LocalMaps, six arrays in FIELDS order; M3 writes them.
        R: the maps the receivers read: ``L`` itself when received maps are live (Q6), else a copy
            taken before this boundary's inserts.
        M: the MemoryMaps (M2, M3), six arrays; S: a one-row scratch map (the merged map of M1).
        genome, sigma, active, start, max_dist, birth: the robots' state; written.
        pos: (N, 2) current positions (the new start of a robot that loads a genome).
        rng_sel, rng_mut, rng_init: the selection, mutation and controller-init streams.
        opt, xopt: integer and float options (O_*, X_* indices).
    """
    n = order.shape[0]
    g = genome.shape[1]
    method = opt[O_METHOD]
    memory = opt[O_MEMORY]
    eps = xopt[X_MERGE_EPS]
    tie = opt[O_TIE]
    mtie = opt[O_MERGE_TIE] != 0
    parent = np.empty(g)
    for k in range(n):
        i = order[k]
        a = cptr[i]
        ns = cptr[i + 1] - a
        senders = csender[a:a + ns]  # ascending sender id, as the authors' lists are ordered
        fits = cfit[a:a + ns]
        ok = False
        psig = 0.0
        if method == METHOD_FPS:
            if ns > 0:
                total = np.float32(0.0)
                for s in range(ns):
                    total += fits[s]
                if total == 0.0 and opt[O_FPS_UNIFORM] != 0:
                    pick = senders[rng_sel.integers(0, ns)]
                else:  # authors-code §13.7: the first sender whose running total reaches U x sum
                    target = rng_sel.random() * total
                    run = np.float32(0.0)
                    pick = senders[ns - 1]
                    for s in range(ns):
                        run += fits[s]
                        if run >= target:
                            pick = senders[s]
                            break
                parent[:] = genome_prev[pick]
                psig = sigma_prev[pick]
                ok = True
        else:
            use_memory = memory == MEM_PERSISTENT and ns == 0 and opt[O_REQUIRES_CONTACT] == 0 and _has_entry(M[0], i)
            if ns > 0 or use_memory:
                if method == METHOD_RANDOM_MAP:  # EDQD-R: one received map, then one of its filled cells
                    src = senders[rng_sel.integers(0, ns)]
                    ci, cj = select_filled_cell(R[0][src], rng_sel)
                    if ci >= 0:
                        parent[:] = R[2][src, ci, cj]
                        psig = R[3][src, ci, cj]
                        ok = True
                else:
                    if memory == MEM_PERSISTENT:  # M2, M3: the MemoryMap accumulates
                        T = M
                        t = i
                    else:  # M1 (and the paper's M3): a fresh merged map
                        T = S
                        t = 0
                        _clear_row(S[0], 0)
                    for s in range(ns):
                        merge_row(T[0], T[1], T[2], T[3], T[4], T[5], t, R[0], R[1], R[2], R[3], R[4], R[5],
                                  senders[s], eps, mtie, tie)
                    if opt[O_INCLUDE_LOCAL] != 0 or memory == MEM_PAPER_M3:
                        merge_row(T[0], T[1], T[2], T[3], T[4], T[5], t, L[0], L[1], L[2], L[3], L[4], L[5], i,
                                  eps, mtie, tie)
                    ci, cj = select_filled_cell(T[0][t], rng_sel)
                    if ci >= 0:
                        parent[:] = T[2][t, ci, cj]
                        psig = T[3][t, ci, cj]
                        ok = True
                    if memory == MEM_PAPER_M3:  # the LocalMap absorbs the received maps
                        for s in range(ns):
                            merge_row(L[0], L[1], L[2], L[3], L[4], L[5], i, R[0], R[1], R[2], R[3], R[4], R[5],
                                      senders[s], eps, mtie, tie)
        if ok:
            sigma[i] = vary(parent, psig, rng_mut, genome[i], xopt[X_PROB], xopt[X_STEP], xopt[X_SMIN],
                            xopt[X_SMAX], opt[O_BOUNDS])
            active[i] = True
            start[i, 0] = pos[i, 0]
            start[i, 1] = pos[i, 1]
            max_dist[i] = 0.0
            birth[i] = it
            if opt[O_M3_INTO_LOCAL] != 0:  # EDQD-M3: after selection the MemoryMap joins the LocalMap
                merge_row(L[0], L[1], L[2], L[3], L[4], L[5], i, M[0], M[1], M[2], M[3], M[4], M[5], i, eps,
                          mtie, tie)
        elif active[i]:  # nothing received: a fresh random genome, inactive until contacted (authors-code §15)
            init_weights(rng_init, g, genome[i], opt[O_INIT])
            if opt[O_KEEP_SIGMA] == 0:
                sigma[i] = xopt[X_SIGMA_REF]
            if opt[O_STALE_DIST] == 0:
                max_dist[i] = 0.0
            active[i] = False
