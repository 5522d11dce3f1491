"""The radio-contact table (authors-code §8): a hash table of (receiver, sender) that grows with the contacts,
not with n^2."""

from __future__ import annotations

import numpy as np
import pytest

from edqd.evo import contacts_from_pairs
from edqd.sim import HIT_ROBOT, SimConfig, Swarm, _radio

from .._swarms import random_swarm


def _expected_step(sw: Swarm, expected: dict[tuple[int, int], np.float32]) -> None:
    """What the next ordinary iteration's controllers send: every active robot to the robots its rays hit
    first (the rays of the previous move), with its fitness before this step's update."""
    st = sw.state
    for i in range(sw.config.n_robots):
        if st.active[i]:
            for k in range(sw.config.n_sensors):
                if st.stype[i, k] == HIT_ROBOT:
                    expected[int(st.sid[i, k]), i] = np.float32(st.fitness[i])  # [receiver, sender]


def _as_dict(contacts) -> dict[tuple[int, int], np.float32]:
    ptr, sender, fit = contacts
    out = {}
    for r in range(len(ptr) - 1):
        for k in range(ptr[r], ptr[r + 1]):
            out[r, int(sender[k])] = fit[k]
    return out


@pytest.mark.parametrize("capacity", [1, 2, None])  # None: as allocated; 1 and 2 force the table to grow
def test_contacts_are_the_first_hit_robots_of_every_step_with_the_last_fitness(capacity):
    sw = random_swarm(SimConfig(), 3)  # the paper's swarm
    st = sw.state
    st.active[::7] = False  # inactive robots send nothing
    st.tokens[:] = np.random.default_rng(0).integers(0, 9, st.tokens.shape)  # fitness differs between robots
    if capacity is not None:
        st.ckey, st.cfit = np.full(capacity, -1, np.int64), np.zeros(capacity, np.float32)
    allocated = len(st.ckey)
    expected: dict[tuple[int, int], np.float32] = {}
    for _ in range(300):
        _expected_step(sw, expected)
        sw.step(1)
    got = _as_dict(sw.contacts())
    assert len(expected) > 200  # a real test: many robots reached many others
    assert len(set(expected.values())) > 5
    assert got == expected
    ptr, sender, _ = sw.contacts()
    for r in range(sw.config.n_robots):
        assert np.all(np.diff(sender[ptr[r]:ptr[r + 1]]) > 0)  # ascending sender ids, each once
    assert int(st.ccount[0]) == len(expected)
    # a power of two, at most 1/CONTACT_ROOM full; grown (if at all) with the contacts only: room for the
    # records plus one step's headroom (at most a record per ray), rounded up to a power of two
    cap = len(st.ckey)
    assert cap & (cap - 1) == 0
    room = _radio.CONTACT_ROOM
    assert room * len(expected) <= cap
    assert cap == allocated or cap < 2 * room * (len(expected) + sw.config.n_robots * sw.config.n_sensors)
    assert np.count_nonzero(st.ckey >= 0) == len(expected)


def test_contact_need_is_the_records_plus_every_active_robots_robot_hits():
    """The bound the kernels grow the table by: today's records plus one per ray of an active robot that hit a robot
    (inactive robots send nothing, so their rays must not count)."""
    sw = random_swarm(SimConfig(), 4)
    st = sw.state
    sw.step(30)
    st.active[::3] = False
    hits = st.stype == HIT_ROBOT
    assert hits[st.active].sum() > 20  # both kinds of robot see robots
    assert hits[~st.active].sum() > 5
    st.ccount[0] = 17
    need = _radio.contact_need(st.opos, st.active, st.stype, st.ccount, sw.grid(), sw.prm, sw.cand)
    assert need == 17 + int(hits[st.active].sum())


def test_the_run_driver_clears_the_contacts_after_selection():
    from edqd.config import RunConfig
    from edqd.evo import EvoConfig
    from edqd.run import Run

    r = Run(RunConfig(sim=SimConfig(), evo=EvoConfig(), lifetime=100, generations=3), "EDQD-M3", 0)
    r.step_generation()
    assert len(r.swarm.contacts()[1]) > 0  # the generation's contacts, there for selection
    r.collect_and_insert()
    assert len(r.swarm.contacts()[1]) > 0
    r.select_and_vary()  # selection read them: the new generation starts with none
    assert len(r.swarm.contacts()[1]) == 0
    assert r.swarm.contact_matrix()[0].sum() == 0


@pytest.mark.parametrize("tiny", [False, True])  # True: the restoring swarm's table must grow to take them
def test_contact_state_round_trips_into_a_fresh_swarm_and_continues_the_same(tiny):
    a = random_swarm(SimConfig(n_robots=60, token_counts=(40, 40)), 5)
    a.step(150)
    saved = {k: v.copy() for k, v in a.contact_state().items()}
    assert len(saved["sender"]) > 20
    b = random_swarm(SimConfig(n_robots=60, token_counts=(40, 40)), 5)
    if tiny:
        b.state.ckey, b.state.cfit = np.full(2, -1, np.int64), np.zeros(2, np.float32)
    for name in ("opos", "heading", "speed", "des_v", "des_rot", "tokens", "fitness", "sdist", "stype", "sid",
                 "ground", "tvis", "tpending", "gstart", "sobj", "sx", "sy", "oslot", "ocell", "order",
                 "max_dist"):
        getattr(b.state, name)[...] = getattr(a.state, name)
    b.rng_order.bit_generator.state = a.rng_order.bit_generator.state
    b.rng_tokens.bit_generator.state = a.rng_tokens.bit_generator.state
    b.load_contact_state(saved)
    assert _as_dict(b.contacts()) == _as_dict(a.contacts())
    a.step(100)
    b.step(100)
    assert _as_dict(b.contacts()) == _as_dict(a.contacts())
    for k, v in a.contact_state().items():  # the canonical form does not depend on the table's order
        np.testing.assert_array_equal(b.contact_state()[k], v)


def test_disc_mode_reaches_every_robot_within_the_radius():
    cfg = SimConfig(radio_mode="disc")
    sw = random_swarm(cfg, 2)
    st = sw.state
    st.tokens[:] = np.random.default_rng(1).integers(0, 9, st.tokens.shape)
    st.ckey, st.cfit = np.full(1, -1, np.int64), np.zeros(1, np.float32)
    expected = {}
    for _ in range(100):
        n = cfg.n_robots
        pos = st.opos[:n]
        d2 = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1)
        for i in range(n):
            if st.active[i]:
                for j in np.flatnonzero(d2[i] <= cfg.radio_radius ** 2):
                    if j != i:
                        expected[int(j), i] = np.float32(st.fitness[i])
        sw.step(1)
    assert len(expected) > 200
    assert _as_dict(sw.contacts()) == expected


def test_contacts_from_pairs_has_the_swarms_layout():
    ptr, sender, fit = contacts_from_pairs(4, [(2, 0), (1, 0), (3, 2), (1, 0)], {(0, 2): 5.0})
    np.testing.assert_array_equal(ptr, [0, 2, 2, 3, 3])
    np.testing.assert_array_equal(sender, [1, 2, 3])
    np.testing.assert_array_equal(fit, np.array([0.0, 5.0, 0.0], np.float32))


@pytest.mark.parametrize("n_records", [0, 1, 40, 600])
def test_contact_lists_are_the_table_sorted_by_receiver_then_sender(n_records):
    """Every record once, receivers' lists in ascending sender id with the record's fitness, whatever the slots'
    order (a few receivers hear many senders here, so that the lists are built with long insertions)."""
    rng = np.random.default_rng(n_records)
    n = 50
    receiver = np.concatenate([rng.integers(0, 3, n_records // 2), rng.integers(0, n, n_records - n_records // 2)])
    keys = np.unique(receiver * n + rng.integers(0, n, n_records))
    ckey = np.full(4 * 1024, -1, np.int64)
    cfit = np.zeros(ckey.shape[0], np.float32)
    slots = rng.choice(ckey.shape[0], keys.shape[0], replace=False)
    ckey[slots] = rng.permutation(keys)
    cfit[slots] = rng.random(keys.shape[0]).astype(np.float32)
    ptr, sender, fit = _radio.contact_lists(ckey, cfit, n)
    order = np.argsort(ckey[slots])
    want_keys = ckey[slots][order]
    assert ptr.shape == (n + 1,)
    assert ptr[0] == 0
    assert np.all(np.diff(ptr) >= 0)
    np.testing.assert_array_equal(np.repeat(np.arange(n), np.diff(ptr)) * n + sender, want_keys)
    np.testing.assert_array_equal(fit, cfit[slots][order])
    assert sender.dtype == np.int64
    assert fit.dtype == np.float32
