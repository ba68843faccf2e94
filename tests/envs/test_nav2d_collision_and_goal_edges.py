"""Where a collision and a success start: the robot disc touching a wall exactly (not a collision)
and overlapping it (a collision) on each side, a wall hit in a world that also has boxes, a wall hit
in one world of a vector env flagging only that world, and the goal exactly at the tolerance (not
reached: success is strictly closer).
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.envs.nav2d import DynamicObstacleNavVectorEnv
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.engine import NavEngine

STILL = np.array([[-1.0, 0.0]])


def engine(b=1, **kwargs):
    e = NavEngine(NavConfig(num_obstacles=0, laser_noise=0.0, **kwargs), b)
    rngs = [np.random.default_rng(i) for i in range(b)]
    for i in range(b):
        e.reset_world(i, rngs[i])
    return e, rngs


@pytest.mark.parametrize("x, y, hit", [
    (0.25, 5.0, False), (0.2, 5.0, False), (0.1875, 5.0, True),  # radius 0.2: touching the wall x = 0 is fine
    (9.75, 5.0, False), (9.8, 5.0, False), (9.8125, 5.0, True),
    (5.0, 0.2, False), (5.0, 0.1875, True), (5.0, 9.8, False), (5.0, 9.8125, True),
])
def test_a_wall_collision_needs_the_disc_to_overlap_the_wall(x, y, hit):
    e, rngs = engine()
    e.robot_pos[0] = (x, y)
    _, _, collision, _ = e.step(STILL, rngs)
    assert bool(collision[0]) == hit


def test_a_wall_hit_counts_in_a_world_with_boxes_too():
    e, rngs = engine(num_static_boxes=1)
    e.boxes[0] = [[6.0, 6.0, 7.0, 7.0]]
    e.robot_pos[0] = (0.1, 3.0)
    assert e.step(STILL, rngs)[2][0]


def test_a_wall_hit_in_one_world_flags_only_that_world():
    venv = DynamicObstacleNavVectorEnv(num_envs=3, num_obstacles=0)
    venv.reset(seed=0)
    venv.engine.robot_pos[1] = (0.1, 5.0)
    venv.engine.robot_pos[[0, 2]] = (5.0, 5.0)
    _, _, term, _, info = venv.step(np.tile([-1.0, 0.0], (3, 1)))
    np.testing.assert_array_equal(info["collision"], [False, True, False])
    np.testing.assert_array_equal(term, [False, True, False])


def test_the_goal_exactly_at_the_tolerance_is_not_reached():
    e, rngs = engine(goal_tolerance=0.25)
    e.robot_pos[0], e.goal[0] = (5.0, 5.0), (5.25, 5.0)
    _, success, _, _ = e.step(STILL, rngs)
    assert e.dtg[0] == 0.25 and not success[0]
    e.goal[0] = (5.0, 5.1875)
    _, success, _, _ = e.step(STILL, rngs)
    assert success[0]


@pytest.mark.parametrize("x, hit", [(5.75, False), (5.8125, True), (5.5, False)])
def test_a_box_collision_needs_the_disc_to_overlap_the_box(x, hit):
    e, rngs = engine(b=2, num_static_boxes=1, robot_radius=0.25)  # 0.25: exact in binary, so is the touch
    e.boxes[:] = [[6.0, 4.0, 7.0, 6.0]]
    e.robot_pos[0], e.robot_pos[1] = (2.0, 2.0), (x, 5.0)  # world 1 by the box's left side, world 0 far away
    _, _, collision, _ = e.step(np.tile(STILL, (2, 1)), rngs)
    np.testing.assert_array_equal(collision, [False, hit])


@pytest.mark.parametrize("y, hit", [(6.75, False), (6.8125, True), (6.85, True), (6.5, False)])
def test_a_pole_collision_needs_the_disc_to_overlap_the_pole(y, hit):
    # contact distance = robot 0.2 + pole 0.05; a second pole far away must not matter
    e, rngs = engine(b=2, num_poles=2)
    e.poles[:] = [[5.0, 7.0], [1.0, 1.0]]
    e.robot_pos[0], e.robot_pos[1] = (8.0, 3.0), (5.0, y)
    _, _, collision, _ = e.step(np.tile(STILL, (2, 1)), rngs)
    np.testing.assert_array_equal(collision, [False, hit])


def test_a_wall_hit_counts_in_a_world_with_poles_too():
    e, rngs = engine(num_poles=1)
    e.poles[0] = [[5.0, 5.0]]
    e.robot_pos[0] = (9.95, 3.0)
    assert e.step(STILL, rngs)[2][0]
