"""Where an iteration's time goes: the simulator's kernels timed one by one, one core.

``Swarm.step`` is one fused Numba loop (``_kernels.run_iterations``) over five kernels per iteration. This
script runs a copy of that loop, compiled here, that reads the process CPU clock (libc ``clock()``, 1 us
ticks, called from the compiled code: no Python call per kernel) around each of the five:

    token_step       respawn of the tokens collected in the previous iteration (place_token: grid query)
    shuffle_order    the robots' update order
    agent_step       token collection from the ground readings
    controller_step  radio (contacts from the rays), distance from the start, the 63-input network, fitness
    moves            per robot in order: motion, collisions (grid query), grid update, its rays (grid query
                     and ray casts) and ground sensor

It checks that this loop ends in the same state as ``Swarm.step`` (so it times the same work), and reports
the clock's own cost per reading (subtracted). The kernels fuse the finer phases (``moves`` does motion,
collisions and rays robot by robot), so those are estimated, not measured in place: every ``--sample``-th
iteration, on copies of the state (nothing the run reads is changed), the loop also times

    ~grid query      ``gather`` of every robot's ray neighbourhood
    ~rays            ``refresh_sensors`` of every robot (its grid query, then its 12 rays and ground sensor)
    ~network         ``perceptron`` of every robot (controller_step less this: radio and distance)

For a finer split inside the fused kernels use ``python benchmarks/perf_kernels.py``: Linux perf's samples
attributed to Numba's compiled functions (``perf report`` alone sees only anonymous JIT addresses). The world is
``_workloads.scaled_config(--robots)``.
Run: ``python benchmarks/phases.py [--workload random|evolved-m3|evolved-medea] [--robots 200] [--lifetime 800]
[--generations 2]``; an evolved workload continues the swarm of a short run's final state with its genomes fixed
(``_workloads.evolved_state``, made once and cached).
"""

from __future__ import annotations

import argparse
import ctypes
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _workloads
from _workloads import scaled_config, state_checksum

from edqd.sim import Swarm
from edqd.sim import _kernels as K

PHASES = ("token_step", "shuffle_order", "agent_step", "controller_step", "moves")
ESTIMATES = ("~grid query", "~rays", "~network")

_libc = ctypes.CDLL(None)
_clock = _libc.clock  # process CPU time in us (CLOCKS_PER_SEC = 1e6 on Linux)
_clock.restype = ctypes.c_long
_clock.argtypes = []


@njit  # not cached: it calls a ctypes function
def _clock_cost(n):
    t0 = _clock()
    s = 0
    for _ in range(n):
        s += _clock()
    return (_clock() - t0) / (n + 1), s


@njit(_nrt=False)  # as the kernels: no reference counting (it would add atomic operations to every helper call)
def _timed_iterations(n_iter, sample, acc, est, sensors2, scratch2, rng_order, rng_tokens, order, obj, motion, ctl,
                      sensors, tk, contacts, grid, sens, prm, scratch):
    """_kernels.run_iterations with a clock reading between its kernels (acc: us per phase; est: the estimates).

    Returns (iterations run, records needed), as run_iterations does: it stops early when the contact table
    must grow (not timed: the caller grows it and goes on). ``sensors2``/``scratch2`` are copies the estimates
    write to, so that the run never sees them.
    """
    n = prm.n_robots
    opos, cand = obj.opos, scratch.cand
    sdist, stype, sid, ground = sensors
    for it in range(n_iter):
        need = K.contact_need(opos, ctl.active, stype, contacts.ccount, grid, prm, cand)
        if K.CONTACT_ROOM * need > contacts.ckey.shape[0]:
            return it, need
        if it % sample == 0:  # the finer phases, on copies: the run never sees them
            for i in range(n):  # element by element: a whole-array copy may allocate, which needs the NRT
                sensors2.ground[i] = ground[i]
                for k in range(sdist.shape[1]):
                    sensors2.sdist[i, k] = sdist[i, k]
                    sensors2.sid[i, k] = sid[i, k]
                    sensors2.stype[i, k] = stype[i, k]
            t0 = _clock()
            for i in range(n):
                K.gather(opos[i, 0], opos[i, 1], prm.gather_r2, i, grid, prm, scratch2.cand)
            t1 = _clock()
            for i in range(n):
                K.refresh_sensors(i, obj, motion.heading, grid, sens, prm, sensors2, scratch2)
            t2 = _clock()
            s = 0.0
            for i in range(n):
                v, r = K.perceptron(i, ctl.genome, sensors, tk.tgroup, prm)
                s += v + r
            t3 = _clock()
            est[0] += t1 - t0
            est[1] += t2 - t1
            est[2] += t3 - t2
            est[3] += 1 + s * 0.0
        t0 = _clock()
        K.token_step(rng_tokens, opos, tk, grid, prm, cand)
        t1 = _clock()
        K.shuffle_order(rng_order, order)
        t2 = _clock()
        K.agent_step(order, ground, ctl.tokens, tk, grid, prm)
        t3 = _clock()
        K.controller_step(False, opos, ctl, motion, sensors, tk.tgroup, contacts, grid, prm, cand)
        t4 = _clock()
        K.moves(order, obj, motion, grid, sens, prm, sensors, scratch)
        t5 = _clock()
        acc[0] += t1 - t0
        acc[1] += t2 - t1
        acc[2] += t3 - t2
        acc[3] += t4 - t3
        acc[4] += t5 - t4
    return n_iter, 0


class Timer:
    """Swarm.step's work through _timed_iterations, accumulating the phases' CPU time over calls."""

    def __init__(self, sw: Swarm, sample: int) -> None:
        """Scratch copies of the swarm's arrays for the estimates, and the accumulators."""
        st = sw.state
        self.sw, self.sample = sw, sample
        self.acc = np.zeros(len(PHASES))
        self.est = np.zeros(len(ESTIMATES) + 1)  # the last: how many samples
        self.sensors2 = K.Sensors(st.sdist.copy(), st.stype.copy(), st.sid.copy(), st.ground.copy())
        self.iterations = 0

    def __call__(self, sw: Swarm, n_iter: int) -> None:
        """Run ``n_iter`` iterations of ``sw`` through the timed loop (growing the contact table as Swarm.step)."""
        st = sw.state
        scratch2 = K.Scratch(*(a.copy() for a in sw.scratch()))
        done = 0
        while done < n_iter:
            k, need = _timed_iterations(
                n_iter - done, self.sample, self.acc, self.est, self.sensors2, scratch2, sw.rng_order, sw.rng_tokens,
                st.order, sw.objects(), sw.motion(), sw.controllers(), sw.sensors(), sw.tokens(), sw.contact_table(),
                sw.grid(), sw.sens, sw.prm, sw.scratch())
            done += k
            if done < n_iter:
                st.ckey, st.cfit = K.grow_contacts(st.ckey, st.cfit, need)
        sw.iteration += n_iter
        self.iterations += n_iter


def lifetime(sw: Swarm, n: int, step) -> None:
    """One lifetime without evolution, its ordinary iterations by ``step(sw, k)``.

    The boundary iteration's two halves come first, with nothing between.
    """
    if sw.iteration == 0:
        step(sw, n)
    else:
        sw.boundary_collect()
        sw.boundary_move()
        step(sw, n - 1)


def main() -> None:
    """Time the phases of random-controller lifetimes and print the table per phase."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workload", default="random", choices=["random", *_workloads.TREATMENTS],
                    help="random controllers, or the swarm at the end of a short run (its genomes then fixed)")
    ap.add_argument("--evo-generations", type=int, default=100, help="length of the run an evolved state ends")
    ap.add_argument("--robots", type=int, default=200)
    ap.add_argument("--lifetime", type=int, default=800)
    ap.add_argument("--generations", type=int, default=2)
    ap.add_argument("--sample", type=int, default=10, help="estimate the finer phases every this many iterations")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    cfg = scaled_config(a.robots)
    if a.workload == "random":
        def swarm() -> Swarm:
            return _workloads.random_swarm(cfg, a.seed)
    else:  # an evolved swarm moves, collides and collects otherwise than random controllers
        from edqd.run import Run, load_state

        state = _workloads.evolved_state(_workloads.TREATMENTS[a.workload], a.evo_generations, a.lifetime, a.robots)

        def swarm() -> Swarm:
            r = Run(_workloads.scaled_run_config(a.robots, a.lifetime, a.evo_generations),
                    _workloads.TREATMENTS[a.workload], 0)
            load_state(r, state)
            return r.swarm

    # warm-up (compile), and the check that the timed loop is the fused one
    ref, split = swarm(), swarm()
    warm = Timer(split, 2)
    for _ in range(2):
        lifetime(ref, 5, lambda s, k: s.step(k))
        lifetime(split, 5, warm)
    if state_checksum(ref.state) != state_checksum(split.state):
        sys.exit("phases: the timed loop does not reproduce Swarm.step; this script is out of date")
    per_read, _ = _clock_cost(100_000)  # us per clock() reading

    # the fused loop, for the total
    sw = swarm()
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(a.generations):
        lifetime(sw, a.lifetime, lambda s, k: s.step(k))
    fused_w, fused_c = time.perf_counter() - w0, time.process_time() - c0
    fused_sum = state_checksum(sw.state)

    sw = swarm()
    timer = Timer(sw, a.sample)
    c0 = time.process_time()
    for _ in range(a.generations):
        lifetime(sw, a.lifetime, timer)
    timed_c = time.process_time() - c0
    if state_checksum(sw.state) != fused_sum:
        sys.exit("phases: the timed loop ended in another state than the fused one")

    steps = a.robots * a.lifetime * a.generations
    n_iter = timer.iterations
    net = {p: max(timer.acc[k] / n_iter - per_read, 0.0) for k, p in enumerate(PHASES)}  # us per iteration
    total = sum(net.values())
    print(f"{a.workload}: {a.robots} robots, arena radius {cfg.arena_radius:.1f}, {cfg.n_tokens} tokens, "
          f"{a.generations} x {a.lifetime} iterations; fused loop: {fused_w / steps * 1e9:.1f} ns/robot-step wall, "
          f"{fused_c / steps * 1e9:.1f} cpu; the timed loop {timed_c / steps * 1e9:.1f} cpu (estimates included)")
    print(f"process CPU time per phase (clock() reading: {per_read:.2f} us, subtracted once per phase)")
    print(f"{'phase':<16} {'us/iteration':>12} {'ns/robot-step':>14} {'share':>6}")
    for p in PHASES:
        print(f"{p:<16} {net[p]:>12.2f} {net[p] / a.robots * 1e3:>14.1f} {net[p] / total:>6.1%}")
    print(f"{'sum':<16} {total:>12.2f} {total / a.robots * 1e3:>14.1f}")
    n_s = int(timer.est[-1])
    print(f"estimates on copies of the state, every {a.sample}th iteration ({n_s} samples); share of the sum:")
    for k, name in enumerate(ESTIMATES):
        per = max(timer.est[k] / max(n_s, 1) - per_read, 0.0)
        print(f"{name:<16} {per:>12.2f} {per / a.robots * 1e3:>14.1f} {per / total:>6.1%}")


if __name__ == "__main__":
    main()
