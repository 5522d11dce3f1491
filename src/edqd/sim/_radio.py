"""The radio (authors-code §8): who heard whom in this generation, and at what fitness.

The kernels record the contacts (``controller_step`` calls ``add_contact``); selection reads them at a
boundary as per-receiver lists (``contact_lists``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numba import njit

from edqd._hash import slot as _slot
from edqd._hash import table_shift as _table_shift
from edqd.sim._grid import gather
from edqd.sim._sensing import HIT_ROBOT

if TYPE_CHECKING:
    from edqd.sim._config import SimConfig


class Contacts(NamedTuple):
    """This generation's radio contacts (see the comment above ``CONTACT_ROOM``); rebuilt when the table grows."""

    ckey: np.ndarray  # (C,) int64
    cfit: np.ndarray  # (C,) float32
    ccount: np.ndarray  # (1,) int64


# Who reached whom in this generation: one open-addressing hash table keyed by (receiver, sender), each slot
# holding the sender's fitness at the last contact. A robot hears few others per lifetime, so the table grows
# with the contacts, not with n^2 (an n x n matrix was 125 MB at 5000 robots, and its writes scattered), and
# a contact costs one or two probes of a small table, not a walk along the receiver's list.
CONTACT_ROOM = 4  # slots per record the table keeps at least (load <= 1/4: short probe runs; load 1/2 made a
                  # contact dearer, docs/performance.md)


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
def add_contact(key, f, ckey, cfit, ccount, shift):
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
        add_contact(receiver[m] * n_robots + sender[m], fitness[m], ckey, cfit, ccount, shift)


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


class ContactBook:
    """The methods of ``Swarm`` that read and restore this generation's contacts (selection's and checkpoints')."""

    config: SimConfig
    state: Any  # SimState

    def contacts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """This generation's contacts as (ptr, sender, fitness): receiver i heard ``sender[ptr[i]:ptr[i+1]]``.

        Senders ascend (the authors' order, authors-code §8); ``fitness`` (float32) is each sender's fitness
        at its last contact with that receiver. What evolution's selection reads at a boundary.
        """
        st = self.state
        return contact_lists(st.ckey, st.cfit, self.config.n_robots)

    def clear_contacts(self) -> None:
        """Forget the contacts: selection has read them (the next generation starts with none)."""
        self.state.ckey[:] = -1
        self.state.cfit[:] = 0.0
        self.state.ccount[0] = 0

    def contact_matrix(self) -> tuple[np.ndarray, np.ndarray]:
        """The contacts as dense matrices, for tests and small swarms.

        Returns (reached [sender, receiver] bool, fitness [receiver, sender] float32).
        """
        n = self.config.n_robots
        ptr, sender, fit = self.contacts()
        reached = np.zeros((n, n), bool)
        fitness = np.zeros((n, n), np.float32)
        receiver = np.repeat(np.arange(n), np.diff(ptr))
        reached[sender, receiver] = True
        fitness[receiver, sender] = fit
        return reached, fitness

    def contact_state(self) -> dict[str, np.ndarray]:
        """The contacts in a canonical form for checkpoints: (receiver, sender, fitness) rows, sorted.

        The pool's internal order depends on when each record was added, and does not matter (selection
        reads the lists in sender order); this form does not depend on it, so a resumed run saves the same
        bytes as an uninterrupted one.
        """
        ptr, sender, fit = self.contacts()
        receiver = np.repeat(np.arange(self.config.n_robots), np.diff(ptr))
        return {"receiver": receiver, "sender": sender, "fitness": fit}

    def load_contact_state(self, d: dict[str, np.ndarray]) -> None:
        """Restore the contacts saved by ``contact_state``."""
        st = self.state
        m = len(d["sender"])
        if CONTACT_ROOM * m > len(st.ckey):
            st.ckey, st.cfit = grow_contacts(st.ckey, st.cfit, m)
        self.clear_contacts()
        insert_contacts(np.asarray(d["receiver"], np.int64), np.asarray(d["sender"], np.int64),
                          np.asarray(d["fitness"], np.float32), self.config.n_robots, st.ckey, st.cfit, st.ccount)
