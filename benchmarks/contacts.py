"""The radio's bookkeeping alone: three ways to record a generation's contacts, timed on the same events.

Every ordinary iteration each active robot "sends" to the robots its rays hit first (authors-code §8), and
the simulator records (receiver, sender, the sender's fitness), one record per distinct pair, the fitness
of the last contact kept. The whole-simulator A/B (``ab.py``) cannot resolve a cost of a few percent on a
shared machine; this script can. It records the contact events of real lifetimes (continued from the
final state of a short EDQD-M3 run, or random controllers), then replays the same event stream, in the
same order, through

    matrix   two n x n arrays, ``contact[sender, receiver]`` and ``contact_fit[receiver, sender]`` (the
             simulator before the contact lists; memory grows with n^2)
    lists    per-receiver linked lists in a pool, a found record moved to the front (the next form)
    table    the open-addressing hash table of ``sim._kernels`` (today's form: ``_add_contact``)

alternating the three in each round (the order rotating), and prints per form the median and min-max over
the rounds of ns per event and ns per robot-step (events / robot-steps of the recorded lifetimes), and
checks that all three end with the same contacts.
Run: ``python benchmarks/contacts.py [--workload evolved-m3|random] [--rounds 7] [--lifetimes 3]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _workloads as workloads

from edqd.sim import HIT_ROBOT
from edqd.sim import _kernels as kernels


def record_events(workload: str, lifetimes: int, lifetime: int) -> tuple[np.ndarray, np.ndarray, int, int]:
    """(events (E, 3) receiver, sender, step; fitness (E,) float32; robot-steps; n) of ``lifetimes`` lifetimes."""
    if workload == "random":
        from edqd.sim import SimConfig

        sw = workloads.random_swarm(SimConfig(), 0)
        advance = None
    else:
        from edqd.run import Run, load_state

        r = Run(workloads.scaled_run_config(workloads.PAPER_ROBOTS, lifetime, 100), workloads.TREATMENTS[workload], 0)
        load_state(r, workloads.evolved_state(workloads.TREATMENTS[workload], 100, lifetime))
        sw = r.swarm
        advance = r.boundary
    n = sw.config.n_robots
    ev: list[np.ndarray] = []
    fit: list[np.ndarray] = []
    steps = 0
    step = 0
    for g in range(lifetimes):
        if advance is not None:
            m = advance()
        else:
            m = lifetime if g == 0 else lifetime - 1
            if g:
                sw.boundary_collect()
                sw.boundary_move()
        for _ in range(m):
            st = sw.state
            sender, ray = np.nonzero((st.stype == HIT_ROBOT) & st.active[:, None])
            # the kernel's order: senders ascending, each sender's rays ascending
            ev.append(np.stack([st.sid[sender, ray].astype(np.int64), sender, np.full(len(sender), step)], 1))
            fit.append(st.fitness[sender].astype(np.float32))
            sw.step(1)
            step += 1
        steps += m * n
        sw.clear_contacts()
    return np.concatenate(ev), np.concatenate(fit), steps, n


# Each replay writes into arrays allocated once by the caller and cleared here (as the simulator clears its
# contacts at each boundary), and compiles as the kernels do, without reference counting (_nrt=False).
@njit(cache=True, _nrt=False)
def replay_matrix(ev, fit, n, contact, contact_fit):
    """The n x n form (before the lists): a flag and a fitness per (receiver, sender) pair."""
    contact[:] = False
    contact_fit[:] = 0.0
    for e in range(ev.shape[0]):
        r = ev[e, 0]
        s = ev[e, 1]
        contact[s, r] = True
        contact_fit[r, s] = fit[e]
    return 0


@njit(cache=True, _nrt=False)
def replay_lists(ev, fit, n, chead, cnext, csend, cfit):
    """The linked lists per receiver (the form before the table): a walk of the list per event."""
    chead[:] = -1
    count = 0
    for e in range(ev.shape[0]):
        r = ev[e, 0]
        s = ev[e, 1]
        c = chead[r]
        prev = -1
        found = False
        while c >= 0:
            if csend[c] == s:
                cfit[c] = fit[e]
                if prev >= 0:
                    cnext[prev] = cnext[c]
                    cnext[c] = chead[r]
                    chead[r] = c
                found = True
                break
            prev = c
            c = cnext[c]
        if not found:
            csend[count] = s
            cfit[count] = fit[e]
            cnext[count] = chead[r]
            chead[r] = count
            count += 1
    return count


@njit(cache=True, _nrt=False)
def replay_table(ev, fit, n, ckey, cfit, ccount):
    """As the kernels: the growth check per iteration, the step's events as the bound (``contact_need``).

    Returns -1 if the table would have had to grow (the caller sizes it as the simulator would have grown it).
    """
    ckey[:] = -1
    cfit[:] = 0.0
    ccount[0] = 0
    shift = kernels._table_shift(ckey.shape[0])
    e = 0
    while e < ev.shape[0]:
        end = e
        while end < ev.shape[0] and ev[end, 2] == ev[e, 2]:
            end += 1
        if kernels.CONTACT_ROOM * (ccount[0] + end - e) > ckey.shape[0]:
            return -1
        for m in range(e, end):
            kernels._add_contact(ev[m, 0] * n + ev[m, 1], fit[m], ckey, cfit, ccount, shift)
        e = end
    return ccount[0]


def _pairs_matrix(out: tuple, n: int) -> dict:
    contact, contact_fit = out[:2]
    s, r = np.nonzero(contact)
    return {(int(a), int(b)): float(contact_fit[a, b]) for a, b in zip(r, s, strict=True)}


def _pairs_lists(out: tuple, n: int) -> dict:
    chead, cnext, csend, cfit = out[:4]
    d = {}
    for r in range(n):
        c = chead[r]
        while c >= 0:
            d[r, int(csend[c])] = float(cfit[c])
            c = cnext[c]
    return d


def _pairs_table(out: tuple, n: int) -> dict:
    ckey, cfit = out[:2]
    used = np.flatnonzero(ckey >= 0)
    return {(int(k // n), int(k % n)): float(cfit[u]) for k, u in zip(ckey[used], used, strict=True)}


def main() -> None:
    """Record the events once, then replay them through the three forms in alternating rounds."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workload", default="evolved-m3", choices=["random", *workloads.TREATMENTS])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--lifetimes", type=int, default=3)
    ap.add_argument("--lifetime", type=int, default=800)
    a = ap.parse_args()
    ev, fit, steps, n = record_events(a.workload, a.lifetimes, a.lifetime)
    # one generation's events per replay, as the simulator clears the contacts at each boundary
    # one generation's events per replay, as the simulator clears the contacts at each boundary
    gens = [np.ascontiguousarray(ev[idx]) for idx in np.array_split(np.arange(len(ev)), a.lifetimes)]
    fits = [np.ascontiguousarray(fit[idx]) for idx in np.array_split(np.arange(len(ev)), a.lifetimes)]
    # the table the simulator grows to: room for a generation's records and a step's events
    records = max(len(np.unique(g[:, 0] * n + g[:, 1])) for g in gens)
    per_step = max(int(np.bincount(g[:, 2] - g[0, 2]).max()) for g in gens)
    cap0 = 1 << max(6, int(kernels.CONTACT_ROOM * (records + per_step) - 1).bit_length())
    big = max(len(g) for g in gens) + 1
    arrays = {
        "matrix": (np.zeros((n, n), np.bool_), np.zeros((n, n), np.float32)),
        "lists": (np.full(n, -1, np.int64), np.full(big, -1, np.int64), np.full(big, -1, np.int64),
                  np.zeros(big, np.float32)),
        "table": (np.full(cap0, -1, np.int64), np.zeros(cap0, np.float32), np.zeros(1, np.int64)),
    }
    forms = {
        "matrix": (lambda e, f: replay_matrix(e, f, n, *arrays["matrix"]), _pairs_matrix),
        "lists": (lambda e, f: replay_lists(e, f, n, *arrays["lists"]), _pairs_lists),
        "table": (lambda e, f: replay_table(e, f, n, *arrays["table"]), _pairs_table),
    }
    ref = None
    for name, (fn, pairs) in forms.items():  # compile, and check they agree
        if fn(gens[0], fits[0]) < 0:
            raise SystemExit("the table would have had to grow: the replay does not grow it")
        got = pairs(arrays[name], n)
        ref = got if ref is None else ref
        print(f"{name}: {len(got)} records in the first generation, same as matrix: {got == ref}")
    names = list(forms)
    cost: dict[str, list[float]] = {k: [] for k in names}
    for rnd in range(a.rounds):
        for name in names[rnd % 3:] + names[:rnd % 3]:
            fn = forms[name][0]
            t0 = time.process_time()
            for e, f in zip(gens, fits, strict=True):
                fn(e, f)
            cost[name].append(time.process_time() - t0)
    print(f"\n{a.workload}: {len(ev)} contact events over {steps} robot-steps ({len(ev) / steps:.2f} per robot-step), "
          f"{a.rounds} rounds, process CPU time")
    print(f"{'form':8} {'ns/event: median [min-max]':30} {'ns/robot-step: median':22} {'vs matrix':>9}")
    base = statistics.median(cost["matrix"])
    for name in names:
        c = cost[name]
        med = statistics.median(c)
        print(f"{name:8} {med / len(ev) * 1e9:8.2f} [{min(c) / len(ev) * 1e9:.2f}-{max(c) / len(ev) * 1e9:.2f}]"
              f"{'':13} {med / steps * 1e9:8.2f}{'':14} {med / base:9.2f}")


if __name__ == "__main__":
    main()
