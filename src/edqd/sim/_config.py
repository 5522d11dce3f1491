"""The simulator's configuration: every world parameter of the authors' setup, in one object.

Defaults are the values of the authors' GECCO 2018 configs (authors-code §1, §3-§8); the switches marked
"Qn" select between the authors' code (default) and the paper's text (authors-code §19).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

from edqd._validate import ConfigError, check_types, field_check

# Sensor layout of the authors' 12-sensor robot image (authors-code §4.1): origin as (forward, right) offsets
# from the body centre in px, and the ray angle relative to the heading in degrees (positive = right,
# screen coordinates with y pointing down).
SENSOR_ORIGINS: tuple[tuple[float, float], ...] = (
    (0, -2), (1, -2), (1, -1), (2, -1), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2), (-1, 1), (-2, 0), (-1, -1),
)
SENSOR_ANGLES: tuple[float, ...] = (-90, -45, -30, -15, 0, 15, 30, 45, 90, 135, 180, -135)

TOKEN_DISTRIBUTIONS = ("gaussian_polar", "uniform_disc")
RADIO_MODES = ("sensor_rays", "disc")
FLOOR_INPUTS = ("token_id_colour", "display_colour")


MAX_ROBOTS = 100_000
MAX_WORLD = 100_000.0
"""px: 100 times the authors' world; the neighbour grid of a larger one alone would not fit in memory."""
MAX_TOKENS = 1_000_000
MAX_SENSORS = 64
MAX_PLACEMENT_TRIALS = 10_000_000
MAX_TOKEN_VALUE = 1e6
"""Fitness per token: the maps keep fitness in float32, exact for integers up to 2**24."""


@dataclass(frozen=True, slots=True)
class SimConfig:
    """World parameters; a run is a pure function of (SimConfig, seed).

    Distances are in px of the authors' 1000 x 1000 image, angles in degrees, times in iterations.
    """

    n_robots: int = 200
    world_size: float = 1000.0
    arena_centre: tuple[float, float] = (500.0, 500.0)
    arena_radius: float = 479.5  # equivalent radius of the free disc of env_circle1000 (authors-code §3.1)
    robot_radius: float = 2.5  # 5 x 5 diamond mask (authors-code §3.3)
    # robots start at integer positions in this box (x, y, width, height), authors-code §3.4
    robot_init_area: tuple[float, float, float, float] = (200.0, 200.0, 600.0, 600.0)
    robot_init_min_gap: float = 6.0  # reject a start within a 6-px box of an earlier robot
    placement_max_trials: int = 1000  # gLocationFinderMaxNbOfTrials
    token_counts: tuple[int, int] = (150, 150)  # group 0 (displayed green), group 1 (red); authors-code §1
    group_names: tuple[str, str] = ("green", "red")  # Q22, cosmetic
    token_body_radius: float = 4.0  # Q28: solid body, an obstacle
    token_footprint_radius: float = 8.0  # Q28: collection when the robot centre is inside
    token_distribution: str = "gaussian_polar"  # Q27; "uniform_disc" is the paper's "uniformly distributed"
    token_init_centre: tuple[float, float] = (500.0, 500.0)
    token_init_size: tuple[float, float] = (1000.0, 1000.0)
    shared_token_credit: bool = True  # Q29: two robots on one footprint both count the token
    # Beyond the paper (the battery of changed worlds, edqd.battery); the defaults are the paper's world.
    token_values: tuple[float, float] = (1.0, 1.0)  # fitness per collected token of group 0, 1 (poison: < 0)
    token_min_radius: float = 0.0  # tokens are placed only beyond this fraction of arena_radius from its centre
    distance_value: float = 0.0  # fitness per arena radius of the lifetime's maximum distance from its start
    sensor_range: float = 16.0
    max_speed: float = 2.0  # px / iteration
    max_speed_delta: float = 2.0  # largest change of speed per iteration
    max_rotation: float = 30.0  # degrees / iteration
    collision_double_rotation: bool = True  # Q17
    collision_skip_sensor_refresh: bool = True  # Q18
    radio_mode: str = "sensor_rays"  # Q8; "disc": every robot whose centre is within radio_disc_radius
    radio_disc_radius: float | None = None  # None: the rays' reach from the centre (origin + range)
    floor_input: str = "token_id_colour"  # Q30
    max_dist_integer: bool = True  # Q32
    sensor_origins: tuple[tuple[float, float], ...] = field(default=SENSOR_ORIGINS)
    sensor_angles: tuple[float, ...] = field(default=SENSOR_ANGLES)

    def __post_init__(self) -> None:
        self.validate()

    # --- derived quantities -------------------------------------------------------------------
    @property
    def n_sensors(self) -> int:
        return len(self.sensor_angles)

    @property
    def n_inputs(self) -> int:
        """5 values per sensor (distance and four object flags) and 3 ground values (authors-code §5.1)."""
        return 5 * self.n_sensors + 3

    @property
    def n_weights(self) -> int:
        """Perceptron with 2 tanh outputs and no bias (authors-code §5.2, Q26)."""
        return 2 * self.n_inputs

    @property
    def n_tokens(self) -> int:
        return int(sum(self.token_counts))

    @property
    def ray_reach(self) -> float:
        """Farthest point of any ray from the robot centre."""
        return max(math.hypot(f, r) for f, r in self.sensor_origins) + self.sensor_range

    @property
    def radio_radius(self) -> float:
        return self.ray_reach if self.radio_disc_radius is None else float(self.radio_disc_radius)

    @property
    def grid_cell(self) -> float:
        """Cell size of the neighbour grid: a 3 x 3 block of cells covers every interaction."""
        return max(
            self.ray_reach + max(self.token_body_radius, self.robot_radius),
            self.radio_radius if self.radio_mode == "disc" else 0.0,
            2 * self.token_footprint_radius,
            self.token_footprint_radius + self.robot_radius,
            self.robot_radius + self.token_body_radius + self.max_speed,
        )

    # --- validation ---------------------------------------------------------------------------
    def validate(self) -> None:
        """Raise ConfigError naming the field, the value given and what is allowed."""
        check_types(self, "sim")

        need = field_check(self, "sim")

        # Upper bounds: what a run of this simulator can mean (MAX_* below), so that a typo such as 1e9 is refused
        # here rather than as a MemoryError, a run that never ends or a degenerate one (edqd.config checks the
        # memory a run needs).
        need(isinstance(self.n_robots, int) and 1 <= self.n_robots <= MAX_ROBOTS, "n_robots",
             f"an integer in [1, {MAX_ROBOTS}]")
        need(0 < self.world_size <= MAX_WORLD, "world_size", f"in (0, {MAX_WORLD:g}] px")
        need(self.arena_radius > 0, "arena_radius", "> 0")
        cx, cy = self.arena_centre
        need(
            cx - self.arena_radius >= 0 and cx + self.arena_radius <= self.world_size
            and cy - self.arena_radius >= 0 and cy + self.arena_radius <= self.world_size,
            "arena_radius", "an arena disc inside the world square",
        )
        need(self.robot_radius > 0, "robot_radius", "> 0")
        need(len(self.token_counts) == 2 and all(isinstance(c, int) and 0 <= c <= MAX_TOKENS
                                                 for c in self.token_counts),
             "token_counts", f"two integers in [0, {MAX_TOKENS}]")
        need(self.robot_radius <= self.arena_radius, "robot_radius", f"<= arena_radius ({self.arena_radius})")
        need(self.token_body_radius > 0, "token_body_radius", "> 0")
        need(self.token_footprint_radius <= self.arena_radius, "token_footprint_radius",
             f"<= arena_radius ({self.arena_radius})")
        need(self.token_footprint_radius >= self.token_body_radius, "token_footprint_radius",
             f">= token_body_radius ({self.token_body_radius})")
        need(self.token_distribution in TOKEN_DISTRIBUTIONS, "token_distribution", str(TOKEN_DISTRIBUTIONS))
        need(self.radio_mode in RADIO_MODES, "radio_mode", str(RADIO_MODES))
        need(self.floor_input in FLOOR_INPUTS, "floor_input", str(FLOOR_INPUTS))
        need(0 < self.sensor_range <= self.world_size, "sensor_range", f"in (0, world_size = {self.world_size:g}]")
        # a robot that moves farther in one iteration than its rays reach jumps past what it senses
        need(0 < self.max_speed <= self.sensor_range, "max_speed",
             f"in (0, sensor_range = {self.sensor_range:g}] px per iteration")
        # a change larger than from full reverse to full forward limits nothing
        need(0 < self.max_speed_delta <= 2 * self.max_speed, "max_speed_delta",
             f"in (0, 2 x max_speed = {2 * self.max_speed:g}]")
        need(0 < self.max_rotation <= 180, "max_rotation", "in (0, 180]")
        need(MAX_SENSORS >= len(self.sensor_origins) == len(self.sensor_angles) >= 1, "sensor_origins",
             f"one (forward, right) origin per sensor angle, at most {MAX_SENSORS}")
        need(all(abs(v) <= self.world_size for o in self.sensor_origins for v in o), "sensor_origins",
             f"offsets within world_size ({self.world_size:g}) of the body centre")
        need(1 <= self.placement_max_trials <= MAX_PLACEMENT_TRIALS, "placement_max_trials",
             f"in [1, {MAX_PLACEMENT_TRIALS}]")
        need(0 <= self.robot_init_min_gap <= self.world_size, "robot_init_min_gap",
             f"in [0, world_size = {self.world_size:g}]")
        need(all(0 <= v <= 10 * MAX_WORLD for v in self.token_init_size), "token_init_size",
             f"two numbers in [0, {10 * MAX_WORLD:g}]")
        need(len(self.token_values) == 2 and all(abs(v) <= MAX_TOKEN_VALUE for v in self.token_values),
             "token_values", f"two numbers in [-{MAX_TOKEN_VALUE:g}, {MAX_TOKEN_VALUE:g}] (fitness per token of "
             "each group)")
        need(isinstance(self.distance_value, int | float) and abs(self.distance_value) <= MAX_TOKEN_VALUE,
             "distance_value", f"a number in [-{MAX_TOKEN_VALUE:g}, {MAX_TOKEN_VALUE:g}] (fitness per arena radius "
             "of the maximum distance from the start)")
        ring = self.token_min_radius * self.arena_radius
        need(0 <= self.token_min_radius < 1 and ring < self.arena_radius - self.token_footprint_radius,
             "token_min_radius", f"a fraction in [0, 1) whose ring leaves room for a footprint (radius "
             f"{self.token_footprint_radius}) inside the arena (radius {self.arena_radius})")
        self._check_robots_fit(need)
        need(self.radio_disc_radius is None or 0 < self.radio_disc_radius <= self.world_size, "radio_disc_radius",
             f"None or in (0, world_size = {self.world_size:g}]")

    def _check_robots_fit(self, need) -> None:
        """The swarm must fit its start box (authors-code §3.4), else placement would fail only once a run starts.

        Starts are the integer offsets 5 .. ceil(w - 10) + 4 inside the box (x, y, w, h), and two starts must
        differ by more than ``robot_init_min_gap`` in x or y. In ceil(n / d) strips of d = floor(gap) + 1
        consecutive columns, each holds at most ceil(n_y / d) starts: the most that can fit, before the arena
        disc and the tokens take their share (random placement may still fail below it: PlacementError).
        """
        x0, y0, w, h = self.robot_init_area
        need(w > 10 and h > 10, "robot_init_area",
             "(x, y, width, height) with width and height > 10 (robots start 5 px inside the box)")
        nx, ny = math.ceil(w - 10), math.ceil(h - 10)
        d = math.floor(self.robot_init_min_gap) + 1
        most = math.ceil(nx / d) * math.ceil(ny / d)
        need(self.n_robots <= most, "n_robots",
             f"at most {most} robots in sim.robot_init_area {self.robot_init_area} with starts more than "
             f"sim.robot_init_min_gap ({self.robot_init_min_gap}) px apart")
        # the start nearest to the arena's centre must lie inside the free disc
        cx, cy = self.arena_centre
        px = x0 + 5 + min(max(round(cx - x0 - 5), 0), nx - 1)
        py = y0 + 5 + min(max(round(cy - y0 - 5), 0), ny - 1)
        need(math.hypot(px - cx, py - cy) <= self.arena_radius - self.robot_radius, "robot_init_area",
             f"a box that overlaps the arena disc (centre {self.arena_centre}, radius {self.arena_radius} "
             f"less robot_radius {self.robot_radius})")

    # --- conversion ---------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The fields as a mapping; the battery's rules only when set (BEYOND_THE_PAPER).

        So a run of the paper's world keeps the config record, digest and checkpoints it had before they existed.
        """
        d = asdict(self)
        for name in BEYOND_THE_PAPER:
            if d[name] == _DEFAULTS[name]:
                del d[name]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SimConfig:
        """Build from a (YAML) mapping; unknown keys are errors, lists become tuples."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise ConfigError(f"sim: unknown key(s) {unknown}; allowed: {sorted(known)}")
        kw = {}
        for k, v in d.items():
            if isinstance(v, list):
                v = tuple(tuple(x) if isinstance(x, list) else x for x in v)
            kw[k] = v
        return cls(**kw)

    def sensor_table(self) -> np.ndarray:
        """(n_sensors, 4) float64: forward offset, right offset, cos(angle), sin(angle)."""
        t = np.empty((self.n_sensors, 4))
        for k, ((f, r), a) in enumerate(zip(self.sensor_origins, self.sensor_angles, strict=True)):
            t[k] = f, r, math.cos(math.radians(a)), math.sin(math.radians(a))
        return t


BEYOND_THE_PAPER = ("token_values", "token_min_radius", "distance_value")
"""Fields of the battery's changed worlds (edqd.battery): left out of ``to_dict`` at their defaults."""
_DEFAULTS = {f.name: f.default for f in fields(SimConfig)}
