"""The obstacle motion models' formulas (obstacles.py's docstring) computed by hand, one step at a
time: the social-force acceleration with every term (relaxation, the other obstacle, the robot, the
four walls), and the random-waypoint rules (arrival radius, the rare forced re-draw, where a fresh
waypoint lands).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.obstacles import step_obstacles

NO_BOXES, NO_POLES = np.zeros((1, 0, 4)), np.zeros((1, 0, 2))


def social_force_by_hand(pos, vel, radius, desired, robot, cfg):
    a_, b_ = cfg.social_force_strength, cfg.social_force_range
    out = []
    for i in range(len(pos)):
        acc = (desired[i] - vel[i]) / cfg.relaxation_time
        for j in range(len(pos)):
            if j != i:
                d = math.dist(pos[i], pos[j])
                acc = acc + a_ * math.exp((radius[i] + radius[j] - d) / b_) * (pos[i] - pos[j]) / d
        d = math.dist(pos[i], robot)
        acc = acc + a_ * math.exp((radius[i] + cfg.robot_radius - d) / b_) * (pos[i] - robot) / d
        x, y, size = pos[i][0], pos[i][1], cfg.arena_size
        for wall, normal in ((x, (1, 0)), (y, (0, 1)), (size - x, (-1, 0)), (size - y, (0, -1))):
            acc = acc + a_ * math.exp((radius[i] - wall) / b_) * np.array(normal, float)
        out.append(acc)
    return np.array(out)


def test_one_social_force_step_matches_the_formula():
    cfg = NavConfig(num_obstacles=2, obstacle_motion="social_force", social_force_strength=1.0,
                    social_force_range=0.5, relaxation_time=0.5, obstacle_speed=1.0)
    pos = np.array([[1.0, 1.2], [1.8, 1.0]])  # close to each other, to the robot and to the lower-left walls
    vel = np.array([[0.1, -0.2], [0.0, 0.3]])
    radius = np.array([0.3, 0.25])
    waypoint = np.array([[8.0, 9.0], [9.0, 2.0]])
    robot = np.array([1.2, 2.2])
    desired = (waypoint - pos) / np.linalg.norm(waypoint - pos, axis=1, keepdims=True)  # speed 1
    u = np.full((1, 2, 3), 0.9)  # no forced waypoint change
    new_pos, new_vel, new_wp = step_obstacles(pos[None], vel[None], np.ones((1, 2)), radius[None], waypoint[None], u,
                                              robot[None], NO_BOXES, NO_POLES, cfg)
    expected_vel = vel + cfg.dt * social_force_by_hand(pos, vel, radius, desired, robot, cfg)
    assert (np.linalg.norm(expected_vel, axis=1) < 1.3).all()  # below the speed cap
    np.testing.assert_allclose(new_vel[0], expected_vel, atol=1e-12)
    np.testing.assert_allclose(new_pos[0], pos + cfg.dt * expected_vel, atol=1e-12)
    np.testing.assert_array_equal(new_wp[0], waypoint)


def waypoint_step(pos, waypoint, u, speed=0.5, **cfg_kwargs):
    cfg = NavConfig(num_obstacles=1, obstacle_motion="random_waypoint", **cfg_kwargs)
    _, _, new_wp = step_obstacles(np.array([[pos]], float), np.zeros((1, 1, 2)), np.array([[speed]]),
                                  np.array([[0.3]]), np.array([[waypoint]], float), np.array([[u]], float),
                                  np.array([[9.0, 9.0]]), NO_BOXES, NO_POLES, cfg)
    return new_wp[0, 0], cfg


def test_a_fresh_waypoint_lands_inside_the_margin_of_the_arena():
    # margin = the largest obstacle radius + 0.1 = 0.45; fresh = margin + (size - 2 margin) * (u1, u2)
    wp, _ = waypoint_step((5.0, 5.0), (5.0, 5.0), (0.9, 0.0, 1.0))  # arrived
    np.testing.assert_allclose(wp, [0.45, 9.55], atol=1e-12)
    wp, _ = waypoint_step((5.0, 5.0), (5.0, 5.0), (0.9, 0.25, 0.5), obstacle_radius=(0.2, 0.5))
    np.testing.assert_allclose(wp, [0.6 + 8.8 * 0.25, 0.6 + 8.8 * 0.5], atol=1e-12)


def test_arrival_is_within_one_step_or_ten_centimetres():
    wp, _ = waypoint_step((5.0, 5.0), (5.09, 5.0), (0.9, 0.0, 0.0), speed=0.5)  # 0.09 < max(0.05, 0.1)
    np.testing.assert_allclose(wp, [0.45, 0.45])
    wp, _ = waypoint_step((5.0, 5.0), (5.3, 5.0), (0.9, 0.0, 0.0), speed=0.5)  # 0.3: not there yet
    np.testing.assert_array_equal(wp, [5.3, 5.0])
    # a step of exactly 0.25 m (speed 0.5, dt 0.5) toward a waypoint 0.25 m away: arrival needs less than that
    wp, _ = waypoint_step((4.0, 5.0), (4.25, 5.0), (0.9, 0.0, 0.0), speed=0.5, dt=0.5)
    np.testing.assert_array_equal(wp, [4.25, 5.0])
    wp, _ = waypoint_step((4.0, 5.0), (4.24, 5.0), (0.9, 0.0, 0.0), speed=0.5, dt=0.5)
    np.testing.assert_allclose(wp, [0.45, 0.45])


@pytest.mark.parametrize("u0, redrawn", [(0.006, True), (0.0062, True), (0.01, False), (0.5, False)])
def test_a_waypoint_is_redrawn_at_random_with_probability_dt_over_five_intervals(u0, redrawn):
    # dt / (5 * heading_change_interval) = 0.1 / 15 = 0.00667
    wp, _ = waypoint_step((2.0, 2.0), (8.0, 8.0), (u0, 0.0, 0.0))
    assert np.allclose(wp, [0.45, 0.45]) == redrawn


def test_the_forced_redraw_threshold_is_strict():
    cfg = NavConfig()
    threshold = cfg.dt / (5.0 * cfg.heading_change_interval)
    wp, _ = waypoint_step((2.0, 2.0), (8.0, 8.0), (threshold, 0.0, 0.0))
    np.testing.assert_array_equal(wp, [8.0, 8.0])


def contain_one(pos, vel, boxes=NO_BOXES, poles=NO_POLES, radius=0.3, pole_radius=0.05):
    from navzoo.envs.nav2d.obstacles import contain

    p, v = contain(np.array([[pos]], float), np.array([[vel]], float), np.array([[radius]]), 10.0,
                   np.asarray(boxes, float), np.asarray(poles, float), pole_radius)
    return p[0, 0], v[0, 0]


def test_a_disc_in_a_pole_is_pushed_out_and_mirrored_if_moving_in():
    pole = [[[5.2, 5.0]]]  # 0.2 m from the disc's centre; contact needs 0.3 + 0.05
    p, v = contain_one((5.0, 5.0), (1.0, 0.5), poles=pole)
    np.testing.assert_allclose(p, [4.85, 5.0], atol=1e-12)  # out along the normal by the depth, 0.15
    np.testing.assert_allclose(v, [-1.0, 0.5], atol=1e-12)  # the inward normal component reversed
    p, v = contain_one((5.0, 5.0), (-1.0, 0.5), poles=pole)  # already moving away: only pushed out
    np.testing.assert_allclose(p, [4.85, 5.0], atol=1e-12)
    np.testing.assert_allclose(v, [-1.0, 0.5], atol=1e-12)
    p, v = contain_one((4.5, 5.0), (1.0, 0.5), poles=pole)  # 0.7 m away: untouched
    np.testing.assert_array_equal(p, [4.5, 5.0])
    np.testing.assert_array_equal(v, [1.0, 0.5])


def test_a_disc_in_a_box_is_pushed_out_and_mirrored_if_moving_in():
    box = [[[6.0, 4.0, 7.0, 6.0]]]
    p, v = contain_one((5.8, 5.0), (0.5, 0.2), boxes=box)  # 0.2 m left of the box, radius 0.3
    np.testing.assert_allclose(p, [5.7, 5.0], atol=1e-12)
    np.testing.assert_allclose(v, [-0.5, 0.2], atol=1e-12)
    p, v = contain_one((5.8, 5.0), (-0.5, 0.2), boxes=box)
    np.testing.assert_allclose(v, [-0.5, 0.2], atol=1e-12)
    p, v = contain_one((5.0, 5.0), (0.5, 0.2), boxes=box)  # 1 m away: untouched
    np.testing.assert_array_equal(p, [5.0, 5.0])
    np.testing.assert_array_equal(v, [0.5, 0.2])


@pytest.mark.parametrize("x, vx, new_x, new_vx", [
    (0.1, -0.4, 0.5, 0.4),  # 0.2 m past the left limit (radius 0.3): mirrored back in, moving right
    (9.9, 0.4, 9.5, -0.4),  # past the right limit 9.7
    (0.3, -0.4, 0.3, -0.4),  # exactly at the limit: not past it, left alone
    (9.7, 0.4, 9.7, 0.4),
    (5.0, -0.4, 5.0, -0.4),
])
def test_walls_reflect_a_disc_that_crossed_them(x, vx, new_x, new_vx):
    p, v = contain_one((x, 5.0), (vx, 0.1))
    np.testing.assert_allclose(p, [new_x, 5.0], atol=1e-12)
    np.testing.assert_allclose(v, [new_vx, 0.1], atol=1e-12)
    p, v = contain_one((5.0, x), (0.1, vx))  # the same in y
    np.testing.assert_allclose(p, [5.0, new_x], atol=1e-12)
    np.testing.assert_allclose(v, [0.1, new_vx], atol=1e-12)


def linear_step(u, vel=(0.3, 0.0), speed=0.3):
    cfg = NavConfig(num_obstacles=1, obstacle_motion="linear")  # redraw when u0 < dt / interval = 1 / 30
    _, new_vel, _ = step_obstacles(np.array([[[5.0, 5.0]]]), np.array([[vel]], float), np.array([[speed]]),
                                   np.array([[0.3]]), np.zeros((1, 1, 2)), np.array([[u]], float),
                                   np.array([[1.0, 1.0]]), NO_BOXES, NO_POLES, cfg)
    return new_vel[0, 0], cfg


def test_linear_obstacles_redraw_their_heading_from_the_second_uniform():
    v, _ = linear_step((0.01, 0.25, 0.7))  # redrawn: heading 2 pi * 0.25, upward
    np.testing.assert_allclose(v, [0.0, 0.3], atol=1e-12)
    v, _ = linear_step((0.02, 0.375, 0.1))
    np.testing.assert_allclose(v, 0.3 * np.array([np.cos(0.75 * np.pi), np.sin(0.75 * np.pi)]), atol=1e-12)
    v, cfg = linear_step((0.5, 0.25, 0.7))  # not redrawn: keeps going
    np.testing.assert_array_equal(v, [0.3, 0.0])
    v, _ = linear_step((cfg.dt / cfg.heading_change_interval, 0.25, 0.7))  # the threshold itself: not redrawn
    np.testing.assert_array_equal(v, [0.3, 0.0])


def test_a_pushed_social_force_obstacle_is_capped_at_1_3_times_its_speed():
    cfg = NavConfig(num_obstacles=1, obstacle_motion="social_force", obstacle_speed=0.3)
    pos = np.array([[[5.0, 5.0]]])
    robot = np.array([[5.6, 5.0]])  # 0.1 m apart: a push of ~0.55 m/s in one step, above the 0.39 cap
    _, v, _ = step_obstacles(pos, np.zeros((1, 1, 2)), np.array([[0.3]]), np.array([[0.3]]),
                             np.array([[[9.0, 5.0]]]), np.full((1, 1, 3), 0.9), robot, NO_BOXES, NO_POLES, cfg)
    assert np.linalg.norm(v[0, 0]) == pytest.approx(1.3 * 0.3, abs=1e-12)
    assert v[0, 0, 0] < 0  # pushed away from the robot, against its waypoint
