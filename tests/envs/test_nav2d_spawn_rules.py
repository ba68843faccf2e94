"""spawn.py's placement rules over many seeded worlds: boxes of the configured sizes (not square, up
to the upper bound), a passage of max(0.6, 2 r_obstacle + 0.1, 2 r_robot + 0.1) to the walls and
between boxes, and reaching down to it; the goal clear of the boxes and far enough from the start;
and the message when a world cannot be placed.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.spawn import spawn_world


def passage(cfg):
    return max(0.6, 2.0 * cfg.obstacle_radius[1] + 0.1, 2.0 * cfg.robot_radius + 0.1)


@pytest.mark.parametrize("kwargs", [{}, {"robot_radius": 0.45}, {"obstacle_radius": (0.2, 0.5)},
                                    {"obstacle_radius": (0.1, 0.2)}])
def test_boxes_keep_the_passage_to_walls_and_to_each_other(kwargs):
    cfg = NavConfig(num_obstacles=0, num_static_boxes=3, arena_size=12.0, **kwargs)
    gap = passage(cfg)
    wall_gaps, sizes = [], []
    for seed in range(60):
        boxes = spawn_world(np.random.default_rng(seed), cfg).boxes
        sizes += list(boxes[:, 2:] - boxes[:, :2])
        wall_gaps += list(boxes[:, :2].ravel()) + list((cfg.arena_size - boxes[:, 2:]).ravel())
        for i in range(3):
            for j in range(i):
                a, b = boxes[i], boxes[j]
                apart = (a[0] > b[2] + gap) or (a[2] < b[0] - gap) or (a[1] > b[3] + gap) or (a[3] < b[1] - gap)
                assert apart, (seed, i, j)
    sizes = np.array(sizes)
    assert sizes.min() >= 0.4 and sizes.max() <= 1.2 and sizes.max() > 1.1  # U(0.4, 1.2) per side
    assert (np.abs(sizes[:, 0] - sizes[:, 1]) > 0.1).mean() > 0.5  # the two sides are drawn apart
    assert min(wall_gaps) >= gap and min(wall_gaps) < gap + 0.15  # and the passage is the rule, not more


def test_the_goal_keeps_clear_of_boxes_and_far_from_the_start():
    cfg = NavConfig(num_obstacles=0, num_static_boxes=4, box_size=(1.0, 2.0), min_goal_distance=6.0)
    for seed in range(40):
        w = spawn_world(np.random.default_rng(seed), cfg)
        closest = np.minimum(np.maximum(w.goal, w.boxes[:, :2]), w.boxes[:, 2:])
        assert np.linalg.norm(w.goal - closest, axis=1).min() >= cfg.robot_radius + 0.1, seed
        assert np.linalg.norm(w.goal - w.robot_pos) >= 6.0


def test_a_world_that_cannot_be_placed_says_what_failed():
    cfg = NavConfig(num_obstacles=1, spawn_clearance=10.0)
    message = ("could not place the obstacle 0 after 3200 tries; the arena is too crowded for this config "
               "(fewer obstacles, boxes or poles, or less clearance)")
    with pytest.raises(RuntimeError, match="^" + re.escape(message) + "$"):
        spawn_world(np.random.default_rng(0), cfg)


def test_boxes_and_goals_that_cannot_be_placed_say_which():
    boxes = NavConfig(num_obstacles=0, num_static_boxes=11, box_size=(1.2, 1.2))  # fits the estimate, not the arena
    with pytest.raises(RuntimeError, match=r"^could not place static box 10; reduce num_static_boxes or box_size$"):
        spawn_world(np.random.default_rng(0), boxes)
    far = NavConfig(num_obstacles=0, min_goal_distance=10.0)
    message = ("could not place the goal after 3200 tries; the arena is too crowded for this config "
               "(fewer obstacles, boxes or poles, or less clearance)")
    with pytest.raises(RuntimeError, match="^" + re.escape(message) + "$"):
        spawn_world(np.random.default_rng(0), far)


def test_start_goal_and_heading_margins_are_the_documented_ones():
    cfg = NavConfig(num_obstacles=0, num_static_boxes=2)
    starts, goals, headings, start_box = [], [], [], []
    for seed in range(150):
        w = spawn_world(np.random.default_rng(seed), cfg)
        starts.append(w.robot_pos)
        goals.append(w.goal)
        headings.append(w.robot_theta)
        closest = np.minimum(np.maximum(w.robot_pos, w.boxes[:, :2]), w.boxes[:, 2:])
        start_box.append(np.linalg.norm(w.robot_pos - closest, axis=1).min())
    starts, goals = np.array(starts), np.array(goals)
    wall = lambda p: np.minimum(p, 10.0 - p).min(1)  # noqa: E731
    assert wall(starts).min() >= 0.5 and wall(starts).min() < 0.6  # robot radius + 0.3
    assert wall(goals).min() >= 0.3 and wall(goals).min() < 0.4  # robot radius + 0.1
    assert min(start_box) >= 0.5 and min(start_box) < 0.9
    assert min(headings) < -2.5 and max(headings) > 2.5 and all(-np.pi <= h < np.pi for h in headings)


def test_poles_and_obstacles_keep_their_documented_gaps():
    cfg = NavConfig(num_obstacles=10, num_poles=4, num_static_boxes=1, obstacle_speed_jitter=0.5)
    rr, pr = cfg.robot_radius, cfg.pole_radius
    pole_wall, obs_wall, obs_goal, obs_obs, obs_pole, pole_pole = [], [], [], [], [], []
    headings, speeds, waypoints = [], [], []
    for seed in range(40):
        w = spawn_world(np.random.default_rng(seed), cfg)
        pole_wall += list(np.minimum(w.poles, 10.0 - w.poles).ravel())
        for a in range(4):
            assert np.linalg.norm(w.poles[a] - w.robot_pos) >= rr + 0.5 + pr - 1e-12
            assert np.linalg.norm(w.poles[a] - w.goal) >= 0.5 + pr - 1e-12
            pole_pole += [np.linalg.norm(w.poles[a] - w.poles[b]) for b in range(a)]
        r = w.obstacle_radius
        obs_wall += list((np.minimum(w.obstacle_pos, 10.0 - w.obstacle_pos) - r[:, None]).ravel())
        d_start = np.linalg.norm(w.obstacle_pos - w.robot_pos, axis=1) - r
        assert (d_start >= rr + cfg.spawn_clearance - 1e-12).all()
        obs_goal += list(np.linalg.norm(w.obstacle_pos - w.goal, axis=1) - r)
        for j in range(10):
            obs_pole += list(np.linalg.norm(w.poles - w.obstacle_pos[j], axis=1) - r[j])
            obs_obs += [np.linalg.norm(w.obstacle_pos[j] - w.obstacle_pos[k]) - r[j] - r[k] for k in range(j)]
        headings += list(np.arctan2(w.obstacle_vel[:, 1], w.obstacle_vel[:, 0]) % (2 * np.pi))
        speeds += list(w.obstacle_speed)
        waypoints += list(w.waypoint)
    assert 0.35 <= min(pole_wall) < 0.45  # pole radius + 0.3 from the walls
    assert min(pole_pole) >= 2 * pr + 0.3
    assert 0.05 <= min(obs_wall) < 0.15  # obstacle radius + 0.05
    assert 0.5 <= min(obs_goal) < 0.8
    assert pr + 0.1 <= min(obs_pole) < pr + 0.4
    assert 0.1 <= min(obs_obs) < 0.3
    headings, speeds, waypoints = np.array(headings), np.array(speeds), np.array(waypoints)
    assert headings.min() < 0.1 and headings.max() > 2 * np.pi - 0.1  # U(0, 2 pi)
    assert abs(np.sin(headings).mean()) < 0.08 and abs(np.cos(headings).mean()) < 0.08
    assert len(set(np.round(headings, 9))) == len(headings)
    assert speeds.min() >= 0.15 - 1e-12 and speeds.max() <= 0.45 + 1e-12  # 0.3 (1 +- 0.5)
    assert speeds.min() < 0.17 and speeds.max() > 0.43
    assert waypoints.min() >= 0.45 and waypoints.max() <= 9.55 and waypoints.min() < 0.6  # r_max + 0.1
    assert not np.allclose(waypoints[:, 0], waypoints[:, 1])


def test_static_obstacles_spawn_at_rest():
    w = spawn_world(np.random.default_rng(0), NavConfig(obstacle_motion="static"))
    assert not w.obstacle_vel.any() and not w.obstacle_speed.any()
