"""The arena's constants as the kernels read them: one named tuple of scalars, made from the config once.

Each field has one Python type (float, bool or int) whatever the config holds, so that Numba compiles, and
caches, one version of every kernel.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from edqd.sim._config import SimConfig

DEG = math.pi / 180.0  # radians per degree: headings and rotations are in degrees (authors-code §6)


class Params(NamedTuple):
    """The arena's constants and the authors'-code switches, as the kernels read them (``kernel_params``)."""

    cx: float  # arena centre
    cy: float
    arena_r: float  # radius of the free disc
    robot_r: float  # robot body radius
    token_body_r: float  # token body radius (an obstacle)
    footprint_r: float  # token footprint radius (collection)
    sensor_range: float  # ray length
    vmax: float  # maximum speed
    dv_max: float  # maximum speed change per iteration
    rot_max: float  # maximum rotation per iteration, degrees
    inv_cell: float  # 1 / grid cell side
    gather_r2: float  # squared radius of a robot's ray neighbourhood (``gather``)
    radio_r: float  # radio disc radius (disc mode)
    tinit_x: float  # the authors' token distribution: centre and half-sizes (authors-code §3.5)
    tinit_y: float
    tinit_w: float
    tinit_h: float
    reach: float  # farthest a ray reaches from the robot centre
    value0: float  # fitness per token of group 0 and 1 (the battery's poison: negative)
    value1: float
    value_dist: float  # fitness per pixel of the maximum distance from the start (the battery's relocate_distance)
    ring2: float  # squared inner radius of the token ring (the battery's relocate; 0: anywhere)
    double_rot: bool  # Q17: a collision at full speed re-runs the move, rotating twice
    skip_refresh: bool  # Q18: no sensor refresh after a collision below full speed
    radio_disc: bool  # Q8: radio to every robot within radio_r, not along the rays
    floor_display: bool  # Q22/Q30: the ground sensor reads the displayed colour, not the token id code
    maxdist_int: bool  # Q32: distances from the start truncated to integers
    shared_credit: bool  # Q29: a second robot on a footprint in the same step counts the token too
    token_uniform: bool  # tokens uniform on the disc instead of the authors' distribution
    grid_w: int  # grid cells per side
    n_robots: int


def kernel_params(c: SimConfig) -> Params:
    """The config's values as the kernels read them: one named tuple of floats, switches and two counts.

    Each field has one Python type (float, bool or int) whatever the config holds, so that Numba compiles,
    and caches, one version of every kernel.
    """
    cx, cy = c.arena_centre
    tix, tiy = c.token_init_centre
    tiw, tih = c.token_init_size
    v0, v1 = c.token_values
    return Params(
        cx=float(cx), cy=float(cy), arena_r=float(c.arena_radius), robot_r=float(c.robot_radius),
        token_body_r=float(c.token_body_radius), footprint_r=float(c.token_footprint_radius),
        sensor_range=float(c.sensor_range), vmax=float(c.max_speed), dv_max=float(c.max_speed_delta),
        rot_max=float(c.max_rotation), inv_cell=1.0 / c.grid_cell,
        gather_r2=float((c.ray_reach + max(c.token_body_radius, c.robot_radius)) ** 2),
        radio_r=float(c.radio_radius), tinit_x=float(tix), tinit_y=float(tiy), tinit_w=float(tiw),
        tinit_h=float(tih), reach=float(c.ray_reach), value0=float(v0), value1=float(v1),
        value_dist=float(c.distance_value) / float(c.arena_radius),
        ring2=float((c.token_min_radius * c.arena_radius) ** 2),
        double_rot=bool(c.collision_double_rotation), skip_refresh=bool(c.collision_skip_sensor_refresh),
        radio_disc=c.radio_mode == "disc", floor_display=c.floor_input == "display_colour",
        maxdist_int=bool(c.max_dist_integer), shared_credit=bool(c.shared_token_credit),
        token_uniform=c.token_distribution == "uniform_disc", grid_w=math.ceil(c.world_size / c.grid_cell),
        n_robots=int(c.n_robots),
    )
