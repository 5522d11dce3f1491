"""The battery's token rules (edqd.battery, issue 12): poison, the ring of relocate, scarcity, on hand-made scenes.

Off by default: the paper's runs keep their bytes (tests/test_pinned_runs.py)."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.sim import SimConfig

from .._swarms import random_swarm

C = 500.0
R = 479.5


def test_a_poisoned_token_lowers_the_fitness_by_exactly_its_cost(scene):
    # robot 0 stands on a red token and then a green one: +1 for green, -1 for red (floored at 0 overall)
    robots = [(C, C, 0.0), (C + 100, C, 0.0)]
    tokens = [(C + 100, C, 0), (C - 50, C, 0), (C, C, 1)]
    plain = scene(robots, tokens)
    poisoned = scene(robots, tokens, token_values=(1.0, -1.0))
    for sw in (plain, poisoned):
        sw.step(1)
    np.testing.assert_array_equal(plain.state.tokens, poisoned.state.tokens)  # the same collections
    np.testing.assert_array_equal(plain.state.tokens, [[0, 1], [1, 0]])
    assert plain.state.fitness.tolist() == [1.0, 1.0]
    # robot 0's red token costs 1: 0 - 1 floored at 0; robot 1's green token earns its 1 as before
    assert poisoned.state.fitness.tolist() == [0.0, 1.0]


def test_the_cost_is_exactly_the_value_times_the_tokens_above_the_floor(scene):
    sw = scene([(C, C, 0.0)], [(C, C, 0), (C - 60, C, 1)], token_values=(3.0, -0.5))
    st = sw.state
    st.tokens[0] = (4, 2)  # as if collected earlier in the lifetime
    sw.step(1)  # collects the green token under it: 5 green, 2 red
    assert st.tokens[0].tolist() == [5, 2]
    assert st.fitness[0] == 5 * 3.0 - 2 * 0.5


def test_set_token_rules_poisons_a_running_arena():
    sw = random_swarm(SimConfig(n_robots=40), 3)
    sw.step(200)
    before = sw.state.fitness.copy()
    assert np.array_equal(before, sw.state.tokens.sum(axis=1))
    sw.set_token_rules(token_values=(1.0, -1.0))
    assert sw.config.token_values == (1.0, -1.0)
    sw.step(1)
    st = sw.state
    np.testing.assert_array_equal(st.fitness, np.maximum(st.tokens[:, 0] - st.tokens[:, 1], 0))


def test_a_relocated_token_respawns_beyond_the_ring(scene):
    ring = 0.7
    sw = scene([(C, C, 90.0), (C + 100, C, 0.0)], [(C + 7.0, C, 1), (C - 50, C, 0)], token_min_radius=ring)
    st = sw.state
    sw.step(2)  # robot 0 collects token 1 (group 1); the next token step places it again
    assert st.tokens[0].tolist() == [0, 1]
    assert st.tvis[1]
    assert np.hypot(*(st.opos[2 + 1] - C)) >= ring * R
    assert np.hypot(*(st.opos[2 + 1] - C)) <= R - sw.config.token_footprint_radius


def test_respawn_tokens_moves_every_token_beyond_the_ring_at_once():
    sw = random_swarm(SimConfig(n_robots=40), 3)
    r0 = np.hypot(*(sw.token_pos - C).T)
    assert np.mean(r0 < 0.7 * R) > 0.5  # the authors' centre-heavy draw
    sw.set_token_rules(token_min_radius=0.7)
    assert sw.respawn_tokens() == 300
    assert not sw.state.tvis.any()
    assert sw.state.tpending.all()
    assert (sw.state.ground == -1).all()
    sw.step(1)
    st = sw.state
    placed = st.tvis | st.tpending
    assert placed.all()
    r = np.hypot(*(sw.token_pos[st.tvis] - C).T)
    assert (r >= 0.7 * R).all()
    sw.step(300)
    assert (np.hypot(*(sw.token_pos[sw.state.tvis] - C).T) >= 0.7 * R).all()


def test_scarcity_keeps_the_first_tokens_of_each_colour_for_good():
    sw = random_swarm(SimConfig(n_robots=40), 3)
    assert sw.retire_tokens((30, 10)) == 120 + 140
    st = sw.state
    kept = np.r_[np.arange(30), 150 + np.arange(10)]
    for _ in range(5):
        sw.step(60)
        live = np.flatnonzero(st.tvis | st.tpending)
        assert set(live) <= set(kept)
    assert len(np.flatnonzero(st.tvis | st.tpending)) == 40
    with pytest.raises(ValueError, match=r"keep: got \(1,\), allowed: two integers >= 0"):
        sw.retire_tokens((1,))
