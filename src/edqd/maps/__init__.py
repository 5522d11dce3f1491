"""The MAP-Elites maps of EDQD: storage, descriptor and binning, the elite rule, insert, merge, scores.

One library for every map of a run (authors-code §10-12): the LocalMaps, MemoryMaps and merged maps
that evolution (``edqd.evo``) keeps, the swarm-map that the run records, and the scores that the run's
history and the analysis report. Import these names from ``edqd.maps``, never from the private modules.

Storage (``_store``):
    LocalMaps                  every robot's LocalMap as one structure of arrays (R, B, B, ...), with its rule;
                               ``compact``/``load_compact`` are its checkpoint form
    MapArrays                  the six field arrays as the kernels take them (``LocalMaps.arrays()``)
    EMPTY, FIELDS              empty-cell fitness sentinel, the field order (``MapArrays``')
    flat_cells, cells_of_flat  a cell (i, j) as its flat index i * B + j in a map stored row-major, and back

Behaviour descriptor and binning (``_descriptor``; authors-code §10, quirks Q19-Q21):
    token_ratio                feature 0, n0 / (n0 + n1); 0.5 for no token
    descriptor_position(s)     scaled features (p0, p1) with the authors' 14.5 scale and clamps
    cell_of, cells_of          (floor(p0), floor(p1)) clamped to the grid
    N_BINS, BIN_SCALE_AUTHORS  15 bins per dimension, the authors' scale 14.5

The elite rule (``_rule``; quirks Q3-Q5), fixed once per map from the ``evo`` config:
    EliteRule, AUTHORS_RULE    insert and merge epsilons, merge tie-break switch, tie-break mode
    TIE_MISSCALED, TIE_CELL_CENTRE, TIE_BREAK_MODES, tie_mode_code
    KernelRule                 the rule's numbers as the kernels read them (``EliteRule.insert_kernel_rule`` etc.)

Insert and merge under the rule (``_elites``; authors-code §11-12):
    insert                     every robot's boundary insert into its own map, as a batch (Numba): an AddStatus each
    insert_single              the readable twin: one candidate into one map (plain Python)
    merge                      one map row into another
    merge_all                  every row of some maps into one map, in row order (a running best)
    swarm_map                  the merge of all LocalMaps, in robot order: the one swarm-map
    swarm_map_fitness          its fitness alone (the history's, every generation)
    AddStatus                  what an insert or merge did to a cell: NOT_ADDED, IMPROVED, NEW_CELL (pyribs')
    Merged                     a merge's count of cells filled (new_cells) and replaced (improved)
    tiebreak, insert_entry, merge_row, merge_cell   the Numba kernels, for evolution's selection kernels;
    Candidate, Candidates      with a candidate entry (one, or every robot's) as insert_entry and insert's
                               kernel take it

Scores (``_scores``):
    map_metrics                filled cells, coverage and QD-score of one map (history and analysis alike)
    filled_cells               number of filled cells
    coverage                   the fraction of filled cells, in [0, 1]
    qd_score                   sum of fitness over the filled cells
    n_occ                      distinct cells of the active robots' behaviours (the paper's diversity)
    check_maps, check_cells, check_mask, check_n_bins   the input checks of every map function
"""

from edqd.maps._descriptor import (
    BIN_SCALE_AUTHORS,
    N_BINS,
    cell_of,
    cells_of,
    descriptor_position,
    descriptor_positions,
    token_ratio,
)
from edqd.maps._elites import (
    IMPROVED,
    NEW_CELL,
    NOT_ADDED,
    AddStatus,
    Candidate,
    Candidates,
    Merged,
    insert,
    insert_entry,
    insert_single,
    merge,
    merge_all,
    merge_cell,
    merge_row,
    swarm_map,
    swarm_map_fitness,
    tiebreak,
)
from edqd.maps._rule import (
    AUTHORS_RULE,
    TIE_BREAK_MODES,
    TIE_CELL_CENTRE,
    TIE_MISSCALED,
    EliteRule,
    KernelRule,
    tie_mode_code,
)
from edqd.maps._scores import (
    check_cells,
    check_maps,
    check_mask,
    check_n_bins,
    coverage,
    filled_cells,
    map_metrics,
    n_occ,
    qd_score,
)
from edqd.maps._store import EMPTY, FIELDS, LocalMaps, MapArrays, cells_of_flat, flat_cells

__all__ = [
    # storage
    "EMPTY",
    "FIELDS",
    "LocalMaps",
    "MapArrays",
    "flat_cells",
    "cells_of_flat",
    # descriptor and binning
    "BIN_SCALE_AUTHORS",
    "N_BINS",
    "cell_of",
    "cells_of",
    "descriptor_position",
    "descriptor_positions",
    "token_ratio",
    # the elite rule
    "AUTHORS_RULE",
    "TIE_BREAK_MODES",
    "TIE_CELL_CENTRE",
    "TIE_MISSCALED",
    "EliteRule",
    "KernelRule",
    "tie_mode_code",
    # insert, merge, swarm-map, and what they did
    "AddStatus",
    "NOT_ADDED",
    "IMPROVED",
    "NEW_CELL",
    "Merged",
    "Candidate",
    "Candidates",
    "insert",
    "insert_single",
    "merge",
    "merge_all",
    "swarm_map",
    "swarm_map_fitness",
    "tiebreak",
    "insert_entry",
    "merge_row",
    "merge_cell",
    # scores
    "map_metrics",
    "filled_cells",
    "coverage",
    "qd_score",
    "n_occ",
    "check_maps",
    "check_cells",
    "check_mask",
    "check_n_bins",
]
