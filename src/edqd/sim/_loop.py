"""The iteration loop of the swarm simulator: one iteration of the authors' world loop over flat arrays.

The order of one iteration follows the authors' world loop (authors-code §2): token step (``_tokens``), agent step
(collection, ``_tokens``), controller step (broadcast, distance sample, network: ``_controller``, ``_radio``),
moves (dynamics, collision, ray casts, ground read: ``_motion``, ``_sensing``), each robot pass in the same shuffled
order. ``run_iterations`` is that loop for ordinary iterations; a generation boundary runs the same phases in two
halves around evolution (``Swarm.boundary_collect``, ``Swarm.boundary_move``).

Objects share one index space: robots are 0..N-1 and token t is object N+t, so one position array
``opos`` (N+T, 2), one radius array ``orad`` and one uniform grid (``_grid``: slots sorted by cell) serve
sensing, collisions and token placement alike. Kernels trust their inputs; ``Swarm`` checks them.

Interfaces: the kernels take the swarm's arrays in small named tuples, one per concept, each defined beside the
kernels of its subsystem (:class:`~edqd.sim._sensing.Objects`, :class:`~edqd.sim._grid.Grid`,
:class:`~edqd.sim._motion.Motion`, :class:`~edqd.sim._controller.Controllers`, :class:`~edqd.sim._sensing.Sensors`,
:class:`~edqd.sim._tokens.Tokens`, :class:`~edqd.sim._radio.Contacts`, :class:`~edqd.sim._sensing.Scratch`), and
the arena's constants as one :class:`~edqd.sim._params.Params` of named scalars, built from the config by
``_params.kernel_params``. Numba passes a named tuple as a struct of its fields, so reading ``prm.sensor_range`` or
``grid.start`` costs what the flat arrays and the indexed parameter vectors did.

Speed: the kernels compile without Numba's reference counting (``_nrt=False``). With it, a helper that
takes arrays and has a loop or branches inside costs an atomic increment and decrement per array per
call, in the hot loop (LLVM's pruning of those pairs fails across a loop); that was a large share of a
robot-step. These kernels only read and write arrays their caller owns and keeps alive, and allocate
nothing; the two that allocate (the contact table's growth and its lists) keep it. Numba compiles a kernel
that another calls first with the caller's settings, so no kernel may need it: ``draw_below`` (``edqd._rng``)
stands in for ``rng.integers``, which allocates inside Numba. ``run_iterations`` stops early when the contact table
must grow, so that the growth, which allocates, happens in Python between calls.
"""

from __future__ import annotations

from numba import njit

from edqd.sim._controller import controller_step
from edqd.sim._motion import moves
from edqd.sim._radio import CONTACT_ROOM, contact_need
from edqd.sim._tokens import agent_step, token_step


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def shuffle_order(rng, order):
    """Fisher-Yates shuffle of the robots' update order from the run's seeded stream (Q23)."""
    for k in range(order.shape[0] - 1, 0, -1):
        j = int(rng.random() * (k + 1))  # one double per draw; the bias is below 1e-13
        tmp = order[k]
        order[k] = order[j]
        order[j] = tmp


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
