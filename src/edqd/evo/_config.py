"""Evolution parameters: the five treatments and every switch of the authors' code (authors-code §1, §13, §19).

Defaults reproduce the authors' code; each switch named after a quirk (Qn) has the paper's reading as
its alternative, so the fidelity ablation can measure what each changes.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from edqd._validate import ConfigError, check_types, field_check
from edqd.evo._variation import INIT_WEIGHTS_MODES, MUTATION_BOUNDS_MODES
from edqd.maps import BIN_SCALE_AUTHORS, TIE_BREAK_MODES, EliteRule


@dataclass(frozen=True, slots=True)
class Treatment:
    """The six per-treatment keys of the authors' configs (authors-code §1, §13.1)."""

    name: str
    map_selection: bool  # gEDQDMapSelection: broadcast maps (EDQD) or genomes (mEDEA)
    only_keep_maps_for_generation: bool  # gEDQDOnlyKeepMapsForGeneration: false = persistent MemoryMap
    merge_all_maps_into_local_map: bool  # gEDQDMergeAllMapsIntoLocalMap (M3)
    selection_method: int  # gSelectionMethod: 0 random map, 1 merged map, 8 fitness-proportionate


TREATMENTS: dict[str, Treatment] = {
    t.name: t
    for t in (
        Treatment("EDQD-R", True, True, False, 0),
        Treatment("EDQD-M1", True, True, False, 1),
        Treatment("EDQD-M2", True, False, False, 1),
        Treatment("EDQD-M3", True, False, True, 1),
        Treatment("mEDEA-fps", False, True, False, 8),
    )
}
METHOD_RANDOM_MAP, METHOD_MERGED_MAP, METHOD_FPS = 0, 1, 8

M3_MODES = ("memory_into_local", "paper")
FPS_ALL_ZERO = ("lowest_id", "uniform")


def treatment(name: str) -> Treatment:
    """The treatment called ``name``, or a ValueError listing the allowed names."""
    if name not in TREATMENTS:
        raise ValueError(f"treatment: got {name!r}, allowed: {list(TREATMENTS)}")
    return TREATMENTS[name]


MAX_BINS = 1000
"""Bins per feature: 1000 x 1000 cells per LocalMap (the paper: 15 x 15); edqd.config checks the memory too."""
MAX_DIST_NORM_RADIUS = 1e6
MAX_SIGMA = 10.0


EvoConfigError = ConfigError
"""edqd._validate's ConfigError, under the name evolution's callers import (``from edqd.evo import EvoConfigError``)."""


@dataclass(frozen=True, slots=True)
class EvoConfig:
    """Evolution parameters shared by all treatments (authors' values by default)."""

    n_bins: int = 15  # gEDQDNbOfIntervals
    insert_fit_epsilon: float = 1.0  # Q4 gEDQDFitEpsilon; the paper's reading is 0
    merge_fit_epsilon: float = 0.0  # Q5
    merge_tie_break: bool = True  # Q5; the paper's reading is false
    tie_break: str = "misscaled"  # Q3; "cell_centre" is the paper's reading
    dist_norm_from_end_position: bool = True  # Q1; false normalises from the lifetime's start
    dist_norm_radius: float = 500.0  # Q2 gArenaRadius; the free disc's radius is 479.5
    bin_scale: float = BIN_SCALE_AUTHORS  # Q19: 14.5, the authors'; 15 gives 15 equal bins
    ratio_when_no_tokens: float = 0.5  # Q20
    insert_fitness_lag: bool = True  # Q31: a token collected at the boundary counts in the ratio only
    received_maps_live: bool = True  # Q6; false: the senders' maps as they were during the generation
    inactive_insert_into_localmap: bool = True  # Q9
    inactive_stale_distance: bool = True  # Q9
    inactive_keep_sigma: bool = True  # Q11
    fps_all_zero: str = "lowest_id"  # Q12; "uniform" is the paper's reading
    memory_map_requires_contact: bool = True  # Q14
    m3_mode: str = "memory_into_local"  # Q15; "paper": SelectMap = merge(received, LocalMap), no MemoryMap
    include_local_map_in_select: bool = False  # Q15 gEDQDIncludeLocalMapForSelectionMerge
    sigma_ref: float = 0.1  # gSigmaRef, the initial sigma
    sigma_min: float = 0.001
    sigma_max: float = 0.5
    sigma_update_step: float = 0.35  # gUpdateSigmaStep
    sigma_update_prob: float = 0.01  # Q24: the authors' dice give 1/100
    init_weights: str = "discrete_800"  # Q33
    mutation_bounds: str = "reflect"  # Q34

    def __post_init__(self) -> None:
        check_types(self, "evo")

        need = field_check(self, "evo")

        need(isinstance(self.n_bins, int) and 2 <= self.n_bins <= MAX_BINS, "n_bins", f"an integer in [2, {MAX_BINS}]")
        need(self.insert_fit_epsilon >= 0, "insert_fit_epsilon", ">= 0")
        need(self.merge_fit_epsilon >= 0, "merge_fit_epsilon", ">= 0")
        need(self.tie_break in TIE_BREAK_MODES, "tie_break", str(tuple(TIE_BREAK_MODES)))
        need(0 < self.dist_norm_radius <= MAX_DIST_NORM_RADIUS, "dist_norm_radius",
             f"in (0, {MAX_DIST_NORM_RADIUS:g}]")
        need(self.bin_scale in (self.n_bins - 0.5, float(self.n_bins)), "bin_scale",
             f"n_bins - 0.5 = {self.n_bins - 0.5} (authors) or n_bins = {self.n_bins} (paper)")
        need(0 <= self.ratio_when_no_tokens <= 1, "ratio_when_no_tokens", "in [0, 1]")
        need(self.fps_all_zero in FPS_ALL_ZERO, "fps_all_zero", str(FPS_ALL_ZERO))
        need(self.m3_mode in M3_MODES, "m3_mode", str(M3_MODES))
        need(0 < self.sigma_min <= self.sigma_ref <= self.sigma_max, "sigma_ref",
             f"sigma_min ({self.sigma_min}) <= sigma_ref <= sigma_max ({self.sigma_max}), sigma_min > 0")
        # the weights lie in [-1, 1], reflected with a period of 4 (Q34): a far larger step is a uniform draw
        need(self.sigma_max <= MAX_SIGMA, "sigma_max", f"<= {MAX_SIGMA:g}")
        need(0 < self.sigma_update_step < 1, "sigma_update_step", "in (0, 1)")
        need(0 <= self.sigma_update_prob <= 1, "sigma_update_prob", "in [0, 1]")
        need(self.init_weights in INIT_WEIGHTS_MODES, "init_weights", str(tuple(INIT_WEIGHTS_MODES)))
        need(self.mutation_bounds in MUTATION_BOUNDS_MODES, "mutation_bounds", str(tuple(MUTATION_BOUNDS_MODES)))

    @property
    def elite_rule(self) -> EliteRule:
        """The insert and merge rule of this config's maps (Q3-Q5), fixed once where the maps are made."""
        return EliteRule.from_config(self)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EvoConfig:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise EvoConfigError(f"evo: unknown key(s) {unknown}; allowed: {sorted(known)}")
        return cls(**d)
