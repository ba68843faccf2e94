"""The privileged course planner of QuadDepthAvoid-v1: plans on hand-made courses, pose, mover timing, flights."""

from __future__ import annotations

from types import SimpleNamespace

import gymnasium as gym
import numpy as np
import pybullet as p
import pytest

import navzoo  # noqa: F401
from navzoo.agents.classical.course_planner import CoursePlanner, plan_course
from navzoo.envs.quad.config import QuadConfig
from navzoo.envs.quad.env import state_layout
from navzoo.envs.quad.levels import Course, course_occupancy
from navzoo.zoo.policies import make_policy

LAYOUT = state_layout(QuadConfig())


def corridor(**kwargs) -> Course:
    base = {"level": 1, "goal": np.array([8.0, 0.0]), "width": 10.0, "start_yaw": 0.0}
    return Course(**{**base, **kwargs})


def test_empty_corridor_plans_a_straight_path():
    plan = plan_course(corridor())
    length = plan.path_length([0.0, 0.0])
    assert 8.0 - 0.15 <= length <= 8.0 * 1.02 + 0.15  # straight within the grid's resolution
    ahead = plan.lookahead_points([0.0, 0.0], [1.0, 2.0, 50.0])
    assert np.allclose(ahead[:2, 1], 0.0, atol=0.1) and ahead[0, 0] == pytest.approx(1.0, abs=0.15)
    assert np.allclose(ahead[2], [8.0, 0.0], atol=0.1)  # past the goal: the goal


def test_wall_with_a_gap_routes_through_the_gap():
    # a wall across the corridor at x = 4 with a 2 m gap centred at y = +3
    wall = np.array([[4.0, 4.5, 0.15, 0.5], [4.0, -1.0, 0.15, 3.0]])  # x, y, half_x, half_y
    plan = plan_course(corridor(boxes=wall))
    points = plan.lookahead_points([0.0, 0.0], np.arange(0.1, 15.0, 0.1))
    at_wall = points[np.abs(points[:, 0] - 4.0) < 0.2]
    assert len(at_wall) and np.all((at_wall[:, 1] > 2.0 + 0.4) & (at_wall[:, 1] < 4.0 - 0.4))
    assert plan.path_length([0.0, 0.0]) > 8.0 + 2.0  # the detour is longer than the straight line
    occ = course_occupancy(corridor(boxes=wall), points[:, 0], points[:, 1])
    assert not occ.diagonal().any()  # no path point inside the wall


def test_blocked_course_has_no_path():
    wall = np.array([[4.0, 0.0, 0.15, 6.0]])
    plan = plan_course(corridor(boxes=wall))
    assert plan.path_length([0.0, 0.0]) == np.inf


def test_bad_arguments_name_the_value():
    with pytest.raises(ValueError, match="resolution"):
        plan_course(corridor(), resolution=0.0)
    with pytest.raises(ValueError, match="lookahead"):
        CoursePlanner(None, LAYOUT, lookahead=0.0)
    with pytest.raises(ValueError, match="goal_bearing"):
        CoursePlanner(None, [n for n in LAYOUT if n != "goal_bearing"])
    with pytest.raises(ValueError, match="max_speed"):
        CoursePlanner(None, LAYOUT, max_speed=2.0)
    with pytest.raises(ValueError, match="state_layout"):
        CoursePlanner.from_env(gym.make("Pendulum-v1"))


def test_pose_from_the_observation_matches_the_vehicle():
    env = gym.make("QuadDepthAvoid-v1", level=2)
    planner = CoursePlanner.from_env(env)
    obs, info = env.reset(seed=3)
    for _ in range(15):
        obs, _, terminated, truncated, info = env.step(np.array([0.5, 0.4], dtype=np.float32))
        assert not (terminated or truncated)
    xy, yaw = planner.pose(obs["state"].astype(np.float64), env.unwrapped.course.goal)
    assert np.allclose(xy, info["position"][:2], atol=0.02)
    _, orn = p.getBasePositionAndOrientation(env.unwrapped.vehicle.body, physicsClientId=env.unwrapped._client)
    assert yaw == pytest.approx(p.getEulerFromQuaternion(orn)[2], abs=1e-3)
    env.close()


def test_distance_scale_matches_the_env():
    from navzoo.envs.quad import env as quad_env

    env = gym.make("QuadDepthAvoid-v1", level=2)
    assert CoursePlanner.from_env(env).env.distance_scale == quad_env.DISTANCE_SCALE
    env.close()


def fake_env(course: Course) -> SimpleNamespace:
    return SimpleNamespace(course=course, config=QuadConfig())


def test_mover_timing_waits_for_a_crossing_mover():
    # a mover crossing the straight path at x = 4 reaches y = 0 at t = 1.6 s, where a vehicle
    # flying at full speed (2.5 m/s) would be: the planner must pick a slower speed
    crossing = np.array([[4.0, -0.8, 0.3, 0.5, 0.0]])
    free = CoursePlanner(fake_env(corridor()), LAYOUT)
    blocked = CoursePlanner(fake_env(corridor(movers=crossing)), LAYOUT, mover_horizon=3.0)
    for planner in (free, blocked):
        planner._course, planner._plan, planner._steps = planner.env.course, plan_course(planner.env.course), 0
    assert free._time_movers(free.env.course, np.array([0.0, 0.0]), 1.0) == 1.0
    slower = blocked._time_movers(blocked.env.course, np.array([0.0, 0.0]), 1.0)
    assert slower < 1.0


def test_flies_an_empty_corridor_to_the_goal():
    env = gym.make("QuadDepthAvoid-v1", level=1)
    planner = make_policy({"kind": "course_planner"}, env)
    obs, _ = env.reset(seed=0, options={"course": corridor()})
    for _ in range(60):
        action, _ = planner.predict(obs)
        assert env.action_space.contains(action)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert info["is_success"] and info["time"] < 8.0 / 1.5  # mostly at full speed
    env.close()


def test_reaches_the_goal_around_a_wall():
    wall = np.array([[4.0, 4.5, 0.15, 0.5], [4.0, -1.0, 0.15, 3.0]])
    env = gym.make("QuadDepthAvoid-v1", level=1)
    planner = CoursePlanner.from_env(env)
    obs, _ = env.reset(seed=0, options={"course": corridor(boxes=wall)})
    done = False
    while not done:
        action, _ = planner.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    assert info["is_success"], {k: info[k] for k in ("collision", "out_of_bounds", "timeout")}
    env.close()
