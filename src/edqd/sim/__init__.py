"""The Numba swarm simulator of the authors' foraging arena (authors-code §1-§8).

Public API:
    SimConfig, ConfigError    the world's parameters (authors' values by default) and their errors
    Swarm, SimState           the arena's state and the stepping functions evolution drives
    CONTACT_FIELDS            the SimState fields of the radio-contact table (checkpoints save them apart)
    grid_from_lists           the grid's SimState fields from an older run state's linked lists (same order)
    PlacementError            raised when robots or tokens find no free place
    HIT_NONE, HIT_TOKEN0, HIT_TOKEN1, HIT_ROBOT, HIT_WALL    what a ray reports

Pictures of the arena and animations are ``edqd.viz``'s: the simulator draws nothing and imports no
plotting library. Nor does it draw genomes: a ``Swarm`` takes its controllers' genomes from the caller, random
ones from evolution's one initialiser (``edqd.evo.random_genomes``, the genomes a run of that seed starts with).
"""

from edqd.sim._config import ConfigError, SimConfig
from edqd.sim._grid import grid_from_lists
from edqd.sim._placement import PlacementError
from edqd.sim._sensing import HIT_NONE, HIT_ROBOT, HIT_TOKEN0, HIT_TOKEN1, HIT_WALL
from edqd.sim._swarm import CONTACT_FIELDS, SimState, Swarm

__all__ = [
    # configuration
    "SimConfig",
    "ConfigError",
    # state and stepping
    "Swarm",
    "SimState",
    "CONTACT_FIELDS",
    "grid_from_lists",
    "PlacementError",
    # ray hit codes
    "HIT_NONE",
    "HIT_TOKEN0",
    "HIT_TOKEN1",
    "HIT_ROBOT",
    "HIT_WALL",
]
