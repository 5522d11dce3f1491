"""The swarm: structure-of-arrays state of robots and tokens, and the Python face of the kernels."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from edqd._rng import stream
from edqd.sim import _kernels as K
from edqd.sim._config import ConfigError, SimConfig

CONTACT_FIELDS = ("ckey", "cfit", "ccount")
"""The SimState fields of the contact table: their sizes vary, so checkpoints save ``Swarm.contact_state``."""


class PlacementError(ConfigError):
    """The initial robots or tokens could not be placed within the configured number of trials.

    A ValueError (a ConfigError): the config asks for more than fits, and the message names the field.
    """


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


class Swarm:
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
        self.rhit = np.zeros(self.sens.shape[1], np.int64)  # scratch: what each ray hit (``K._hit_code``)
        self.first = np.zeros((n, 6))  # scratch: each robot's first move attempt
        self.first_cell = np.zeros((n, 2), np.int64)
        # what a ray reports for each object, then for "nothing" (index n + t) and "wall" (n + t + 1)
        token_types = K.HIT_TOKEN0 + np.repeat(np.arange(2), config.token_counts)
        self.otype = np.concatenate([np.full(n, K.HIT_ROBOT), token_types, [K.HIT_NONE, K.HIT_WALL]]).astype(np.int8)
        self.oid = np.concatenate([np.arange(n), np.arange(t), [-1, -1]]).astype(np.int32)
        gw = self.prm.grid_w
        orad = np.empty(n + t)
        orad[:n] = config.robot_radius
        orad[n:] = config.token_body_radius
        genomes = np.ascontiguousarray(genomes, dtype=np.float64)
        if genomes.shape != (n, config.n_weights):
            raise ValueError(f"genomes must have shape (n_robots, n_weights) = ({n}, {config.n_weights}), "
                             f"got {genomes.shape}")
        cap = 1 << max(6, int(4 * K.CONTACT_ROOM * n - 1).bit_length())  # the contact table; grows with them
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
            self._place(stream(seed, "placement"))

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
            K.grid_insert(o, st.opos, grid, sw.prm)
        for i in range(n):
            sw.refresh_sensors(i)
        return sw

    # ------------------------------------------------------------------ placement (authors-code §3.4-3.5)
    def _place(self, rng: np.random.Generator) -> None:
        """Tokens first (their draw-and-reject routine), then robots at integer positions."""
        c, st = self.config, self.state
        n = c.n_robots
        grid = self.grid()
        for t in range(c.n_tokens):
            if not K.place_token(t, rng, st.opos, st.tvis, grid, self.prm, self.cand):
                raise PlacementError(f"sim.token_counts: got {c.token_counts}, allowed: as many tokens as fit the "
                                     f"arena (token {t} found no free place in {K.TOKEN_MAX_TRIALS} draws)")
        x0, y0, w, h = c.robot_init_area
        cx, cy = c.arena_centre
        tok = st.opos[n:]
        placed = np.empty((n, 2))
        for i in range(n):
            for _trial in range(c.placement_max_trials):
                px = math.trunc(rng.random() * (w - 10)) + 5 + x0
                py = math.trunc(rng.random() * (h - 10)) + 5 + y0
                prev = placed[:i]
                if np.any((np.abs(prev[:, 0] - px) <= c.robot_init_min_gap)
                          & (np.abs(prev[:, 1] - py) <= c.robot_init_min_gap)):
                    continue
                if math.hypot(px - cx, py - cy) > c.arena_radius - c.robot_radius:
                    continue
                if len(tok) and np.min(np.hypot(tok[:, 0] - px, tok[:, 1] - py)) < (
                        c.robot_radius + c.token_body_radius):
                    continue
                placed[i] = px, py
                break
            else:
                raise PlacementError(f"sim.n_robots: got {n}, allowed: as many robots as find a start in "
                                     f"sim.robot_init_area (robot {i} found none in sim.placement_max_trials = "
                                     f"{c.placement_max_trials} trials)")
        st.opos[:n] = placed
        st.start[:] = placed
        st.heading[:] = rng.uniform(-180.0, 180.0, size=n)
        for i in range(n):
            K.grid_insert(i, st.opos, grid, self.prm)
        for i in range(n):
            self.refresh_sensors(i)

    # ------------------------------------------------------------------ the kernels' views of the state
    # The kernels take the state's arrays grouped by concept (sim._kernels' named tuples). They are made
    # per call, not kept: a tuple would go stale when an array is replaced (the contact table grows so).
    def objects(self) -> K.Objects:
        """Every object's position and body, and what a ray that hits it reports."""
        st = self.state
        return K.Objects(st.opos, st.orad, self.otype, self.oid)

    def grid(self) -> K.Grid:
        """The uniform grid of objects."""
        st = self.state
        return K.Grid(st.gstart, st.sobj, st.sx, st.sy, st.oslot, st.ocell)

    def motion(self) -> K.Motion:
        """The robots' headings, speeds and desired moves."""
        st = self.state
        return K.Motion(st.heading, st.speed, st.des_v, st.des_rot)

    def controllers(self) -> K.Controllers:
        """What the controller step reads and updates per robot."""
        st = self.state
        return K.Controllers(st.active, st.genome, st.tokens, st.fitness, st.start, st.max_dist)

    def sensors(self) -> K.Sensors:
        """The robots' ray and ground readings."""
        st = self.state
        return K.Sensors(st.sdist, st.stype, st.sid, st.ground)

    def tokens(self) -> K.Tokens:
        """The tokens' groups and states."""
        st = self.state
        return K.Tokens(st.tgroup, st.tvis, st.tpending)

    def contact_table(self) -> K.Contacts:
        """This generation's contact table as it is now."""
        st = self.state
        return K.Contacts(st.ckey, st.cfit, st.ccount)

    def scratch(self) -> K.Scratch:
        """The sensing work arrays."""
        return K.Scratch(self.cand, self.rbest, self.rhit, self.first, self.first_cell)

    # ------------------------------------------------------------------ stepping
    def refresh_sensors(self, i: int) -> None:
        """Cast robot ``i``'s rays and read its ground sensor where it stands (used at placement)."""
        K.refresh_sensors(i, self.objects(), self.state.heading, self.grid(), self.sens, self.prm, self.sensors(),
                          self.scratch())

    def step(self, n_iter: int = 1) -> None:
        """Run ``n_iter`` ordinary (non-boundary) iterations."""
        st = self.state
        obj, motion, ctl, sensors, tk, grid = (self.objects(), self.motion(), self.controllers(), self.sensors(),
                                               self.tokens(), self.grid())
        scratch = self.scratch()
        done = 0
        while done < n_iter:  # the kernel stops early when the contact table must grow first
            k, need = K.run_iterations(n_iter - done, self.rng_order, self.rng_tokens, st.order, obj, motion, ctl,
                                       sensors, tk, self.contact_table(), grid, self.sens, self.prm, scratch)
            done += k
            self.iteration += k
            if done < n_iter:
                st.ckey, st.cfit = K.grow_contacts(st.ckey, st.cfit, need)

    def boundary_collect(self) -> np.ndarray:
        """First half of a boundary iteration: token step, new order, collection, start := position.

        Returns the update order, which evolution must follow for order-dependent choices (Q16).
        """
        st = self.state
        tk, grid = self.tokens(), self.grid()
        K.token_step(self.rng_tokens, st.opos, tk, grid, self.prm, self.cand)
        K.shuffle_order(self.rng_order, st.order)
        K.agent_step(st.order, st.ground, st.tokens, tk, grid, self.prm)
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
            need = K.contact_need(st.opos, st.active, st.stype, st.ccount, grid, self.prm, self.cand)
            if K.CONTACT_ROOM * need > len(st.ckey):
                st.ckey, st.cfit = K.grow_contacts(st.ckey, st.cfit, need)
        K.controller_step(boundary, st.opos, self.controllers(), self.motion(), self.sensors(), st.tgroup,
                          self.contact_table(), grid, self.prm, self.cand)

    def move_phase(self) -> None:
        """Only the moves of one iteration, in the current order (authors-code §2 step 5)."""
        K.moves(self.state.order, self.objects(), self.motion(), self.grid(), self.sens, self.prm, self.sensors(),
                self.scratch())

    def remove_token_group(self, group: int, move_to_other: bool = False) -> int:
        """A changed world: every token of ``group`` vanishes now and never respawns.

        With ``move_to_other`` the vanished tokens come back as the other colour instead, placed by the
        usual respawn rule at the next token step, so the total stays the same. Returns how many tokens
        were removed (or moved). Used by the robustness experiment (the paper's "future proof" swarm).
        """
        if group not in (0, 1):
            raise ValueError(f"group: got {group!r}, allowed: 0 or 1")
        st, n, grid = self.state, self.config.n_robots, self.grid()
        ids = np.flatnonzero(st.tgroup == group)
        for t in ids:
            if st.tvis[t]:
                K.grid_remove(n + int(t), grid)
            st.tvis[t] = False
            st.tpending[t] = move_to_other  # a retired token is neither visible nor pending: never placed again
            if move_to_other:
                st.tgroup[t] = 1 - group
                self.otype[n + t] = K.HIT_TOKEN0 + (1 - group)
        K.grid_compact(grid)  # the vanished tokens' slots leave the cells (queries would read them)
        # a ground reading of a vanished token must not count it later
        st.ground[np.isin(st.ground, ids)] = -1
        return len(ids)

    def retire_tokens(self, keep: tuple[int, int]) -> int:
        """A scarcer world: only the first ``keep[g]`` tokens (by id) of each group stay; the rest vanish for good.

        Returns how many tokens were retired. Used by the battery's ``scarcity`` (edqd.battery).
        """
        st, n = self.state, self.config.n_robots
        if len(keep) != 2 or any(isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0 for k in keep):
            raise ValueError(f"keep: got {keep!r}, allowed: two integers >= 0 (tokens kept per group)")
        gone = [int(t) for g in (0, 1) for t in np.flatnonzero(st.tgroup == g)[int(keep[g]):]]
        grid = self.grid()
        for t in gone:
            if st.tvis[t]:
                K.grid_remove(n + t, grid)
            st.tvis[t] = False
            st.tpending[t] = False  # neither visible nor pending: never placed again
        K.grid_compact(grid)
        st.ground[np.isin(st.ground, gone)] = -1
        return len(gone)

    def set_token_rules(self, token_values: tuple[float, float] | None = None,
                        token_min_radius: float | None = None, distance_value: float | None = None) -> None:
        """Change the token rules of this arena from now on (the battery's ``poison`` and ``relocate``).

        Only rules that leave the state's shapes alone; the config is checked as any other (ConfigError).
        """
        import dataclasses

        kw: dict[str, object] = {}
        if token_values is not None:
            kw["token_values"] = tuple(token_values)
        if token_min_radius is not None:
            kw["token_min_radius"] = token_min_radius
        if distance_value is not None:  # the battery's relocate_distance
            kw["distance_value"] = float(distance_value)
        self.config = dataclasses.replace(self.config, **kw)
        self.prm = kernel_params(self.config)

    def respawn_tokens(self) -> int:
        """Every token in the arena vanishes now and respawns by the current rule at the next token step.

        After ``set_token_rules(token_min_radius=...)`` this moves every token into the ring at once (the
        battery's ``relocate``). Returns how many tokens were taken up.
        """
        st, n, grid = self.state, self.config.n_robots, self.grid()
        ids = np.flatnonzero(st.tvis)
        for t in ids:
            K.grid_remove(n + int(t), grid)
        st.tvis[ids] = False
        st.tpending[ids] = True
        st.ground[np.isin(st.ground, ids)] = -1  # the footprint is gone: standing on it counts nothing
        return len(ids)

    # ------------------------------------------------------------------ radio contacts
    def contacts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """This generation's contacts as (ptr, sender, fitness): receiver i heard ``sender[ptr[i]:ptr[i+1]]``.

        Senders ascend (the authors' order, authors-code §8); ``fitness`` (float32) is each sender's fitness
        at its last contact with that receiver. What evolution's selection reads at a boundary.
        """
        st = self.state
        return K.contact_lists(st.ckey, st.cfit, self.config.n_robots)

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
        if K.CONTACT_ROOM * m > len(st.ckey):
            st.ckey, st.cfit = K.grow_contacts(st.ckey, st.cfit, m)
        self.clear_contacts()
        K.insert_contacts(np.asarray(d["receiver"], np.int64), np.asarray(d["sender"], np.int64),
                          np.asarray(d["fitness"], np.float32), self.config.n_robots, st.ckey, st.cfit, st.ccount)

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
            if st.stype[i, k] != K.HIT_NONE:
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


def ray_table(c: SimConfig) -> np.ndarray:
    """The rays' constants as ``cast_rays`` reads them: (4, S') forward, right, cos, sin, one column per ray.

    S' is the rays' count rounded up to a multiple of ``K.RAY_PAD``; the columns past the last ray repeat
    the first, and their hits are never reported. Why: the loops over the rays then vectorise with no
    scalar remainder (12 rays in 8 lanes left 4 rays to a scalar loop with a branch per ray).
    """
    table = c.sensor_table().T
    width = -(-table.shape[1] // K.RAY_PAD) * K.RAY_PAD
    pad = np.repeat(table[:, :1], width - table.shape[1], axis=1)
    return np.ascontiguousarray(np.concatenate([table, pad], axis=1))


def kernel_params(c: SimConfig) -> K.Params:
    """The config's values as the kernels read them: one named tuple of floats, switches and two counts.

    Each field has one Python type (float, bool or int) whatever the config holds, so that Numba compiles,
    and caches, one version of every kernel.
    """
    cx, cy = c.arena_centre
    tix, tiy = c.token_init_centre
    tiw, tih = c.token_init_size
    v0, v1 = c.token_values
    return K.Params(
        cx=float(cx), cy=float(cy), arena_r=float(c.arena_radius), robot_r=float(c.robot_radius),
        token_body_r=float(c.token_body_radius), footprint_r=float(c.token_footprint_radius),
        sensor_range=float(c.sensor_range), vmax=float(c.max_speed), dv_max=float(c.max_speed_delta),
        rot_max=float(c.max_rotation), inv_cell=1.0 / c.grid_cell,
        gather_r2=float((c.ray_reach + max(c.token_body_radius, c.robot_radius)) ** 2),
        radio_r=float(c.radio_radius), tinit_x=float(tix), tinit_y=float(tiy), tinit_w=float(tiw),
        tinit_h=float(tih), reach=float(c.ray_reach), value0=float(v0), value1=float(v1),
        value_dist=float(c.distance_value) / float(c.arena_radius),
        ring2=float((c.token_min_radius * c.arena_radius) ** 2),
        double_rot=bool(c.collision_double_rotation), skip_refresh=bool(c.collision_skip_sensor_refresh),
        radio_disc=c.radio_mode == "disc", floor_display=c.floor_input == "display_colour",
        maxdist_int=bool(c.max_dist_integer), shared_credit=bool(c.shared_token_credit),
        token_uniform=c.token_distribution == "uniform_disc", grid_w=math.ceil(c.world_size / c.grid_cell),
        n_robots=int(c.n_robots),
    )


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
