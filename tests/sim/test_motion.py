"""Dynamics and collisions (authors-code §6) and radio contacts (authors-code §8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

C = 500.0


def _drive(sw, i, v, rot):
    sw.state.des_v[i] = v
    sw.state.des_rot[i] = rot
    sw.state.order[:] = np.arange(sw.config.n_robots)
    sw.move_phase()


def test_free_move_uses_the_new_heading(scene):
    sw = scene([(C, C, 0.0)])
    _drive(sw, 0, 1.5, 20.0)
    st = sw.state
    assert st.heading[0] == pytest.approx(20.0)
    np.testing.assert_allclose(st.opos[0], [C + 1.5 * math.cos(math.radians(20)), C + 1.5 * math.sin(math.radians(20))])
    assert st.speed[0] == 1.5


def test_speed_change_and_rotation_are_limited(scene):
    sw = scene([(C, C, 170.0)], max_speed_delta=0.5)
    _drive(sw, 0, 2.0, 45.0)
    assert sw.state.speed[0] == 0.5  # at most 0.5 faster than 0
    assert sw.state.heading[0] == pytest.approx(-160.0)  # +30 at most, wrapped into (-180, 180]


def test_collision_below_full_speed_stops_keeps_the_rotation_and_skips_the_sensors(scene):
    sw = scene([(C, C, 0.0), (C + 6.0, C, 0.0)])
    before = sw.state.stype[0].copy()
    _drive(sw, 0, 1.5, 10.0)  # 1.5 px ahead the bodies (radius 2.5) would be 4.5 apart: collision
    st = sw.state
    np.testing.assert_array_equal(st.opos[0], [C, C])
    assert st.speed[0] == 0.0
    assert st.heading[0] == pytest.approx(10.0)  # the rotation is kept once
    np.testing.assert_array_equal(st.stype[0], before)  # Q18: rays not cast in this branch


def test_collision_at_full_speed_rotates_twice_and_refreshes(scene):
    sw = scene([(C, C, 0.0), (C + 6.0, C, 0.0)])
    _drive(sw, 0, 2.0, 10.0)
    st = sw.state
    np.testing.assert_array_equal(st.opos[0], [C, C])
    assert st.speed[0] == 0.0
    assert st.heading[0] == pytest.approx(20.0)  # Q17: the authors' second pass rotates again
    assert st.stype[0, 4] != 0 or st.stype[0, 3] != 0  # rays cast from the new heading


def test_collision_switches_give_the_clean_reading(scene):
    sw = scene([(C, C, 0.0), (C + 6.0, C, 0.0)], collision_double_rotation=False,
               collision_skip_sensor_refresh=False)
    _drive(sw, 0, 2.0, 10.0)
    assert sw.state.heading[0] == pytest.approx(10.0)
    # a refresh happened: the ray at the new heading is what a fresh cast reports
    fresh = scene([(C, C, 10.0), (C + 6.0, C, 0.0)])
    np.testing.assert_array_equal(sw.state.sdist[0], fresh.state.sdist[0])


def test_walls_and_token_bodies_stop_a_robot(scene):
    wall = scene([(C + 479.5 - 3.0, C, 0.0)])
    _drive(wall, 0, 1.0, 0.0)
    np.testing.assert_array_equal(wall.state.opos[0], [C + 476.5, C])
    token = scene([(C, C, 0.0)], [(C + 7.0, C, 0)])
    _drive(token, 0, 1.0, 0.0)  # the bodies (2.5 + 4) would be 6 apart
    np.testing.assert_array_equal(token.state.opos[0], [C, C])


def test_inactive_robots_stand_still_and_do_not_broadcast(scene):
    sw = scene([(C, C, 0.0), (C + 10.0, C, 180.0)])
    sw.state.genome[:] = 1.0  # would drive at full speed
    sw.state.active[0] = False
    sw.step(3)
    np.testing.assert_array_equal(sw.state.opos[0], [C, C])
    reached, _ = sw.contact_matrix()
    assert not reached[0].any()
    assert reached[1, 0]  # robot 1 faces robot 0 and reaches it (inactive robots listen)


def test_contacts_only_for_first_hit_robots(scene):
    # 0 looks at 1 (8 px ahead); 2 stands 6 px behind 1 on the same line, hidden from every ray of 0.
    sw = scene([(C, C, 0.0), (C + 8.0, C, 90.0), (C + 14.0, C, 90.0)])
    sw.step(1)
    c, _ = sw.contact_matrix()
    assert c[0, 1]
    assert not c[0, 2]


def test_disc_radio_reaches_robots_behind_obstacles(scene):
    sw = scene([(C, C, 0.0), (C + 8.0, C, 90.0), (C + 14.0, C, 90.0)], radio_mode="disc")
    sw.step(1)
    reached, _ = sw.contact_matrix()
    assert reached[0, 1]
    assert reached[0, 2]


def test_contact_records_the_senders_fitness_at_the_last_contact(scene):
    sw = scene([(C, C, 0.0), (C + 8.0, C, 90.0)])
    sw.state.fitness[0] = 3.0
    sw.state.tokens[0] = (2, 1)
    sw.step(1)
    assert sw.contact_matrix()[1][1, 0] == 3.0  # [receiver, sender]: fitness before this step's update
    assert sw.state.fitness[0] == 3.0
