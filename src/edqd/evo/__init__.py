"""EDQD's evolutionary machinery: the map archive and variation (authors-code §10-14).

Import these names from ``edqd.evo``, never from the private modules.

Map storage (``_archive``):
    LocalMaps                  every robot's LocalMap as one structure of arrays (R, B, B, ...)
    EMPTY, N_BINS, FIELDS      empty-cell fitness sentinel, bins per dimension, field order

Behaviour descriptor and binning (authors-code §10, quirks Q19-Q21):
    token_ratio                feature 0, n0 / (n0 + n1); 0.5 for no token
    descriptor_position(s)     scaled features (p0, p1) with the authors' 14.5 scale and clamps
    cell_of                    (floor(p0), floor(p1)) clamped to the grid
    BIN_SCALE_AUTHORS          14.5

Insert, merge, select (authors-code §11-13, quirks Q3-Q5):
    tiebreak                   "misscaled" (authors) or "cell_centre" (paper) tie-break value
    TIE_MISSCALED, TIE_CELL_CENTRE, TIE_BREAK_MODES, tie_mode_code
    insert_one                 readable single insert (plain Python)
    insert_entry               the same rule as a Numba kernel on the raw arrays
    insert_all                 every robot's boundary insert into its own map (Numba)
    merge_row                  merge one map row into another (Numba)
    select_filled_cell         uniform pick among filled cells by rejection (Numba)
    swarm_map, coverage, qd_score, n_occupied

Treatments and the generation boundary (``_config``, ``_evolution``, ``_boundary``; authors-code §9, §13-15):
    TREATMENTS, Treatment, treatment    the five treatments' keys (EDQD-R/M1/M2/M3, mEDEA-fps)
    EvoConfig, EvoConfigError           evolution parameters and quirk switches, validated
    Evolution, Behaviours               one run's maps and state; insert and select at a boundary
    contacts_from_pairs                 the contact lists selection reads, from (sender, receiver) pairs

Variation (``_variation``; authors-code §14, quirks Q24, Q33, Q34):
    update_sigma, reflect, mutate, vary, init_weights
    BOUNDS_REFLECT, BOUNDS_CLIP, MUTATION_BOUNDS_MODES, bounds_mode_code
    INIT_DISCRETE_800, INIT_UNIFORM, INIT_WEIGHTS_MODES, init_mode_code
"""

from edqd.evo._archive import (
    BIN_SCALE_AUTHORS,
    EMPTY,
    FIELDS,
    N_BINS,
    TIE_BREAK_MODES,
    TIE_CELL_CENTRE,
    TIE_MISSCALED,
    LocalMaps,
    cell_of,
    cells_of,
    coverage,
    descriptor_position,
    descriptor_positions,
    insert_all,
    insert_entry,
    insert_one,
    merge_row,
    n_occupied,
    qd_score,
    select_filled_cell,
    swarm_map,
    tie_mode_code,
    tiebreak,
    token_ratio,
)
from edqd.evo._boundary import contacts_from_pairs
from edqd.evo._config import (
    FPS_ALL_ZERO,
    M3_MODES,
    TREATMENTS,
    EvoConfig,
    EvoConfigError,
    Treatment,
    treatment,
)
from edqd.evo._evolution import Behaviours, Evolution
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
    "Behaviours",
    "contacts_from_pairs",
    # map storage
    "EMPTY",
    "FIELDS",
    "N_BINS",
    "LocalMaps",
    # behaviour descriptor and binning
    "BIN_SCALE_AUTHORS",
    "cell_of",
    "cells_of",
    "descriptor_position",
    "descriptor_positions",
    "token_ratio",
    # tie-break, insert, merge, select, summaries
    "TIE_BREAK_MODES",
    "TIE_CELL_CENTRE",
    "TIE_MISSCALED",
    "coverage",
    "insert_all",
    "insert_entry",
    "insert_one",
    "merge_row",
    "qd_score",
    "n_occupied",
    "select_filled_cell",
    "swarm_map",
    "tie_mode_code",
    "tiebreak",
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
