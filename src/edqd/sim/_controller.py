"""The robots' controllers (authors-code §5, §8): broadcast, distance from the start, the network, fitness."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from edqd._hash import table_shift as _table_shift
from edqd.sim._exp import CLAMP, exp_clamped
from edqd.sim._grid import gather
from edqd.sim._radio import add_contact
from edqd.sim._sensing import HIT_NONE, HIT_ROBOT


class Controllers(NamedTuple):
    """What the controller step reads and updates per robot, besides its sensors and motion."""

    active: np.ndarray  # (N,) bool
    genome: np.ndarray  # (N, n_weights) float64
    tokens: np.ndarray  # (N, 2) int64 collected per group in this lifetime
    fitness: np.ndarray  # (N,) float64
    start: np.ndarray  # (N, 2) start of the lifetime
    max_dist: np.ndarray  # (N,) maximum distance from the start


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def _tanh(x):
    """Tanh from one exp: about twice as fast as libm's tanh here, within 1e-16 of it in absolute terms.

    The exp is ``_exp.exp_clamped``, libm's own bits compiled inline. It clamps its argument to [-40, 40]; beyond,
    ``1 - 2 / (exp(y) + 1)`` rounds to exactly +-1 for any exp of ``y`` (``exp(40) > 2^57``), and is set so.
    """
    y = 2.0 * x
    t = 1.0 - 2.0 / (exp_clamped(y) + 1.0)
    t = 1.0 if y >= CLAMP else t
    return -1.0 if y <= -CLAMP else t


@njit(cache=True, error_model="numpy", inline="always", _nrt=False)
def perceptron(i, genome, sensors, tgroup, prm):
    """The 63-input, 2-output tanh perceptron without bias (authors-code §5); returns (v, rotation) desired.

    Inputs per sensor: distance / range and four flags (token group 0, token group 1, robot, wall);
    then the three ground values. The weight from input ii to output j is genome[2 ii + j].

    Speed: the sums are one chain of dependent additions, in the authors' input order, and its length sets
    the cost. A flag that is 0 adds 0 * w = +-0, which leaves a sum that is not -0 unchanged (the sums start
    at +0 and round to nearest, so they never become -0); a flag of 1 adds w itself. So only the one flag
    that is set on a hit is added, and the sums are the same bits as adding all four (for finite weights).
    """
    sdist, stype, ground = sensors.sdist, sensors.stype, sensors.ground
    ns = sdist.shape[1]
    inv_range = 1.0 / prm.sensor_range
    s0 = 0.0
    s1 = 0.0
    for k in range(ns):
        w = 10 * k
        d = sdist[i, k] * inv_range
        s0 += d * genome[i, w]
        s1 += d * genome[i, w + 1]
        ty = stype[i, k]
        if ty != HIT_NONE:  # the flag that is set; the other flags add +-0 (see above)
            s0 += genome[i, w + 2 * ty]
            s1 += genome[i, w + 2 * ty + 1]
    g = ground[i]
    if g < 0:
        cr = 1.0
        cg = 1.0
        cb = 1.0
    elif prm.floor_display:  # group 0 is displayed green, group 1 red (Q22, Q30)
        cr = 1.0 if tgroup[g] == 1 else 0.0
        cg = 1.0 if tgroup[g] == 0 else 0.0
        cb = 0.0
    else:  # the footprint colour encodes the token id + 1 (authors-code §4.3)
        code = g + 1
        cr = ((code >> 16) & 255) / 255.0
        cg = ((code >> 8) & 255) / 255.0
        cb = (code & 255) / 255.0
    w = 10 * ns
    s0 += cr * genome[i, w] + cg * genome[i, w + 2] + cb * genome[i, w + 4]
    s1 += cr * genome[i, w + 1] + cg * genome[i, w + 3] + cb * genome[i, w + 5]
    return prm.vmax * _tanh(s0), prm.rot_max * _tanh(s1)


@njit(cache=True, error_model="numpy", _nrt=False)
def controller_step(boundary, opos, ctl, motion, sensors, tgroup, contacts, grid, prm, cand):
    """The controllers of all robots (authors-code §8, §9 step 4, §10.2).

    Between boundaries an active robot broadcasts to the robots its rays hit first (or, in disc mode,
    to every robot within the radio radius), samples its distance from the start, runs its network and
    updates its fitness; broadcasts use the fitness of the previous step (Q31, Q13). At a boundary the
    token counters and fitness restart and nothing is sent. Inactive robots stand still.

    The contact table must have room for what this step adds (``contact_need``; the caller grows it).
    """
    active, genome, tokens, fitness, start, max_dist = ctl
    des_v, des_rot = motion.des_v, motion.des_rot
    stype, sid = sensors.stype, sensors.sid
    ckey, cfit, ccount = contacts
    n_robots = prm.n_robots
    disc = prm.radio_disc
    r2 = prm.radio_r * prm.radio_r
    shift = _table_shift(ckey.shape[0])
    for i in range(n_robots):
        if boundary:
            tokens[i, 0] = 0
            tokens[i, 1] = 0
            fitness[i] = 0.0
        if not active[i]:
            des_v[i] = 0.0
            des_rot[i] = 0.0
            continue
        if not boundary:
            f = np.float32(fitness[i])
            if disc:
                n = gather(opos[i, 0], opos[i, 1], r2, i, grid, prm, cand)
                for c in range(n):
                    j = cand[c]
                    if j < n_robots:
                        add_contact(j * n_robots + i, f, ckey, cfit, ccount, shift)
            else:
                for k in range(stype.shape[1]):
                    if stype[i, k] == HIT_ROBOT:
                        add_contact(np.int64(sid[i, k]) * n_robots + i, f, ckey, cfit, ccount, shift)
            dx = opos[i, 0] - start[i, 0]
            dy = opos[i, 1] - start[i, 1]
            d = math.sqrt(dx * dx + dy * dy)
            if prm.maxdist_int:
                d = math.floor(d)
            if d > max_dist[i]:
                max_dist[i] = d
        v, rot = perceptron(i, genome, sensors, tgroup, prm)
        des_v[i] = v
        des_rot[i] = rot
        if not boundary:
            earned = tokens[i, 0] * prm.value0 + tokens[i, 1] * prm.value1  # values 1, 1: t0 + t1
            if prm.value_dist != 0.0:  # off in the paper's world: the same arithmetic as before
                earned += prm.value_dist * max_dist[i]
            fitness[i] = max(earned, 0.0)
