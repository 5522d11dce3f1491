"""The evolutionary side of a run: each robot's LocalMap, MemoryMap, sigma and birth, and the boundary.

``Evolution`` owns what the simulator does not: the maps and the per-purpose random streams of
selection, mutation and initial genomes. At every generation boundary the run driver calls
``insert`` (authors-code §9 step 3) and then ``select`` (authors-code §9 step 4) between the simulator's two halves
of the boundary iteration. The selection kernel is the treatment's, chosen once (``_SELECTION``), with its
switches in one ``EvoParams`` (``evo_params``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from edqd._rng import stream
from edqd.evo import _boundary as boundary
from edqd.evo._config import METHOD_FPS, METHOD_MERGED_MAP, METHOD_RANDOM_MAP, EvoConfig, Treatment
from edqd.evo._variation import INIT_WEIGHTS_MODES, MUTATION_BOUNDS_MODES, init_weights
from edqd.maps import LocalMaps, cells_of, descriptor_positions, insert, swarm_map


@dataclass(frozen=True, slots=True)
class Behaviours:
    """What each robot expressed in the lifetime that just ended: the boundary's insert candidates."""

    position: np.ndarray  # (N, 2) scaled features (p0, p1)
    cell: np.ndarray  # (N, 2) int cell indices
    fitness: np.ndarray  # (N,) the fitness inserted (lagged by one iteration by default, Q31)
    active: np.ndarray  # (N,) bool: the robot was active in that lifetime
    tokens: np.ndarray  # (N, 2) tokens collected per group in that lifetime


SKIP_ABSORBED = True
"""Whether EDQD-M2's MemoryMaps skip the cells they have absorbed (``boundary.Absorbed``); the same results
either way (tests compare both)."""


ABSORB_LOG = 64
"""LocalMap inserts per row that ``Evolution`` logs (``boundary.Absorbed``): one a generation at most, so a pair that
last merged up to 64 generations ago reads only the cells written since."""


@njit(cache=True)
def _log_rows(log, rows, flat_cell, now):
    # the insert's stored cells, logged as written at ``now`` in each row's ring of its last L (boundary.Absorbed)
    when, cell, writes = log
    for r in rows:
        k = writes[r] % when.shape[1]
        when[r, k] = now
        cell[r, k] = flat_cell[r]
        writes[r] += 1


def _empty_pairs(cap: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An empty pair table of ``cap`` slots (a power of two): keys -1, last merges, the record count."""
    return np.full(cap, -1, np.int64), np.zeros(cap, np.int64), np.zeros(1, np.int64)


@njit(cache=True)
def _copy_pairs(key, last, new_key, new_last):
    # the records of a full table into a larger empty one
    for h in range(key.shape[0]):
        if key[h] >= 0:
            g = boundary._pair_slot(key[h], new_key)
            new_key[g] = key[h]
            new_last[g] = last[h]


@njit(cache=True)
def _init_all(rng, genome, mode):
    for i in range(genome.shape[0]):
        init_weights(rng, genome.shape[1], genome[i], mode)


def random_genomes(n_robots: int, n_weights: int, seed: int, init_weights: str = "discrete_800") -> np.ndarray:
    """The random genomes a run of ``seed`` starts with (authors-code §14, Q33): the one initialiser of genomes.

    The same numbers as :meth:`Evolution.initial_genomes` of a run with that seed (both draw from the seed's
    fresh ``controller_init`` stream), so a swarm of random controllers built from them is the swarm of
    iteration 0 of that run. The simulator has no initialiser of its own; it takes genomes from here.

    Args:
        n_robots: rows.
        n_weights: genome length (``SimConfig.n_weights``).
        seed: the run's seed.
        init_weights: ``EvoConfig.init_weights``: ``"discrete_800"`` (the authors') or ``"uniform"``.
    """
    if init_weights not in INIT_WEIGHTS_MODES:
        raise ValueError(f"init_weights: got {init_weights!r}, allowed: {sorted(INIT_WEIGHTS_MODES)}")
    g = np.zeros((n_robots, n_weights))
    _init_all(stream(seed, "controller_init"), g, INIT_WEIGHTS_MODES[init_weights])
    return g


def evo_params(config: EvoConfig, treatment: Treatment) -> boundary.EvoParams:
    """The selection kernels' switches for ``treatment`` under ``config``, read once (authors-code §13-§15)."""
    c, rule = config, config.elite_rule
    persistent = treatment.map_selection and not treatment.only_keep_maps_for_generation
    paper_m3 = treatment.merge_all_maps_into_local_map and c.m3_mode == "paper"
    return boundary.EvoParams(
        memory=boundary.MEM_PAPER_M3 if paper_m3 else (boundary.MEM_PERSISTENT if persistent else boundary.MEM_NONE),
        m3_into_local=treatment.merge_all_maps_into_local_map and not paper_m3,
        include_local=c.include_local_map_in_select,
        memory_requires_contact=c.memory_map_requires_contact,
        fps_uniform=c.fps_all_zero == "uniform",
        merge_eps=float(rule.merge_eps),
        merge_tie_break=bool(rule.merge_tie_break),
        tie_mode=int(rule.tie_mode),
        sigma_update_prob=float(c.sigma_update_prob),
        sigma_update_step=float(c.sigma_update_step),
        sigma_min=float(c.sigma_min),
        sigma_max=float(c.sigma_max),
        bounds_mode=MUTATION_BOUNDS_MODES[c.mutation_bounds],
        init_mode=INIT_WEIGHTS_MODES[c.init_weights],
        sigma_ref=float(c.sigma_ref),
        keep_sigma=c.inactive_keep_sigma,
        stale_distance=c.inactive_stale_distance,
    )


# The selection step of each method (authors-code §13): what its kernel reads, from the run's maps and streams.
def _select_random_map(ev: Evolution, order: np.ndarray, it: int, contacts: tuple, robots: boundary.Robots,
                       received: LocalMaps) -> None:
    boundary.select_random_map(order, it, contacts, received.arrays(), robots, ev.rng_selection, ev.rng_mutation,
                        ev.rng_init, ev.params)


def _select_merged_map(ev: Evolution, order: np.ndarray, it: int, contacts: tuple, robots: boundary.Robots,
                       received: LocalMaps) -> None:
    boundary.select_merged_map(order, it, contacts, ev.maps.arrays(), received.arrays(), ev.memory.arrays(),
                        ev.scratch.arrays(), robots, ev.rng_selection, ev.rng_mutation, ev.rng_init, ev.params,
                        ev.origin, ev.merge_work, ev._absorbed(len(contacts[1])))


def _select_fps(ev: Evolution, order: np.ndarray, it: int, contacts: tuple, robots: boundary.Robots,
                received: LocalMaps) -> None:
    boundary.select_fps(order, it, contacts, robots.genome.copy(), robots.sigma.copy(), robots, ev.rng_selection,
                 ev.rng_mutation, ev.rng_init, ev.params)


_SELECTION = {METHOD_RANDOM_MAP: _select_random_map, METHOD_MERGED_MAP: _select_merged_map,
              METHOD_FPS: _select_fps}


class Evolution:
    """The maps and evolutionary state of one run of one treatment."""

    def __init__(self, config: EvoConfig, treatment: Treatment, n_robots: int, n_weights: int, seed: int,
                 arena_centre: tuple[float, float] = (500.0, 500.0)) -> None:
        self.config = config
        self.treatment = treatment
        self.arena_centre = np.asarray(arena_centre, float)
        self.rng_selection = stream(seed, "selection")
        self.rng_mutation = stream(seed, "mutation")
        self.rng_init = stream(seed, "controller_init")
        nb = config.n_bins
        rule = config.elite_rule  # fixed once: every map of the run inserts and merges by it
        self.params = evo_params(config, treatment)
        if treatment.selection_method not in _SELECTION:
            raise ValueError(f"treatment {treatment.name}: selection_method {treatment.selection_method}, "
                             f"allowed: {sorted(_SELECTION)}")
        self._select = _SELECTION[treatment.selection_method]  # the treatment's method, chosen once
        self.maps = LocalMaps.empty(n_robots, n_weights, nb, rule)
        persistent = self.params.memory == boundary.MEM_PERSISTENT
        self.memory = LocalMaps.empty(n_robots if persistent else 1, n_weights, nb, rule)
        self.scratch = LocalMaps.empty(1, n_weights, nb, rule)
        self.origin = np.zeros((nb, nb), np.int64)  # the merged-map kernel's work arrays (it allocates nothing)
        self.merge_work = np.zeros(nb * nb, np.uint64)
        # EDQD-M2 under a merge rule that orders entries: the MemoryMaps' merges skip what they absorbed
        # (boundary.Absorbed): each LocalMap's last inserts (``log``) and each pair's last merge
        self.skip_absorbed = (persistent and not self.params.m3_into_local and rule.merge_eps == 0
                              and SKIP_ABSORBED)
        self.epoch = 0
        n_log = ABSORB_LOG if self.skip_absorbed else 1
        self.log = (np.zeros((n_robots, n_log), np.int64), np.zeros((n_robots, n_log), np.int64),
                    np.zeros(n_robots, np.int64))
        self._pairs = _empty_pairs(64)
        self.sigma = np.full(n_robots, config.sigma_ref)
        self.birth = np.zeros(n_robots, np.int64)

    def initial_genomes(self, n_robots: int, n_weights: int) -> np.ndarray:
        """The random genomes of iteration 0 (authors-code §14), from the controller-init stream."""
        g = np.zeros((n_robots, n_weights))
        _init_all(self.rng_init, g, self.params.init_mode)
        return g

    def behaviours(self, tokens: np.ndarray, fitness: np.ndarray, max_dist: np.ndarray, active: np.ndarray,
                   position: np.ndarray, lifetime_start: np.ndarray,
                   token_values: tuple[float, float] = (1.0, 1.0)) -> Behaviours:
        """Behaviour descriptors of the lifetime that just ended (authors-code §10).

        The distance normaliser D = |P - c| + ``dist_norm_radius`` uses the end position P by default,
        as the authors' code does (Q1), or the lifetime's start position. ``token_values`` (sim's, the
        battery's ``poison``) weigh the tokens when the fitness is counted here (no lag, Q31), as the
        simulator does: floored at 0.
        """
        c = self.config
        pos, cells = self.descriptor(tokens, max_dist, position if c.dist_norm_from_end_position else lifetime_start)
        if c.insert_fitness_lag:
            fit = fitness
        elif tuple(token_values) == (1.0, 1.0):
            fit = tokens.sum(axis=1).astype(float)
        else:
            fit = np.maximum(tokens[:, 0] * token_values[0] + tokens[:, 1] * token_values[1], 0.0)
        return Behaviours(pos, cells, np.asarray(fit, float).copy(), active.copy(), tokens.copy())

    def descriptor(self, tokens: np.ndarray, max_dist: np.ndarray,
                   normaliser_position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled features (N, 2) and cells (N, 2) of these counters, D from ``normaliser_position`` (§10).

        D = |P - c| + ``dist_norm_radius``: P is the end position for the insert by default (Q1), the start
        position for the authors' eog log (``edqd.authors_record``); one formula for both.
        """
        c = self.config
        p = normaliser_position
        norm = np.hypot(p[:, 0] - self.arena_centre[0], p[:, 1] - self.arena_centre[1]) + c.dist_norm_radius
        pos = descriptor_positions(tokens[:, 0], tokens[:, 1], max_dist, norm, c.bin_scale, c.n_bins,
                                   c.ratio_when_no_tokens)
        return pos, cells_of(pos, c.n_bins)

    def insert(self, b: Behaviours, genome: np.ndarray) -> np.ndarray:
        """Every robot inserts its genome into its own LocalMap (authors-code §9 step 3, §11; Q4, Q9).

        Returns each robot's ``edqd.maps.AddStatus`` (``edqd.maps.insert``'s): nonzero where stored.
        """
        mask = None if self.config.inactive_insert_into_localmap else b.active
        stored = insert(self.maps, b.fitness, b.position, genome, self.sigma, np.arange(len(genome)), self.birth, mask)
        if self.skip_absorbed:
            _log_rows(self.log, np.flatnonzero(stored), b.cell[:, 0] * self.maps.n_bins + b.cell[:, 1], self.epoch)
        return stored

    def maps_written(self) -> None:
        """Say that LocalMaps or MemoryMaps were written outside ``insert`` and ``select``.

        A checkpoint's load, the battery's deployment: the MemoryMaps' next merges read every cell
        (``boundary.Absorbed``).
        """
        self._pairs = _empty_pairs(self._pairs[0].shape[0])

    def _absorbed(self, n_pairs: int) -> boundary.Absorbed:
        """This selection's ``boundary.Absorbed``, with room in the pair table for ``n_pairs`` more pairs."""
        self.epoch += 1
        key, last, count = self._pairs
        if self.skip_absorbed and 2 * (count[0] + n_pairs) > key.shape[0]:  # load <= 1/2
            cap = key.shape[0]
            while 2 * (count[0] + n_pairs) > cap:
                cap *= 2
            grown = _empty_pairs(cap)
            _copy_pairs(key, last, grown[0], grown[1])
            grown[2][0] = count[0]
            self._pairs = grown
        return boundary.Absorbed(self.skip_absorbed, self.epoch, self.log, *self._pairs)

    def select(self, order: np.ndarray, it: int, contacts: tuple[np.ndarray, np.ndarray, np.ndarray],
               genome: np.ndarray, active: np.ndarray, start: np.ndarray, position: np.ndarray, max_dist: np.ndarray,
               received: LocalMaps | None = None) -> None:
        """Selection and variation of every robot in ``order`` (authors-code §9 step 4, §13-§15).

        Runs the kernel of the treatment's selection method, chosen in ``__init__``. ``received`` is the
        maps receivers read: None means the live LocalMaps (Q6); the run driver passes a copy taken after
        the inserts, before any selection, for the paper's reading. ``contacts`` is the generation's
        (ptr, sender, fitness): receiver i heard ``sender[ptr[i]:ptr[i + 1]]`` (``contacts_from_pairs``).
        """
        robots = boundary.Robots(genome, self.sigma, active, start, max_dist, self.birth, position)
        self._select(self, order, it, contacts, robots, self.maps if received is None else received)

    def swarm_map(self) -> LocalMaps:
        """The merge of every robot's LocalMap, with this run's merge rule (one row)."""
        return swarm_map(self.maps)
