"""The swarm: structure-of-arrays state of robots and tokens, and the Python face of the kernels.

The kernels live in files named for what they simulate (``_grid``, ``_sensing``, ``_motion``, ``_tokens``,
``_radio``, ``_controller``) and one iteration's order in ``_loop``; ``Swarm`` holds the arrays, hands them to
the kernels in their named tuples, and checks what the caller gives it. Its world changes (``_changes``) and its
contact lists (``_radio.ContactBook``) are methods it inherits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from edqd._rng import stream
from edqd.sim._changes import WorldChanges
from edqd.sim._config import SimConfig
from edqd.sim._controller import Controllers, controller_step
from edqd.sim._grid import Grid, empty_grid, grid_insert
from edqd.sim._loop import run_iterations, shuffle_order
from edqd.sim._motion import Motion, moves
from edqd.sim._params import kernel_params
from edqd.sim._placement import place
from edqd.sim._radio import CONTACT_ROOM, ContactBook, Contacts, contact_need, grow_contacts
from edqd.sim._sensing import (
    HIT_NONE,
    HIT_ROBOT,
    HIT_TOKEN0,
    HIT_WALL,
    Objects,
    Scratch,
    Sensors,
    ray_table,
    refresh_sensors,
)
from edqd.sim._tokens import Tokens, agent_step, token_step

CONTACT_FIELDS = ("ckey", "cfit", "ccount")
"""The SimState fields of the contact table: their sizes vary, so checkpoints save ``Swarm.contact_state``."""


@dataclass(slots=True)
class SimState:
    """Every array the kernels read or write; robots are objects 0..N-1, token t is object N+t."""

    opos: np.ndarray  # (N+T, 2) float64 positions, robots first
    orad: np.ndarray  # (N+T,) body radius
    heading: np.ndarray  # (N,) degrees in (-180, 180], y down: positive turns right
    speed: np.ndarray  # (N,) px / iteration
    des_v: np.ndarray  # (N,) desired speed from the controller
    des_rot: np.ndarray  # (N,) desired rotation, degrees / iteration
    active: np.ndarray  # (N,) bool
    genome: np.ndarray  # (N, n_weights) float64
    tokens: np.ndarray  # (N, 2) int64 tokens collected per group in this lifetime
    fitness: np.ndarray  # (N,) float64 in-lifetime fitness, updated in the controller step (Q31)
    start: np.ndarray  # (N, 2) start position of the lifetime
    max_dist: np.ndarray  # (N,) maximum distance from the start (integer-valued by default, Q32)
    sdist: np.ndarray  # (N, S) int32 ray distances
    stype: np.ndarray  # (N, S) int8 what each ray hit (kernels.HIT_*)
    sid: np.ndarray  # (N, S) int32 id of the robot or token hit, -1 otherwise
    ground: np.ndarray  # (N,) int32 token whose footprint holds the centre, -1 if none
    tgroup: np.ndarray  # (T,) int64 colour group of each token
    tvis: np.ndarray  # (T,) bool token present in the arena
    tpending: np.ndarray  # (T,) bool collected, relocates at the next token step
    # radio contacts of this generation (kernels "radio contacts"): a hash table keyed by (receiver, sender)
    ckey: np.ndarray  # (C,) int64 receiver * N + sender, -1 for an empty slot; C a power of two, grows when full
    cfit: np.ndarray  # (C,) float32 the sender's fitness at its last contact with this receiver
    ccount: np.ndarray  # (1,) int64 records in use
    # the grid (kernels "the grid"): slots sorted by cell, in each cell the order of its objects
    gstart: np.ndarray  # (W*W+2,) int64 first slot of each cell; cell W*W parks the objects never placed
    sobj: np.ndarray  # (N+T,) int64 object in each slot
    sx: np.ndarray  # (N+T,) float64 its position, +inf while it is not in the arena
    sy: np.ndarray  # (N+T,) float64
    oslot: np.ndarray  # (N+T,) int64 slot of each object
    ocell: np.ndarray  # (N+T,) int64 cell whose slots hold each object
    order: np.ndarray  # (N,) int64 the current update order


class Swarm(WorldChanges, ContactBook):
    """One arena with its robots and tokens; evolution drives it through ``step`` and the boundary pair.

    A generation is ``lifetime`` iterations. Iteration 0 of the run is an ordinary iteration; every
    later generation starts with a boundary iteration, split in two so that evolution can run between
    the agent step and the controllers (authors-code §9): ``boundary_collect()``, evolution, ``boundary_move()``,
    then ``step(lifetime - 1)``. A lifetime without evolution is the same without the middle.
    """

    def __init__(self, config: SimConfig, seed: int, genomes: np.ndarray, _place: bool = True) -> None:
        """Place the robots and tokens of ``seed``'s arena; ``genomes`` (N, n_weights) are the controllers.

        The simulator has no random initialiser of its own: random controllers come from evolution's one
        (``edqd.evo.random_genomes``, as a run starts them), hand-made ones from the caller.
        """
        self.config = config
        self.seed = seed
        self.rng_order = stream(seed, "order")
        self.rng_tokens = stream(seed, "tokens")
        self.iteration = 0
        n, t, s = config.n_robots, config.n_tokens, config.n_sensors
        self.prm = kernel_params(config)
        self.sens = ray_table(config)
        self.cand = np.zeros(n + t, np.int64)  # scratch: objects near a robot
        self.rbest = np.zeros(self.sens.shape[1])  # scratch: nearest hit per ray (padded, as ``sens``)
        self.rhit = np.zeros(self.sens.shape[1], np.int64)  # scratch: what each ray hit (``_hit_code``)
        self.first = np.zeros((n, 6))  # scratch: each robot's first move attempt
        self.first_cell = np.zeros((n, 2), np.int64)
        # what a ray reports for each object, then for "nothing" (index n + t) and "wall" (n + t + 1)
        token_types = HIT_TOKEN0 + np.repeat(np.arange(2), config.token_counts)
        self.otype = np.concatenate([np.full(n, HIT_ROBOT), token_types, [HIT_NONE, HIT_WALL]]).astype(np.int8)
        self.oid = np.concatenate([np.arange(n), np.arange(t), [-1, -1]]).astype(np.int32)
        gw = self.prm.grid_w
        orad = np.empty(n + t)
        orad[:n] = config.robot_radius
        orad[n:] = config.token_body_radius
        genomes = np.ascontiguousarray(genomes, dtype=np.float64)
        if genomes.shape != (n, config.n_weights):
            raise ValueError(f"genomes must have shape (n_robots, n_weights) = ({n}, {config.n_weights}), "
                             f"got {genomes.shape}")
        cap = 1 << max(6, int(4 * CONTACT_ROOM * n - 1).bit_length())  # the contact table; grows with them
        self.state = SimState(
            opos=np.zeros((n + t, 2)), orad=orad, heading=np.zeros(n), speed=np.zeros(n), des_v=np.zeros(n),
            des_rot=np.zeros(n), active=np.ones(n, bool), genome=genomes, tokens=np.zeros((n, 2), np.int64),
            fitness=np.zeros(n), start=np.zeros((n, 2)), max_dist=np.zeros(n),
            sdist=np.full((n, s), int(config.sensor_range), np.int32), stype=np.zeros((n, s), np.int8),
            sid=np.full((n, s), -1, np.int32), ground=np.full(n, -1, np.int32),
            tgroup=np.repeat(np.arange(2), config.token_counts).astype(np.int64),
            tvis=np.zeros(t, bool), tpending=np.zeros(t, bool),
            ckey=np.full(cap, -1, np.int64), cfit=np.zeros(cap, np.float32), ccount=np.zeros(1, np.int64),
            **empty_grid(gw * gw, n + t), order=np.arange(n, dtype=np.int64),
        )
        if _place:
            place(self, stream(seed, "placement"))

    @classmethod
    def scene(cls, config: SimConfig, robots: np.ndarray, tokens: np.ndarray, genomes: np.ndarray | None = None,
              seed: int = 0) -> Swarm:
        """A hand-made arena: ``robots`` rows are (x, y, heading), ``tokens`` rows (x, y, group).

        ``config.n_robots`` and ``config.token_counts`` must match the rows given. Genomes default to
        zeros, so robots stand still (tanh(0) = 0). No overlap checks: the scene is the caller's.
        """
        robots = np.asarray(robots, dtype=float).reshape(-1, 3)
        tokens = np.asarray(tokens, dtype=float).reshape(-1, 3)
        counts = (int(np.sum(tokens[:, 2] == 0)), int(np.sum(tokens[:, 2] == 1)))
        if len(robots) != config.n_robots or counts != tuple(config.token_counts):
            raise ValueError(f"scene: {len(robots)} robots and tokens per group {counts} do not match "
                             f"config n_robots={config.n_robots}, token_counts={config.token_counts}")
        if genomes is None:
            genomes = np.zeros((config.n_robots, config.n_weights))
        sw = cls(config, seed, genomes, _place=False)
        st, n = sw.state, config.n_robots
        order = np.argsort(tokens[:, 2], kind="stable")  # group 0 first, as token ids are assigned
        st.opos[:n] = robots[:, :2]
        st.opos[n:] = tokens[order, :2]
        st.heading[:] = robots[:, 2]
        st.start[:] = robots[:, :2]
        st.tvis[:] = True
        grid = sw.grid()
        for o in range(n + config.n_tokens):
            grid_insert(o, st.opos, grid, sw.prm)
        for i in range(n):
            sw.refresh_sensors(i)
        return sw

    # ------------------------------------------------------------------ the kernels' views of the state
    # The kernels take the state's arrays grouped by concept, in named tuples defined beside their subsystem's
    # kernels. They are made per call, not kept: a tuple would go stale when an array is replaced (the contact
    # table grows so).
    def objects(self) -> Objects:
        """Every object's position and body, and what a ray that hits it reports."""
        st = self.state
        return Objects(st.opos, st.orad, self.otype, self.oid)

    def grid(self) -> Grid:
        """The uniform grid of objects."""
        st = self.state
        return Grid(st.gstart, st.sobj, st.sx, st.sy, st.oslot, st.ocell)

    def motion(self) -> Motion:
        """The robots' headings, speeds and desired moves."""
        st = self.state
        return Motion(st.heading, st.speed, st.des_v, st.des_rot)

    def controllers(self) -> Controllers:
        """What the controller step reads and updates per robot."""
        st = self.state
        return Controllers(st.active, st.genome, st.tokens, st.fitness, st.start, st.max_dist)

    def sensors(self) -> Sensors:
        """The robots' ray and ground readings."""
        st = self.state
        return Sensors(st.sdist, st.stype, st.sid, st.ground)

    def tokens(self) -> Tokens:
        """The tokens' groups and states."""
        st = self.state
        return Tokens(st.tgroup, st.tvis, st.tpending)

    def contact_table(self) -> Contacts:
        """This generation's contact table as it is now."""
        st = self.state
        return Contacts(st.ckey, st.cfit, st.ccount)

    def scratch(self) -> Scratch:
        """The sensing work arrays."""
        return Scratch(self.cand, self.rbest, self.rhit, self.first, self.first_cell)

    # ------------------------------------------------------------------ stepping
    def refresh_sensors(self, i: int) -> None:
        """Cast robot ``i``'s rays and read its ground sensor where it stands (used at placement)."""
        refresh_sensors(i, self.objects(), self.state.heading, self.grid(), self.sens, self.prm, self.sensors(),
                          self.scratch())

    def step(self, n_iter: int = 1) -> None:
        """Run ``n_iter`` ordinary (non-boundary) iterations."""
        st = self.state
        obj, motion, ctl, sensors, tk, grid = (self.objects(), self.motion(), self.controllers(), self.sensors(),
                                               self.tokens(), self.grid())
        scratch = self.scratch()
        done = 0
        while done < n_iter:  # the kernel stops early when the contact table must grow first
            k, need = run_iterations(n_iter - done, self.rng_order, self.rng_tokens, st.order, obj, motion, ctl,
                                       sensors, tk, self.contact_table(), grid, self.sens, self.prm, scratch)
            done += k
            self.iteration += k
            if done < n_iter:
                st.ckey, st.cfit = grow_contacts(st.ckey, st.cfit, need)

    def boundary_collect(self) -> np.ndarray:
        """First half of a boundary iteration: token step, new order, collection, start := position.

        Returns the update order, which evolution must follow for order-dependent choices (Q16).
        """
        st = self.state
        tk, grid = self.tokens(), self.grid()
        token_step(self.rng_tokens, st.opos, tk, grid, self.prm, self.cand)
        shuffle_order(self.rng_order, st.order)
        agent_step(st.order, st.ground, st.tokens, tk, grid, self.prm)
        st.start[:] = st.opos[: self.config.n_robots]
        return st.order

    def boundary_move(self) -> None:
        """Second half of a boundary iteration, after evolution: controllers and moves, in the same order.

        The controllers' counters are reset and nothing is broadcast.
        """
        self.controller_phase(boundary=True)
        self.move_phase()
        self.iteration += 1

    def controller_phase(self, boundary: bool = False) -> None:
        """Only the controllers of one iteration (authors-code §2 step 4): broadcast, distance, network."""
        st = self.state
        grid = self.grid()
        if not boundary:
            need = contact_need(st.opos, st.active, st.stype, st.ccount, grid, self.prm, self.cand)
            if CONTACT_ROOM * need > len(st.ckey):
                st.ckey, st.cfit = grow_contacts(st.ckey, st.cfit, need)
        controller_step(boundary, st.opos, self.controllers(), self.motion(), self.sensors(), st.tgroup,
                          self.contact_table(), grid, self.prm, self.cand)

    def move_phase(self) -> None:
        """Only the moves of one iteration, in the current order (authors-code §2 step 5)."""
        moves(self.state.order, self.objects(), self.motion(), self.grid(), self.sens, self.prm, self.sensors(),
                self.scratch())

    # ------------------------------------------------------------------ views
    @property
    def robot_pos(self) -> np.ndarray:
        return self.state.opos[: self.config.n_robots]

    @property
    def token_pos(self) -> np.ndarray:
        return self.state.opos[self.config.n_robots:]

    def inputs(self, i: int) -> np.ndarray:
        """Robot ``i``'s 63 controller inputs in the authors' order (authors-code §5.1), for tests and plots."""
        c, st = self.config, self.state
        x = np.zeros(c.n_inputs)
        for k in range(c.n_sensors):
            x[5 * k] = st.sdist[i, k] / c.sensor_range
            if st.stype[i, k] != HIT_NONE:
                x[5 * k + st.stype[i, k]] = 1.0
        g = int(st.ground[i])
        if g < 0:
            x[-3:] = 1.0
        elif c.floor_input == "display_colour":
            x[-3:] = (0.0, 1.0, 0.0) if st.tgroup[g] == 0 else (1.0, 0.0, 0.0)
        else:
            code = g + 1
            x[-3:] = ((code >> 16) & 255) / 255, ((code >> 8) & 255) / 255, (code & 255) / 255
        return x
