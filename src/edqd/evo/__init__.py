"""EDQD's evolution: the treatments, the generation boundary and variation (authors-code §9, §13-15).

Import these names from ``edqd.evo``, never from the private modules. The maps themselves (LocalMaps,
the descriptor, insert, merge, the swarm-map and their scores) are ``edqd.maps``.

Treatments and the generation boundary (``_config``, ``_evolution``, ``_boundary``; authors-code §9, §13-15):
    TREATMENTS, Treatment, treatment    the five treatments' keys (EDQD-R/M1/M2/M3, mEDEA-fps)
    EvoConfig, EvoConfigError           evolution parameters and quirk switches, validated
    Evolution, Behaviours               one run's maps and state; insert and select at a boundary
    random_genomes                      the genomes a run starts with: the one initialiser (a swarm's too)
    EvoParams, evo_params               the selection kernels' switches, fixed once per run
    MEM_NONE, MEM_PERSISTENT, MEM_PAPER_M3
                                        values of ``EvoParams.memory``: what becomes of the merged map
    select_random_map, select_merged_map, select_fps
                                        one selection kernel per method (EDQD-R; EDQD-M1..M3; mEDEA-fps)
    contacts_from_pairs                 the contact lists selection reads, from (sender, receiver) pairs
    select_filled_cell                  uniform pick among a map's filled cells by rejection (Numba, §13.2)

Variation (``_variation``; authors-code §14, quirks Q24, Q33, Q34):
    update_sigma, reflect, mutate, vary, init_weights
    BOUNDS_REFLECT, BOUNDS_CLIP, MUTATION_BOUNDS_MODES, bounds_mode_code
    INIT_DISCRETE_800, INIT_UNIFORM, INIT_WEIGHTS_MODES, init_mode_code
"""

from edqd.evo._boundary import (
    MEM_NONE,
    MEM_PAPER_M3,
    MEM_PERSISTENT,
    EvoParams,
    contacts_from_pairs,
    select_filled_cell,
    select_fps,
    select_merged_map,
    select_random_map,
)
from edqd.evo._config import (
    FPS_ALL_ZERO,
    M3_MODES,
    TREATMENTS,
    EvoConfig,
    EvoConfigError,
    Treatment,
    treatment,
)
from edqd.evo._evolution import Behaviours, Evolution, evo_params, random_genomes
from edqd.evo._variation import (
    BOUNDS_CLIP,
    BOUNDS_REFLECT,
    INIT_DISCRETE_800,
    INIT_UNIFORM,
    INIT_WEIGHTS_MODES,
    MUTATION_BOUNDS_MODES,
    bounds_mode_code,
    init_mode_code,
    init_weights,
    mutate,
    reflect,
    update_sigma,
    vary,
)

__all__ = [
    # treatments, parameters and the boundary
    "TREATMENTS",
    "Treatment",
    "treatment",
    "EvoConfig",
    "EvoConfigError",
    "FPS_ALL_ZERO",
    "M3_MODES",
    "Evolution",
    "random_genomes",
    "Behaviours",
    "EvoParams",
    "evo_params",
    "MEM_NONE",
    "MEM_PERSISTENT",
    "MEM_PAPER_M3",
    "select_random_map",
    "select_merged_map",
    "select_fps",
    "contacts_from_pairs",
    "select_filled_cell",
    # variation
    "BOUNDS_CLIP",
    "BOUNDS_REFLECT",
    "INIT_DISCRETE_800",
    "INIT_UNIFORM",
    "INIT_WEIGHTS_MODES",
    "MUTATION_BOUNDS_MODES",
    "bounds_mode_code",
    "init_mode_code",
    "init_weights",
    "mutate",
    "reflect",
    "update_sigma",
    "vary",
]
