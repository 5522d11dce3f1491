"""Proximity and ground sensors on scenes whose readings can be computed by hand (authors-code §4, §5.1)."""

from __future__ import annotations

import math

import numpy as np

from edqd.sim import HIT_NONE, HIT_ROBOT, HIT_TOKEN0, HIT_TOKEN1, HIT_WALL

C = 500.0  # arena centre
R = 479.5  # arena radius


def test_robot_facing_the_wall_reads_the_distance_from_its_front_sensor(scene):
    # heading 0 points along +x; sensor 4 sits 2 px ahead of the centre and looks straight on.
    x = C + R - 10.0  # wall 10 px ahead of the centre, 8 px ahead of the sensor origin
    sw = scene([(x, C, 0.0)])
    st = sw.state
    assert st.stype[0, 4] == HIT_WALL
    assert st.sdist[0, 4] == 8
    assert st.sid[0, 4] == -1
    x_in = sw.inputs(0)
    assert x_in[20] == 8 / 16  # distance input of sensor 4
    np.testing.assert_array_equal(x_in[21:25], [0, 0, 0, 1])  # group 0, group 1, robot, wall flags
    # the rear sensor (10, 180 degrees) sees nothing: distance 16, every flag 0
    assert st.stype[0, 10] == HIT_NONE
    assert st.sdist[0, 10] == 16
    np.testing.assert_array_equal(x_in[50:55], [1, 0, 0, 0, 0])


def test_token_straight_ahead(scene):
    # token body radius 4 centred 12 px ahead: the front sensor (origin 2 px ahead) hits at 6 px.
    sw = scene([(C, C, 0.0)], [(C + 12.0, C, 1)])
    st = sw.state
    assert st.stype[0, 4] == HIT_TOKEN1
    assert st.sdist[0, 4] == 6
    assert st.sid[0, 4] == 0  # the only token has id 0
    np.testing.assert_array_equal(sw.inputs(0)[20:25], [6 / 16, 0, 1, 0, 0])


def test_token_at_45_degrees_to_the_right(scene):
    # sensor 7: origin (forward 1, right 2), angle +45 degrees (to the right, y down).
    ox, oy = C + 1.0, C + 2.0
    d = 10.0
    tx, ty = ox + d * math.cos(math.radians(45)), oy + d * math.sin(math.radians(45))
    sw = scene([(C, C, 0.0)], [(tx, ty, 0)])
    st = sw.state
    assert st.stype[0, 7] == HIT_TOKEN0
    assert st.sdist[0, 7] == 6  # 10 px to the centre minus the body radius 4
    assert st.stype[0, 4] == HIT_NONE  # straight ahead is free
    # heading 90 (facing +y): sensor 1 (origin forward 1, right -2; angle -45) looks along +45 degrees
    sw2 = scene([(C, C, 90.0)], [(C + 2.0 + d * math.cos(math.radians(45)),
                                  C + 1.0 + d * math.sin(math.radians(45)), 0)])
    assert sw2.state.stype[0, 1] == HIT_TOKEN0
    assert sw2.state.sdist[0, 1] == 6


def test_only_the_first_hit_counts_a_robot_behind_a_token_is_not_seen(scene):
    robots = [(C, C, 0.0), (C + 18.0, C, 180.0)]
    sw = scene(robots, [(C + 10.0, C, 0)])
    st = sw.state
    assert st.stype[0, 4] == HIT_TOKEN0
    assert st.sdist[0, 4] == 4
    assert HIT_ROBOT not in st.stype[0]
    # without the token the same ray reports the robot: centre 18 ahead, origin 2 ahead, radius 2.5
    sw2 = scene(robots)
    assert sw2.state.stype[0, 4] == HIT_ROBOT
    assert sw2.state.sid[0, 4] == 1
    assert sw2.state.sdist[0, 4] == 13  # int(18 - 2 - 2.5)


def test_a_ray_reaches_exactly_its_range(scene):
    # robot ahead at 2 + 16 + 2.5 (edge at the ray's end): hit; one px further: nothing.
    near = scene([(C, C, 0.0), (C + 20.5, C, 0.0)])
    assert near.state.stype[0, 4] == HIT_ROBOT
    assert near.state.sdist[0, 4] == 16
    far = scene([(C, C, 0.0), (C + 21.5, C, 0.0)])
    assert far.state.stype[0, 4] == HIT_NONE


def test_ground_sensor_encodes_the_token_id_in_the_colour(scene):
    # robot centre 7 px from the token centre: inside the footprint (8), outside the body (4 + 2.5)
    tokens = [(C - 100, C, 0), (C + 7.0, C, 1)]  # ids: group 0 first, so the group-1 token is id 1
    sw = scene([(C, C, 90.0)], tokens)
    assert sw.state.ground[0] == 1
    np.testing.assert_allclose(sw.inputs(0)[60:63], [0.0, 0.0, 2 / 255])  # (id + 1) in the blue byte
    shown = scene([(C, C, 90.0)], tokens, floor_input="display_colour")
    np.testing.assert_array_equal(shown.inputs(0)[60:63], [1.0, 0.0, 0.0])  # group 1 is displayed red
    off = scene([(C, C, 90.0)], [(C + 8.5, C, 1)])
    assert off.state.ground[0] == -1
    np.testing.assert_array_equal(off.inputs(0)[60:63], [1, 1, 1])


def test_perceptron_outputs_are_scaled_tanh_of_the_weighted_inputs(scene):
    rng = np.random.default_rng(3)
    sw = scene([(C, C, 30.0), (C + 12, C + 3, 0.0)], [(C - 10, C + 4, 0), (C + 200, C, 1)])
    sw.state.genome[:] = rng.uniform(-1, 1, sw.state.genome.shape)
    expected = [np.tanh(sw.inputs(i) @ sw.state.genome[i].reshape(-1, 2)) * (2.0, 30.0) for i in range(2)]
    sw.controller_phase()
    for i in range(2):
        np.testing.assert_allclose([sw.state.des_v[i], sw.state.des_rot[i]], expected[i], rtol=0, atol=1e-12)


def test_inputs_are_63_in_the_authors_order(scene):
    sw = scene([(C, C, 0.0)])
    assert sw.config.n_inputs == 63
    assert sw.config.n_weights == 126
    assert sw.inputs(0).shape == (63,)


def test_perceptron_sums_are_bit_for_bit_the_full_63_input_dot_product(scene):
    # The kernel adds only the flag that is set on a hit; adding the three (or four) zero flags too, as the
    # authors' dot product does, must give the same bits. Random readings of every hit type, weights with
    # signed zeros and partial sums that cancel to exactly 0 (where a -0 term would show).
    from edqd.sim import _controller, _sensing

    sw = scene([(C, C, 0.0)], [(C + 100, C, 0), (C + 150, C, 1)])
    prm, tgroup = sw.prm, sw.tokens().tgroup
    ns = sw.config.n_sensors
    rng = np.random.default_rng(11)
    n = 400
    sdist = rng.integers(0, 17, (n, ns)).astype(np.int32)
    stype = rng.integers(0, 5, (n, ns)).astype(np.int8)
    stype[rng.random((n, ns)) < 0.5] = HIT_NONE
    ground = rng.integers(-1, 2, n).astype(np.int32)
    sensors = _sensing.Sensors(sdist, stype, np.full((n, ns), -1, np.int32), ground)
    genome = rng.choice([-1.0, -0.5, -0.25, -0.0, 0.0, 0.25, 0.5, 1.0], (n, sw.config.n_weights))
    genome[::3] = rng.uniform(-1, 1, genome[::3].shape)
    inv_range = 1.0 / prm.sensor_range
    cancelled = 0
    for i in range(n):
        sums = []
        for j in range(2):
            s = 0.0
            for k in range(ns):
                flags = [1.0 if stype[i, k] == t else 0.0 for t in (HIT_TOKEN0, HIT_TOKEN1, HIT_ROBOT, HIT_WALL)]
                for m, x in enumerate([sdist[i, k] * inv_range, *flags]):
                    s += x * genome[i, 10 * k + 2 * m + j]
                    cancelled += s == 0.0 and m > 0
            g = ground[i]
            cr, cg, cb = (1.0, 1.0, 1.0) if g < 0 else (0.0, 0.0, ((g + 1) & 255) / 255.0)
            w = 10 * ns + j
            s += cr * genome[i, w] + cg * genome[i, w + 2] + cb * genome[i, w + 4]
            sums.append(s)
        v, rot = _controller.perceptron(i, genome, sensors, tgroup, prm)
        assert np.float64(v).tobytes() == np.float64(prm.vmax * _controller._tanh(sums[0])).tobytes()
        assert np.float64(rot).tobytes() == np.float64(prm.rot_max * _controller._tanh(sums[1])).tobytes()
    assert cancelled > 100  # the case that matters occurred


def test_every_ray_of_a_swarm_with_fewer_rays_reads_as_the_same_ray_among_twelve(scene):
    # ``cast_rays`` loops over a rays' table padded to a multiple of RAY_PAD (``ray_table``); only the real
    # rays may be reported, each as it reads with the other rays present. 5 and 9 rays leave 3 and 7 padded
    # columns; the scene puts a token, a robot and the wall in reach of different rays.
    from edqd.sim import SimConfig
    from edqd.sim._sensing import RAY_PAD, ray_table

    robots = [(C + R - 12.0, C, 30.0), (C + R - 24.0, C + 9.0, 0.0)]
    tokens = [(C + R - 16.0, C - 8.0, 1)]
    full = scene(robots, tokens)
    base = SimConfig()
    for keep in ([0, 3, 4, 7, 11], [1, 2, 3, 4, 5, 6, 8, 9, 10]):
        sub = {"sensor_angles": tuple(base.sensor_angles[k] for k in keep),
               "sensor_origins": tuple(base.sensor_origins[k] for k in keep)}
        sw = scene(robots, tokens, **sub)
        table = ray_table(sw.config)
        assert table.shape == (4, -(-len(keep) // RAY_PAD) * RAY_PAD)
        np.testing.assert_array_equal(table[:, :len(keep)], sw.config.sensor_table().T)
        for name in ("sdist", "stype", "sid"):
            np.testing.assert_array_equal(getattr(sw.state, name), getattr(full.state, name)[:, keep], err_msg=name)
    assert {HIT_TOKEN1, HIT_ROBOT, HIT_WALL} <= set(full.state.stype.ravel())
