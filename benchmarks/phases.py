"""Where an iteration's time goes: the simulator's real loop, timed phase by phase, one core.

``Swarm.step`` is one fused Numba loop (``edqd.sim._loop.run_iterations``) over the kernels of an iteration. This
script times that loop itself: it takes ``run_iterations``' own source and inserts a reading of the process CPU
clock (libc ``clock()``, 1 us ticks, called from the compiled code: no Python call per kernel) after each
statement of its iteration, and compiles that here. Each statement that calls a kernel starts a phase named for
it; a statement without a call (the contact table's test) joins the phase before it. Today's loop gives

    contact_need     the bound on the contacts the controllers may add (and the test whether the table must grow)
    token_step       respawn of the tokens collected in the previous iteration (place_token: grid query)
    shuffle_order    the robots' update order
    agent_step       token collection from the ground readings
    controller_step  radio (contacts from the rays), distance from the start, the 63-input network, fitness
    moves            per robot in order: motion, collisions (grid query), grid update, its rays (grid query
                     and ray casts) and ground sensor

A change to the loop is timed as it is, with no copy to update; the real loop itself runs no clock (the
production kernels are not touched). The script checks that the timed loop ends in the same state as
``Swarm.step`` (so it times the same work), and reports the clock's own cost per reading (subtracted). The
kernels fuse the finer phases (``moves`` does motion, collisions and rays robot by robot), so those are
estimated, not measured in place: before every ``--sample``-th iteration, on copies of the state (nothing the
run reads is changed), it also times

    ~grid query      ``gather`` of every robot's ray neighbourhood
    ~rays            ``refresh_sensors`` of every robot (its grid query, then its 12 rays and ground sensor)
    ~network         ``perceptron`` of every robot (controller_step less this: radio and distance)

For a finer split inside the fused kernels, Linux ``perf`` with Numba's symbols was used
(``benchmarks/perf_kernels.py``, removed: see README.md). The world is ``_workloads.scaled_config(--robots)``.
Run: ``python benchmarks/phases.py [--workload random|evolved-m3|evolved-medea] [--robots 200] [--lifetime 800]
[--generations 2]``; an evolved workload continues the swarm of a short run's final state with its genomes fixed
(``_workloads.evolved_state``, made once and cached).
"""

from __future__ import annotations

import argparse
import ast
import ctypes
import inspect
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _workloads
from _workloads import scaled_config, state_checksum

from edqd.sim import Swarm, _loop
from edqd.sim._controller import perceptron
from edqd.sim._grid import gather
from edqd.sim._radio import grow_contacts
from edqd.sim._sensing import Scratch, Sensors, refresh_sensors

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


def _called(stmt: ast.stmt) -> str | None:
    """The name of the first function a statement calls (``f(...)`` or ``m.f(...)``), or None."""
    for node in ast.walk(stmt):
        if isinstance(node, ast.Call):
            f = node.func
            return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None
    return None


def timed_loop(loop=_loop.run_iterations):
    """``loop`` (a Numba kernel with one ``for`` over the iterations) compiled again with clock readings.

    Returns (the phases' names, the timed kernel). The timed kernel takes ``acc`` (float64, one entry per phase)
    after the loop's own arguments and adds to ``acc[k]`` the us that phase k took. It runs in the loop's module's
    namespace, so it calls the very kernels the loop calls.
    """
    tree = ast.parse(textwrap.dedent(inspect.getsource(loop.py_func)))
    fn = tree.body[0]
    if not isinstance(fn, ast.FunctionDef):
        raise SystemExit(f"phases: {loop.py_func.__name__} is not a plain function")
    fn.decorator_list = []
    fn.name = "_timed_" + fn.name
    fn.args.args.append(ast.arg(arg="_acc"))
    fors = [n for n in fn.body if isinstance(n, ast.For)]
    if len(fors) != 1:
        raise SystemExit(f"phases: {loop.py_func.__name__} has {len(fors)} top-level for loops, not one")
    names: list[str] = []
    body: list[ast.stmt] = [ast.parse("_t0 = _clock()").body[0]]
    for stmt in fors[0].body:
        name = _called(stmt)
        if name is not None or not names:
            names.append(name or "(loop)")
        body.append(stmt)
        body.extend(ast.parse(f"_t1 = _clock()\n_acc[{len(names) - 1}] += _t1 - _t0\n_t0 = _t1").body)
    fors[0].body = body
    namespace = dict(vars(sys.modules[loop.py_func.__module__]))
    namespace["_clock"] = _clock
    exec(compile(ast.fix_missing_locations(tree), f"<timed {loop.py_func.__name__}>", "exec"), namespace)
    # as the kernels: no reference counting (it would add atomic operations to every helper call)
    return tuple(names), njit(_nrt=False)(namespace[fn.name])


PHASES, _timed_iterations = timed_loop()


@njit(_nrt=False)
def _estimates(est, sensors2, scratch2, obj, motion, ctl, sensors, tk, grid, sens, prm):
    """The finer phases once, on copies (``sensors2``, ``scratch2``): the run never sees them (est: us; count)."""
    n = prm.n_robots
    opos = obj.opos
    sdist, stype, sid, ground = sensors
    for i in range(n):  # element by element: a whole-array copy may allocate, which needs the NRT
        sensors2.ground[i] = ground[i]
        for k in range(sdist.shape[1]):
            sensors2.sdist[i, k] = sdist[i, k]
            sensors2.sid[i, k] = sid[i, k]
            sensors2.stype[i, k] = stype[i, k]
    t0 = _clock()
    for i in range(n):
        gather(opos[i, 0], opos[i, 1], prm.gather_r2, i, grid, prm, scratch2.cand)
    t1 = _clock()
    for i in range(n):
        refresh_sensors(i, obj, motion.heading, grid, sens, prm, sensors2, scratch2)
    t2 = _clock()
    s = 0.0
    for i in range(n):
        v, r = perceptron(i, ctl.genome, sensors, tk.tgroup, prm)
        s += v + r
    t3 = _clock()
    est[0] += t1 - t0
    est[1] += t2 - t1
    est[2] += t3 - t2
    est[3] += 1 + s * 0.0


class Timer:
    """Swarm.step's work through the timed loop, accumulating the phases' CPU time over calls."""

    def __init__(self, sw: Swarm, sample: int) -> None:
        """Scratch copies of the swarm's arrays for the estimates, and the accumulators."""
        st = sw.state
        self.sw, self.sample = sw, sample
        self.acc = np.zeros(len(PHASES))
        self.est = np.zeros(len(ESTIMATES) + 1)  # the last: how many samples
        self.sensors2 = Sensors(st.sdist.copy(), st.stype.copy(), st.sid.copy(), st.ground.copy())
        self.iterations = 0

    def __call__(self, sw: Swarm, n_iter: int) -> None:
        """Run ``n_iter`` iterations of ``sw`` through the timed loop (growing the contact table as Swarm.step).

        In chunks of ``sample`` iterations, the estimates before each on copies of the state.
        """
        st = sw.state
        scratch2 = Scratch(*(a.copy() for a in sw.scratch()))
        done = 0
        while done < n_iter:
            if done % self.sample == 0:
                _estimates(self.est, self.sensors2, scratch2, sw.objects(), sw.motion(), sw.controllers(),
                           sw.sensors(), sw.tokens(), sw.grid(), sw.sens, sw.prm)
            chunk = min(n_iter - done, self.sample - done % self.sample)
            k, need = _timed_iterations(
                chunk, sw.rng_order, sw.rng_tokens, st.order, sw.objects(), sw.motion(), sw.controllers(),
                sw.sensors(), sw.tokens(), sw.contact_table(), sw.grid(), sw.sens, sw.prm, sw.scratch(), self.acc)
            done += k
            if k < chunk:
                st.ckey, st.cfit = grow_contacts(st.ckey, st.cfit, need)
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
