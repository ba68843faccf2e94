"""Single-env and vector-env edges that the physics tests do not look at: the info flags' types on
reset and on a collision, the action box and its clipping, float32 actions handled in float64, the
NaN message, render_fps, the goal-distance entry's saturation, warning-free construction, the
social-force relaxation term, pooling two beams per sector, and the seed list's length check.
"""

from __future__ import annotations

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.envs.nav2d import DynamicObstacleNavEnv, DynamicObstacleNavVectorEnv
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.lidar import pool_sectors
from navzoo.envs.nav2d.obstacles import step_obstacles

ID = "DynamicObstacleNav-v0"


def test_info_flags_are_bools_false_at_reset_and_true_on_a_collision():
    env = gym.make(ID, obstacle_motion="static")
    _, info = env.reset(seed=0)
    assert (info["is_success"], info["collision"], info["timeout"]) == (False, False, False)
    assert all(type(info[k]) is bool for k in ("is_success", "collision", "timeout"))
    e = env.unwrapped.engine
    e.obstacle_pos[0, 0] = e.robot_pos[0]
    _, reward, term, trunc, info = env.step(np.array([-1.0, 0.0], np.float32))
    assert term and not trunc and info["collision"] is True and info["is_success"] is False
    assert reward < -100
    venv = DynamicObstacleNavVectorEnv(num_envs=2)
    _, infos = venv.reset(seed=0)
    for key in ("is_success", "collision", "timeout"):
        assert infos[key].dtype == np.bool_ and not infos[key].any(), key


def test_the_action_box_and_clipping():
    env = gym.make(ID)
    np.testing.assert_array_equal(env.action_space.low, [-1.0, -1.0])
    np.testing.assert_array_equal(env.action_space.high, [1.0, 1.0])
    trajectories = []
    for action in ([1.5, -1.7], [1.0, -1.0]):
        env.reset(seed=1)
        for _ in range(5):
            obs, *_ = env.step(np.array(action, np.float32))
        trajectories.append(obs)
    np.testing.assert_array_equal(trajectories[0], trajectories[1])


def test_float32_actions_are_used_in_float64():
    env = gym.make(ID, num_obstacles=0)
    a32 = np.array([0.3, -0.7], np.float32)
    env.reset(seed=2)
    env.step(a32)
    pose32 = env.unwrapped.engine.robot_pos.copy(), env.unwrapped.engine.v.copy()
    env.reset(seed=2)
    env.step(a32.astype(np.float64))
    np.testing.assert_array_equal(pose32[0], env.unwrapped.engine.robot_pos)
    np.testing.assert_array_equal(pose32[1], env.unwrapped.engine.v)
    assert env.unwrapped.engine.v.dtype == np.float64


def test_a_nan_action_is_refused_naming_the_env_and_the_action():
    env = gym.make(ID)
    env.reset(seed=0)
    message = "DynamicObstacleNav-v0 (DynamicObstacleNavEnv): action contains NaN or inf: array([nan,  0.])"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        env.step(np.array([np.nan, 0.0]))


def test_render_fps_follows_the_control_period_and_construction_is_silent():
    assert DynamicObstacleNavEnv().metadata["render_fps"] == 10
    assert DynamicObstacleNavEnv(dt=0.05).metadata["render_fps"] == 20
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        DynamicObstacleNavEnv()
        DynamicObstacleNavEnv(observation_type="dict")
        DynamicObstacleNavVectorEnv(num_envs=2)


def test_the_goal_distance_entry_saturates_at_one():
    env = gym.make(ID, num_obstacles=0)
    env.reset(seed=0)
    e = env.unwrapped.engine
    e.robot_pos[0], e.goal[0] = (-12.0, -12.0), (10.0, 10.0)  # farther apart than the arena's diagonal
    e.dtg[:], e.heading_err[:] = e._goal_geometry(slice(None))
    obs = e.observation("flat")[0]
    assert e.dtg[0] > np.sqrt(2.0) * 10.0 and obs[36] == 1.0


def test_social_force_relaxes_toward_the_desired_velocity_over_tau():
    cfg = NavConfig(num_obstacles=1, obstacle_motion="social_force", social_force_strength=0.0,
                    relaxation_time=0.5, obstacle_speed=1.0)
    pos, vel = np.array([[[5.0, 5.0]]]), np.array([[[0.0, 0.2]]])
    waypoint = np.array([[[9.0, 5.0]]])  # desired velocity (1, 0)
    u = np.full((1, 1, 3), 0.9)  # no random waypoint change
    _, new_vel, _ = step_obstacles(pos, vel, np.array([[1.0]]), np.array([[0.3]]), waypoint, u,
                                   np.array([[1.0, 1.0]]), np.zeros((1, 0, 4)), np.zeros((1, 0, 2)), cfg)
    expected = vel + cfg.dt * (np.array([1.0, 0.0]) - vel) / 0.5  # dv/dt = (v0 - v) / tau
    np.testing.assert_allclose(new_vel, expected, atol=1e-12)


def test_two_beams_per_sector_pool_to_their_minimum():
    ranges = np.array([[3.0, 1.0, 2.5, 0.5, 1.5, 2.0]])
    np.testing.assert_array_equal(pool_sectors(ranges, 3), [[1.0, 0.5, 1.5]])


def test_a_seed_list_of_the_wrong_length_is_refused():
    venv = DynamicObstacleNavVectorEnv(num_envs=2)
    with pytest.raises(ValueError, match=r"^seed list has 3 entries; expected 2$"):
        venv.reset(seed=[1, 2, 3])
