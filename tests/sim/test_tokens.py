"""Token collection and respawn (authors-code §3.5, §7)."""

from __future__ import annotations

import numpy as np

from .._swarms import random_swarm

C = 500.0
R = 479.5


def _assert_clear(sw, t):
    st, n = sw.state, sw.config.n_robots
    q = st.opos[n + t]
    assert np.hypot(*(q - C)) <= R - sw.config.token_footprint_radius
    assert np.min(np.hypot(*(st.opos[:n] - q).T)) >= 8.0 + 2.5
    others = np.delete(np.arange(sw.config.n_tokens), t)
    others = others[st.tvis[others]]
    if len(others):
        assert np.min(np.hypot(*(st.opos[n + others] - q).T)) >= 16.0


def test_collecting_counts_the_colour_and_the_token_reappears_clear_of_everything(scene):
    sw = scene([(C, C, 90.0), (C + 100, C, 0.0)], [(C + 7.0, C, 1), (C - 50, C, 0), (C, C - 60, 0)])
    st = sw.state
    tok = 2  # group-1 token: ids 0 and 1 are the group-0 tokens
    assert st.ground[0] == tok
    old = st.opos[2 + tok].copy()
    sw.step(1)  # agent step collects from the ground value read at placement
    np.testing.assert_array_equal(st.tokens[0], [0, 1])
    assert st.fitness[0] == 1  # the controller step updates the fitness after collection
    assert not st.tvis[tok]
    assert st.tpending[tok]
    assert st.ground[0] == -1  # the token is gone from the floor already
    sw.step(1)  # the next token step relocates it
    assert st.tvis[tok]
    assert not st.tpending[tok]
    assert not np.array_equal(st.opos[2 + tok], old)
    _assert_clear(sw, tok)
    np.testing.assert_array_equal(st.tokens[0], [0, 1])  # counted once
    assert st.tokens[1].sum() == 0


def test_two_robots_on_one_footprint_both_count_it(scene):
    robots = [(C - 7.0, C, 90.0), (C + 7.0, C, 90.0)]
    sw = scene(robots, [(C, C, 0)])
    sw.step(1)
    np.testing.assert_array_equal(sw.state.tokens[:, 0], [1, 1])  # Q29
    single = scene(robots, [(C, C, 0)], shared_token_credit=False)
    single.step(1)
    assert single.state.tokens[:, 0].sum() == 1


def test_respawns_follow_the_configured_distribution(scene):
    from edqd.sim import SimConfig

    for dist, lo, hi in (("gaussian_polar", 150, 300), ("uniform_disc", 280, 400)):
        sw = random_swarm(SimConfig(n_robots=10, token_distribution=dist), 5)
        r = np.hypot(*(sw.token_pos - C).T)
        # the authors' centre-heavy draw has a median radius near 222 px; uniform near R / sqrt(2)
        assert lo < np.median(r) < hi, dist


def test_a_removed_colour_never_appears_again_and_the_other_keeps_its_count():
    from edqd.sim import SimConfig

    sw = random_swarm(SimConfig(n_robots=40), 3)
    assert sw.remove_token_group(1) == 150
    st = sw.state
    for _ in range(10):
        sw.step(50)
        assert not (st.tvis & (st.tgroup == 1)).any()
        assert not (st.tpending & (st.tgroup == 1)).any()
        assert (st.tvis | st.tpending).sum() == 150  # the 150 of group 0, some relocating
    assert st.tokens[:, 1].sum() == 0  # nobody collected a vanished token
    assert st.tokens[:, 0].sum() > 0


def test_a_removed_colour_can_move_to_the_other():
    from edqd.sim import HIT_TOKEN1, SimConfig

    sw = random_swarm(SimConfig(n_robots=40), 3)
    sw.remove_token_group(1, move_to_other=True)
    sw.step(1)
    st = sw.state
    assert (st.tgroup == 0).all()
    assert st.tvis.sum() + st.tpending.sum() == 300
    sw.step(300)
    assert HIT_TOKEN1 not in st.stype
    assert st.tokens[:, 1].sum() == 0
