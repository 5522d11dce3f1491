"""The evolutionary side of a run: each robot's LocalMap, MemoryMap, sigma and birth, and the boundary.

``Evolution`` owns what the simulator does not: the maps and the per-purpose random streams of
selection, mutation and initial genomes. At every generation boundary the run driver calls
``insert`` (authors-code §9 step 3) and then ``select`` (authors-code §9 step 4) between the simulator's two halves
of the boundary iteration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from edqd._rng import stream
from edqd.evo import _boundary as B
from edqd.evo._config import METHOD_FPS, EvoConfig, Treatment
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


@njit(cache=True)
def _init_all(rng, genome, mode):
    for i in range(genome.shape[0]):
        init_weights(rng, genome.shape[1], genome[i], mode)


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
        self.maps = LocalMaps.empty(n_robots, n_weights, nb, rule)
        persistent = treatment.map_selection and not treatment.only_keep_maps_for_generation
        paper_m3 = treatment.merge_all_maps_into_local_map and config.m3_mode == "paper"
        self.memory = LocalMaps.empty(n_robots if persistent and not paper_m3 else 1, n_weights, nb, rule)
        self.scratch = LocalMaps.empty(1, n_weights, nb, rule)
        self.sigma = np.full(n_robots, config.sigma_ref)
        self.birth = np.zeros(n_robots, np.int64)
        c = config
        opt = np.zeros(B.N_OPTIONS, np.int64)
        opt[B.O_METHOD] = treatment.selection_method
        opt[B.O_MEMORY] = B.MEM_PAPER_M3 if paper_m3 else (B.MEM_PERSISTENT if persistent else B.MEM_NONE)
        opt[B.O_M3_INTO_LOCAL] = treatment.merge_all_maps_into_local_map and not paper_m3
        opt[B.O_INCLUDE_LOCAL] = c.include_local_map_in_select
        opt[B.O_REQUIRES_CONTACT] = c.memory_map_requires_contact
        opt[B.O_FPS_UNIFORM] = c.fps_all_zero == "uniform"
        opt[B.O_KEEP_SIGMA] = c.inactive_keep_sigma
        opt[B.O_STALE_DIST] = c.inactive_stale_distance
        opt[B.O_BOUNDS] = MUTATION_BOUNDS_MODES[c.mutation_bounds]
        opt[B.O_INIT] = INIT_WEIGHTS_MODES[c.init_weights]
        opt[B.O_TIE] = rule.tie_mode
        opt[B.O_MERGE_TIE] = rule.merge_tie_break
        xopt = np.zeros(B.N_XOPTIONS)
        xopt[B.X_MERGE_EPS] = rule.merge_eps
        xopt[B.X_SIGMA_REF] = c.sigma_ref
        xopt[B.X_PROB] = c.sigma_update_prob
        xopt[B.X_STEP] = c.sigma_update_step
        xopt[B.X_SMIN] = c.sigma_min
        xopt[B.X_SMAX] = c.sigma_max
        self.opt, self.xopt = opt, xopt

    def initial_genomes(self, n_robots: int, n_weights: int) -> np.ndarray:
        """The random genomes of iteration 0 (authors-code §14), from the controller-init stream."""
        g = np.zeros((n_robots, n_weights))
        _init_all(self.rng_init, g, int(self.opt[B.O_INIT]))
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
        p = position if c.dist_norm_from_end_position else lifetime_start
        norm = np.hypot(p[:, 0] - self.arena_centre[0], p[:, 1] - self.arena_centre[1]) + c.dist_norm_radius
        pos = descriptor_positions(tokens[:, 0], tokens[:, 1], max_dist, norm, c.bin_scale, c.n_bins,
                                   c.ratio_when_no_tokens)
        cells = cells_of(pos, c.n_bins)
        if c.insert_fitness_lag:
            fit = fitness
        elif tuple(token_values) == (1.0, 1.0):
            fit = tokens.sum(axis=1).astype(float)
        else:
            fit = np.maximum(tokens[:, 0] * token_values[0] + tokens[:, 1] * token_values[1], 0.0)
        return Behaviours(pos, cells, np.asarray(fit, float).copy(), active.copy(), tokens.copy())

    def insert(self, b: Behaviours, genome: np.ndarray) -> np.ndarray:
        """Every robot inserts its genome into its own LocalMap (authors-code §9 step 3, §11; Q4, Q9)."""
        mask = None if self.config.inactive_insert_into_localmap else b.active
        return insert(self.maps, b.fitness, b.position, genome, self.sigma, np.arange(len(genome)), self.birth, mask)

    def select(self, order: np.ndarray, it: int, contacts: tuple[np.ndarray, np.ndarray, np.ndarray],
               genome: np.ndarray, active: np.ndarray, start: np.ndarray, position: np.ndarray, max_dist: np.ndarray,
               received: LocalMaps | None = None) -> None:
        """Selection and variation of every robot in ``order`` (authors-code §9 step 4, §13-§15).

        ``received`` is the maps receivers read: None means the live LocalMaps (Q6); the run driver
        passes a copy taken before the inserts for the paper's reading. ``contacts`` is the generation's
        (ptr, sender, fitness): receiver i heard ``sender[ptr[i]:ptr[i + 1]]`` (``contacts_from_pairs``).
        """
        rec = self.maps if received is None else received
        genome_prev = genome.copy() if self.treatment.selection_method == METHOD_FPS else genome[:1]
        sigma_prev = self.sigma.copy()
        ptr, sender, fit = contacts
        B.select_all(order, it, ptr, sender, fit, genome_prev, sigma_prev, self.maps.arrays(), rec.arrays(),
                     self.memory.arrays(), self.scratch.arrays(), genome, self.sigma, active, start, position,
                     max_dist, self.birth, self.rng_selection, self.rng_mutation, self.rng_init, self.opt, self.xopt)

    def swarm_map(self) -> LocalMaps:
        """The merge of every robot's LocalMap, with this run's merge rule (one row)."""
        return swarm_map(self.maps)
