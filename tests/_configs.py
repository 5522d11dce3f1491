"""The tiny config the config, CLI and bad-input tests start from, and a copy of it with one value changed."""

from __future__ import annotations

import copy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG_YAML = ROOT / "config.yaml"
TINY = {
    "sim": {"n_robots": 6, "token_counts": [4, 4], "arena_radius": 60.0, "robot_init_area": [460, 460, 80, 80],
            "token_init_size": [120, 120]},
    "evo": {"dist_norm_radius": 60.0},
    "run": {"lifetime": 20, "generations": 2, "checkpoint_every": 1, "log_every": 1},
}
"""Six robots in a 60 px arena, two generations of 20 iterations: a whole run in a second."""


def with_value(section: str, key: str, value) -> dict:
    """A deep copy of TINY with ``section.key = value``."""
    cfg = copy.deepcopy(TINY)
    cfg[section][key] = value
    return cfg
