"""The Swarm as a whole (sim/_swarm.py): invariants of long random runs, determinism, placement and its inputs
(SimConfig's own errors: test_config.py; each behaviour of the world: test_motion, test_sensors, ...)."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.sim import SimConfig, Swarm

from .._swarms import random_swarm

C = 500.0


def _check(sw: Swarm) -> None:
    c, st = sw.config, sw.state
    n = c.n_robots
    assert np.isfinite(st.opos).all()
    assert np.isfinite(st.heading).all()
    assert st.tvis.sum() + st.tpending.sum() == c.n_tokens  # always 300 tokens, some relocating
    rp = st.opos[:n]
    assert np.hypot(*(rp - C).T).max() <= c.arena_radius - c.robot_radius + 1e-9
    d_rr = np.hypot(*(rp[:, None] - rp[None]).transpose(2, 0, 1))
    np.fill_diagonal(d_rr, np.inf)
    assert d_rr.min() >= 2 * c.robot_radius - 1e-9
    tp = st.opos[n:][st.tvis]
    d_rt = np.hypot(*(rp[:, None] - tp[None]).transpose(2, 0, 1))
    assert d_rt.min() >= c.robot_radius + c.token_body_radius - 1e-9
    d_tt = np.hypot(*(tp[:, None] - tp[None]).transpose(2, 0, 1))
    np.fill_diagonal(d_tt, np.inf)
    assert d_tt.min() >= 2 * c.token_footprint_radius - 1e-9  # footprints never overlap
    assert (np.abs(st.heading) <= 180).all()
    assert ((st.sdist >= 0) & (st.sdist <= c.sensor_range)).all()


def test_long_random_run_keeps_every_invariant():
    sw = random_swarm(SimConfig(), 11)
    _check(sw)
    total = 0
    for _ in range(12):
        sw.step(100)
        _check(sw)
        total = sw.state.tokens.sum()
    assert total > 0  # random controllers do collect
    assert sw.contact_matrix()[0].any()


def test_same_seed_same_trajectories_different_seed_differs():
    cfg = SimConfig(n_robots=50)
    a, b, c = random_swarm(cfg, 4), random_swarm(cfg, 4), random_swarm(cfg, 5)
    for sw in (a, b, c):  # two lifetimes without evolution: the boundary iteration's halves with nothing between
        sw.step(200)
        sw.boundary_collect()
        sw.boundary_move()
        sw.step(199)
    np.testing.assert_array_equal(a.state.opos, b.state.opos)
    np.testing.assert_array_equal(a.state.heading, b.state.heading)
    np.testing.assert_array_equal(a.state.tokens, b.state.tokens)
    np.testing.assert_array_equal(a.contact_matrix()[0], b.contact_matrix()[0])
    assert not np.array_equal(a.state.opos, c.state.opos)


def test_initial_placement_follows_the_authors_rules():
    sw = random_swarm(SimConfig(), 2)
    rp = sw.robot_pos
    np.testing.assert_array_equal(rp, np.trunc(rp))  # integer starts
    assert rp.min() >= 205
    assert rp.max() <= 794
    dx = np.abs(rp[:, None, 0] - rp[None, :, 0])
    dy = np.abs(rp[:, None, 1] - rp[None, :, 1])
    close = (dx <= 6) & (dy <= 6)
    np.fill_diagonal(close, False)
    assert not close.any()
    assert (sw.state.speed == 0).all()
    assert (np.abs(sw.state.heading) <= 180).all()
    np.testing.assert_array_equal(sw.state.start, rp)


def test_genomes_of_the_wrong_shape_are_refused():
    with pytest.raises(ValueError, match=r"genomes must have shape \(n_robots, n_weights\) = \(3, 126\)"):
        Swarm(SimConfig(n_robots=3), 0, genomes=np.zeros((3, 125)))
