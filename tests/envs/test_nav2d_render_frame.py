"""What a rendered DynamicObstacleNav frame shows, and where (render.py's module docstring): a white
arena with a black border, grey boxes, poles, laser beams (hits and misses in their own colours), red
obstacles with a velocity arrow one second ahead, the green goal ring and cross, and the blue robot
with its heading; world y up, so the image is the top-down map with row 0 at y = arena_size.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)

WHITE, BLACK, GREY = (255, 255, 255), (0, 0, 0), (150, 150, 150)
ROBOT, NOSE, OBSTACLE, ARROW = (30, 90, 220), (0, 0, 90), (220, 60, 50), (120, 20, 20)
POLE, GOAL, HIT, MISS = (40, 40, 160), (0, 170, 0), (255, 190, 190), (215, 235, 215)


@pytest.fixture
def frame():  # per test, not per module: mutmut maps a mutant to the tests that call render_world
    env = gym.make("DynamicObstacleNav-v0", render_mode="rgb_array", num_obstacles=2, num_static_boxes=1,
                   num_poles=1, obstacle_motion="static", laser_noise=0.0)
    env.reset(seed=0)
    e = env.unwrapped.engine
    e.robot_pos[0], e.robot_theta[0] = (3.0, 5.0), 0.0  # facing +x: right in the image
    e.goal[0] = (8.0, 2.0)
    e.obstacle_pos[0] = [[3.0, 7.0], [1.0, 2.0]]  # 2 m above the robot; far below left
    e.obstacle_radius[0] = 0.25
    e.obstacle_vel[0] = [[0.0, 0.0], [1.0, 0.0]]  # the second one moves right at 1 m/s
    e.boxes[0] = [[7.0, 7.0, 8.0, 8.0]]
    e.poles[0] = [[5.0, 8.5]]
    e.discs[0, :2, :2], e.discs[0, :2, 2] = e.obstacle_pos[0], 0.25
    e.discs[0, 2:, :2] = e.poles[0]
    e.segments[0, 4:] = [[7, 7, 8, 7], [8, 7, 8, 8], [8, 8, 7, 8], [7, 8, 7, 7]]
    e.ranges[:] = e._scan(slice(0, 1), np.zeros((1, e.cfg.n_beams)))
    img = env.render()
    env.close()
    return img, e


def px(e, xy):
    scale = (e.cfg.render_size - 1) / e.cfg.arena_size
    return int(round(xy[0] * scale)), int(round((e.cfg.arena_size - xy[1]) * scale))


def at(img, e, xy, dx=0, dy=0):
    u, v = px(e, xy)
    return tuple(int(c) for c in img[v + dy, u + dx])


def near(img, e, xy, colour, radius=1):
    u, v = px(e, xy)
    patch = img[v - radius: v + radius + 1, u - radius: u + radius + 1].reshape(-1, 3)
    return any(tuple(int(c) for c in p) == colour for p in patch)


def test_the_frame_is_a_white_arena_with_a_black_border(frame):
    img, e = frame
    assert img.shape == (400, 400, 3) and img.dtype == np.uint8
    assert tuple(img[0, 0]) == BLACK and tuple(img[399, 200]) == BLACK and tuple(img[200, 1]) == BLACK
    assert at(img, e, (9.5, 5.0)) == WHITE  # beyond the laser's reach, nothing drawn
    # the border: the three outermost pixel rows and columns
    for row, col in ((20, 2), (20, 397), (2, 200), (397, 200)):
        assert tuple(img[row, col]) == BLACK, (row, col)
    for row, col in ((20, 3), (20, 396), (3, 200), (396, 200)):
        assert tuple(img[row, col]) == WHITE, (row, col)


def test_robot_and_heading_are_drawn_at_the_robot_pose(frame):
    img, e = frame
    assert at(img, e, (3.0, 5.0), dx=-4) == ROBOT  # behind the centre: the disc
    assert at(img, e, (3.0, 5.0), dy=-4) == ROBOT  # above it (world +y is up)
    assert at(img, e, (3.0, 5.0), dx=10) == NOSE  # the heading line points right (+x)
    assert at(img, e, (3.0, 5.0), dx=-10) != NOSE
    assert at(img, e, (3.0, 5.0), dx=16) != NOSE  # it is 1.6 robot radii long (12.8 px)
    assert at(img, e, (3.0, 5.0), dy=-11) != ROBOT and at(img, e, (3.0, 5.0), dx=-11) != ROBOT  # radius 8 px


def test_obstacles_poles_boxes_and_the_goal(frame):
    img, e = frame
    assert at(img, e, (3.0, 7.0)) == OBSTACLE  # a still obstacle: no arrow over it
    assert at(img, e, (3.0, 7.0), dx=7) == OBSTACLE
    assert at(img, e, (1.0, 2.0), dx=-7) == OBSTACLE
    assert near(img, e, (1.6, 2.0), ARROW)  # the moving one's arrow points one second ahead (+x)
    assert not near(img, e, (0.4, 2.0), ARROW, radius=2)
    assert at(img, e, (5.0, 8.5)) == POLE
    assert at(img, e, (5.0, 8.5), dx=5) != POLE and at(img, e, (5.0, 8.5), dy=5) != POLE  # a 2 px dot
    assert at(img, e, (3.0, 7.0), dy=-14) != OBSTACLE  # radius 10 px
    assert at(img, e, (7.5, 7.5)) == GREY
    assert at(img, e, (8.0, 2.0)) == GOAL  # the cross
    assert at(img, e, (8.0, 2.0), dx=4) == GOAL and at(img, e, (8.0, 2.0), dy=-4) == GOAL  # its arms (10 px)
    assert at(img, e, (8.0, 2.0), dx=8) != GOAL  # between the cross and the ring
    assert at(img, e, (8.0, 2.0), dx=12, dy=12) != GOAL  # outside the ring (radius 11 px, 2 px wide)
    ring = px(e, (8.0, 2.0))[0] + int(0.3 * 399 / 10)
    assert tuple(int(c) for c in img[px(e, (8.0, 2.0))[1], ring]) == GOAL  # the tolerance ring


def patch(img, e, xy, radius=1):
    u, v = px(e, xy)
    return img[v - radius: v + radius + 1, u - radius: u + radius + 1].reshape(-1, 3).astype(int)


def test_beams_are_drawn_to_their_returns_in_hit_and_miss_colours(frame):
    img, e = frame
    up = int(np.argmin(np.abs(e.offsets - np.pi / 2)))  # the beams to the obstacle 2 m above the robot
    assert e.ranges[0, up] < e.cfg.laser_range
    hit = patch(img, e, (3.0, 6.2))  # between the robot and the obstacle: hit beams (reddish)
    assert (hit[:, 0] > hit[:, 1] + 20).any() and not (hit[:, 1] > hit[:, 0]).any()
    down = int(np.argmin(np.abs(e.offsets + np.pi / 2)))  # toward y = 2: nothing within 3.5 m
    assert e.ranges[0, down] == e.cfg.laser_range
    miss = patch(img, e, (3.0, 3.0))  # below the robot: missing beams (greenish)
    assert (miss[:, 1] > miss[:, 0] + 10).any() and not (miss[:, 0] > miss[:, 1]).any()
    assert (patch(img, e, (3.0, 1.3), radius=2) == 255).all()  # beyond the 3.5 m range: nothing


def test_the_vector_env_renders_each_world():
    venv = gym.make_vec("DynamicObstacleNav-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        render_mode="rgb_array", render_size=96)
    venv.reset(seed=1)
    frames = venv.render()
    assert isinstance(frames, tuple) and len(frames) == 2 and frames[0].shape == (96, 96, 3)
    assert not np.array_equal(frames[0], frames[1])  # two different worlds
    plain = gym.make_vec("DynamicObstacleNav-v0", num_envs=2, vectorization_mode="vector_entry_point")
    plain.reset(seed=1)
    assert plain.render() is None
    assert gym.make("DynamicObstacleNav-v0").unwrapped.render() is None
