"""The experiment's configuration: reading config.yaml, applying a preset, and checking one run's part.

config.yaml has the sections ``sim`` (the world, edqd.sim.SimConfig), ``evo`` (evolution,
edqd.evo.EvoConfig), ``run`` (lifetime, generations, checkpoints, logging) and, for the workflow,
``treatments``, ``seeds`` and the analysis settings. ``presets`` hold overrides merged on top.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from edqd._validate import MAX_GENERATIONS, MAX_LIFETIME, ConfigFileError, check_types, field_check
from edqd._yaml import read_config_mapping
from edqd.evo import EvoConfig
from edqd.sim import SimConfig

# ConfigFileError lives in edqd._validate (the analysis steps raise it without importing sim and evo); it is
# imported from here too, as before.


# The keys a config may hold, as the workflow's schema (workflow/schemas/config.schema.yaml) allows them, so that
# `edqd run --config` refuses a misspelt key as the workflow does (a test checks that the two agree). None: the
# section's keys are checked elsewhere (sim, evo, run by their dataclasses) or it has none (a value).
CONFIG_KEYS: dict[str, tuple[str, ...] | None] = {
    "preset": None,
    "presets": None,
    "treatments": None,
    "seeds": None,
    "run": None,
    "analysis": ("alpha", "drawn_seed", "smoothing_span", "dpi"),
    "animation": ("treatments", "every", "fps", "dpi"),
    "battery": ("changes", "colours", "poison_value", "relocate_min_radius", "relocate_distance_value",
                "scarcity_counts", "generations", "deploy", "deploy_maps", "recovery_fraction", "reference_window",
                "baseline_window", "plot_before", "default_target_changes"),
    "ablation": ("preset", "paper_reading"),
    "sim": None,
    "evo": None,
}
PRESET_KEYS = ("sim", "evo", "run", "treatments", "seeds", "analysis", "animation", "battery")


def _unknown(keys: object, allowed: tuple[str, ...] | list[str], where: str) -> None:
    unknown = sorted(str(k) for k in keys if k not in allowed)
    if unknown:
        raise ConfigFileError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(allowed)}")


def check_keys(cfg: dict[str, Any], where: str = "config") -> None:
    """Refuse a key the workflow's schema does not know: at the top level, in a preset, in a workflow section."""
    _unknown(cfg, list(CONFIG_KEYS), where)
    for section, keys in CONFIG_KEYS.items():
        value = cfg.get(section)
        if keys is not None and isinstance(value, dict):
            _unknown(value, keys, section)
    presets = cfg.get("presets")
    if isinstance(presets, dict):
        for name, preset in presets.items():
            if isinstance(preset, dict):
                _unknown(preset, PRESET_KEYS, f"presets.{name}")


def deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` merged in, recursively for mappings; neither input is changed."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def apply_preset(cfg: dict[str, Any], preset: str | None) -> dict[str, Any]:
    """The config with preset ``preset`` merged in (None or "paper": unchanged), presets removed."""
    presets = cfg.get("presets", {}) or {}
    if not isinstance(presets, dict):
        raise ConfigFileError(f"presets: must be a mapping of names to partial configs, got {presets!r}")
    base = {k: v for k, v in cfg.items() if k != "presets"}
    if preset in (None, "", "paper"):
        return base
    if preset not in presets:
        raise ConfigFileError(f"preset: got {preset!r}, allowed: {['paper', *sorted(map(str, presets))]}")
    if not isinstance(presets[preset], dict):
        raise ConfigFileError(f"presets.{preset}: must be a mapping (a partial config), got {presets[preset]!r}")
    return deep_merge(base, presets[preset])


def load_config(path: Path | str, preset: str | None = None) -> dict[str, Any]:
    """Read a YAML config strictly (edqd._yaml) and apply a preset."""
    path = Path(path)
    cfg = read_config_mapping(path)  # bounded, UTF-8, no aliases, no duplicate keys, a mapping (edqd._yaml)
    check_keys(cfg)
    cfg = apply_preset(cfg, preset)
    check_keys(cfg)
    return cfg




def physical_memory() -> int:
    """This machine's memory in bytes (0 where the system does not say)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 0


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Everything one run reads: the world, evolution, and the run's length and bookkeeping."""

    sim: SimConfig = field(default_factory=SimConfig)
    evo: EvoConfig = field(default_factory=EvoConfig)
    lifetime: int = 800  # gEvaluationTime, iterations per generation
    generations: int = 1000  # the paper's figures and tables are at generation 1000 (Q25)
    checkpoint_every: int = 50  # generations between checkpoints
    log_every: int = 10  # generations between progress lines

    def __post_init__(self) -> None:
        """Check every run field's type and range at construction, naming the field (ConfigFileError)."""
        check_types(self, "run", skip=("sim", "evo"))

        need = field_check(self, "run")

        for name, lo, hi in (("lifetime", 2, MAX_LIFETIME), ("generations", 1, MAX_GENERATIONS),
                             ("checkpoint_every", 1, MAX_GENERATIONS), ("log_every", 1, MAX_GENERATIONS)):
            v = getattr(self, name)
            need(isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi, name, f"an integer in [{lo}, {hi}]")
        self._check_memory()

    def memory_estimate(self) -> dict[str, int]:
        """Bytes of a run's largest arrays, by what they hold (an upper estimate: every treatment's maps).

        The LocalMaps and MemoryMaps (per robot and cell: fitness, position, genome, sigma, robot, birth, as
        edqd.maps allocates them; with the run-global elite map's three one-row maps, edqd.authors_record) and the
        neighbour grid's cell starts (edqd.sim).
        """
        sim, evo = self.sim, self.evo
        cell_bytes = 4 + 16 + 4 * sim.n_weights + 4 + 4 + 4
        grid_w = math.ceil(sim.world_size / sim.grid_cell)
        return {"maps (sim.n_robots x evo.n_bins^2, LocalMap and MemoryMap)": (2 * sim.n_robots + 3)
                * evo.n_bins ** 2 * cell_bytes, "neighbour grid (sim.world_size)": 8 * (grid_w * grid_w + 2)}

    def _check_memory(self) -> None:
        """Refuse, before anything is allocated, a run that cannot fit this machine's memory."""
        need = self.memory_estimate()
        total, have = sum(need.values()), physical_memory()
        if have and total > have:
            parts = ", ".join(f"{what} {b / 2**30:.1f} GiB" for what, b in need.items())
            raise ConfigFileError(f"config: a run of this config needs at least {total / 2**30:.1f} GiB ({parts}), "
                                  f"more than this machine's {have / 2**30:.1f} GiB: lower those fields")

    @classmethod
    def from_dict(cls, cfg: dict[str, Any]) -> RunConfig:
        """From the ``sim``, ``evo`` and ``run`` sections of a loaded config (other known sections ignored)."""
        if not isinstance(cfg, dict):
            raise ConfigFileError(f"config: must be a mapping, got {cfg!r}")
        _unknown(cfg, list(CONFIG_KEYS), "config")
        for section in ("sim", "evo", "run"):
            if section not in cfg:
                raise ConfigFileError(f"config: missing section {section!r} (it may be empty: {section}: {{}})")
            if not isinstance(cfg[section] or {}, dict):
                raise ConfigFileError(f"config.{section}: must be a mapping, got {cfg[section]!r}")
        run = dict(cfg["run"] or {})
        known = {f.name for f in fields(cls)} - {"sim", "evo"}
        unknown = sorted(set(run) - known)
        if unknown:
            raise ConfigFileError(f"run: unknown key(s) {unknown}; allowed: {sorted(known)}")
        for key in ("lifetime", "generations"):
            if key not in run:
                raise ConfigFileError(f"run.{key}: missing (the paper: lifetime 800, generations 1000)")
        return cls(sim=SimConfig.from_dict(cfg["sim"] or {}), evo=EvoConfig.from_dict(cfg["evo"] or {}), **run)

    def to_dict(self) -> dict[str, Any]:
        """The config as the config file's three sections, ``{"sim": ..., "evo": ..., "run": ...}``."""
        d = asdict(self)
        d.pop("sim")
        return {"sim": self.sim.to_dict(), "evo": d.pop("evo"), "run": d}

    def simulation_dict(self) -> dict[str, Any]:
        """What determines a run's results (not its bookkeeping): the key of its checkpoints."""
        d = self.to_dict()
        d["run"] = {"lifetime": self.lifetime, "generations": self.generations}
        return d

    def digest(self) -> str:
        """16 hex digits of the simulation_dict's SHA-256: a run's checkpoint belongs to this config only."""
        return hashlib.sha256(json.dumps(self.simulation_dict(), sort_keys=True).encode()).hexdigest()[:16]
