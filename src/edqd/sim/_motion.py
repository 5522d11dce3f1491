"""The robots' moves (authors-code §6): dynamics, collisions with the wall, robots and token bodies, then the rays."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd.sim._grid import cell_xy, gather_at, grid_moved
from edqd.sim._params import DEG
from edqd.sim._sensing import cast_rays, is_near_wall, refresh_sensors


class Motion(NamedTuple):
    """The robots' dynamics: heading, speed, and what their controllers asked for."""

    heading: np.ndarray  # (N,) degrees in (-180, 180]
    speed: np.ndarray  # (N,)
    des_v: np.ndarray  # (N,)
    des_rot: np.ndarray  # (N,)


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _outside(x, y, prm):
    """Would a robot's body at (x, y) cross the arena's wall (authors-code §6.2)?"""
    ax = x - prm.cx
    ay = y - prm.cy
    lim = prm.arena_r - prm.robot_r
    return ax * ax + ay * ay > lim * lim


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _dynamics(speed, des_v, heading, des_rot, dvmax, vmax, rmax):
    """One move attempt's speed and heading (authors-code §6): the speed change and the rotation clamped."""
    dv = des_v - speed
    dv = min(max(dv, -dvmax), dvmax)
    v = min(max(speed + dv, -vmax), vmax)
    rot = min(max(des_rot, -rmax), rmax)
    hd = heading + rot
    if hd > 180.0:
        hd -= 360.0
    elif hd <= -180.0:
        hd += 360.0
    return v, hd


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def move_robot(i, obj, motion, grid, sens, prm, sensors, scratch):
    """One move of robot ``i`` (authors-code §6): dynamics, collision, then ray casts and the ground read.

    Speed approaches the desired speed by at most ``max_speed_delta`` and is clamped; the rotation is
    applied at once and the displacement uses the new heading. On a collision the robot stays where it
    was, the speed drops to 0 and the rotation is kept; the authors' code then re-runs the move at full
    speed, rotating twice (Q17), and skips the sensor refresh below full speed (Q18).

    The first attempt's speed, heading, their cos and sin, its target and the target's grid cell come from
    ``scratch.first[i]`` and ``scratch.first_cell[i]`` (``moves`` fills them); a re-run after a collision
    computes its own.
    """
    opos, orad = obj.opos, obj.orad
    heading, speed, des_v, des_rot = motion
    cand = scratch.cand
    vmax = prm.vmax
    dvmax = prm.dv_max
    rmax = prm.rot_max
    iu = np.uint64(i)  # unsigned: no test for a negative index per access
    x = opos[iu, 0]
    y = opos[iu, 1]
    first = scratch.first
    for _pass in range(3):
        if _pass == 0:  # computed beforehand (``moves``)
            v = first[iu, 0]
            hd = first[iu, 1]
            ch = first[iu, 2]
            sh = first[iu, 3]
            nx = first[iu, 4]
            ny = first[iu, 5]
            gx = scratch.first_cell[iu, 0]
            gy = scratch.first_cell[iu, 1]
        else:
            v, hd = _dynamics(speed[iu], des_v[iu], heading[iu], des_rot[iu], dvmax, vmax, rmax)
            h = hd * DEG
            ch = math.cos(h)
            sh = math.sin(h)
            nx = x + v * ch
            ny = y + v * sh
            gx, gy = cell_xy(nx, ny, prm)
        heading[iu] = hd
        speed[iu] = v
        n, touch = gather_at(nx, ny, gx, gy, prm.gather_r2, i, grid, prm, cand, orad, prm.robot_r)
        if v == 0.0 or not (_outside(nx, ny, prm) or touch):  # the wall, a robot or a token body (authors-code §6.2)
            opos[iu, 0] = nx
            opos[iu, 1] = ny
            if v != 0.0:
                grid_moved(i, nx, ny, gy * prm.grid_w + gx, grid)
            cast_rays(i, ch, sh, n, is_near_wall(nx, ny, prm), obj, sens, prm, sensors, scratch)
            return
        # collision: stay, desired speed 0, speed one step towards 0 (authors-code §6.2)
        des_v[iu] = 0.0
        if v > 0.0:
            v = max(v - 1.0, 0.0)
        else:
            v = min(v + 1.0, 0.0)
        if abs(v) < 1.0:
            v = 0.0
        speed[iu] = v
        if v != 0.0 and prm.double_rot:
            continue  # the authors' recursive second pass: speed -> 0, rotation again, rays cast
        speed[iu] = 0.0
        if v != 0.0 or not prm.skip_refresh:
            refresh_sensors(i, obj, heading, grid, sens, prm, sensors, scratch)
        return


@njit(cache=True, error_model="numpy", _nrt=False)
def moves(order, obj, motion, grid, sens, prm, sensors, scratch):
    """All robots move one after the other; each sees the earlier ones at their new places (authors-code §2).

    Speed: a robot's first move attempt (speed, heading, their cos and sin, the target and its grid cell)
    does not depend on the others' moves, so all of them are computed first, in one loop of independent
    iterations. The loop of moves is one chain of dependent steps (each move reads the grid the last one
    wrote); libm's sin and cos and the target's arithmetic no longer stand at the start of each link
    (``benchmarks/ab_kernels.py``; precomputing the target's wall tests too was slower; the measurements:
    docs/performance.md).
    """
    heading, speed, des_v, des_rot = motion
    opos = obj.opos
    first, first_cell = scratch.first, scratch.first_cell
    for i in range(first.shape[0]):
        v, hd = _dynamics(speed[i], des_v[i], heading[i], des_rot[i], prm.dv_max, prm.vmax, prm.rot_max)
        h = hd * DEG
        ch = math.cos(h)
        sh = math.sin(h)
        nx = opos[i, 0] + v * ch
        ny = opos[i, 1] + v * sh
        first[i, 0] = v
        first[i, 1] = hd
        first[i, 2] = ch
        first[i, 3] = sh
        first[i, 4] = nx
        first[i, 5] = ny
        first_cell[i, 0], first_cell[i, 1] = cell_xy(nx, ny, prm)
    for k in range(order.shape[0]):
        move_robot(order[k], obj, motion, grid, sens, prm, sensors, scratch)
