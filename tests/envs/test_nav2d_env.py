"""DynamicObstacleNav-v0 behaviour a user relies on: config, actions, rewards, info, long runs."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from navzoo.core.config import describe
from navzoo.envs.nav2d import DynamicObstacleNavEnv, NavConfig
from navzoo.envs.nav2d.reward import reward_terms

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"num_obstacle": 3}, "num_obstacle"),
        ({"num_obstacles": -1}, r"num_obstacles=-1 is out of range; allowed range is \[0, 64\]"),
        ({"num_obstacles": 2.5}, "num_obstacles=2.5 must be an integer"),
        ({"obstacle_speed": float("nan")}, "obstacle_speed"),
        ({"obstacle_motion": "brownian"}, "obstacle_motion='brownian' is not one of"),
        ({"obstacle_radius": (0.4, 0.2)}, "obstacle_radius"),
        ({"obstacle_radius": 0.3}, "obstacle_radius=0.3 must be a sequence"),
        ({"n_beams": 180, "num_sectors": 7}, "num_sectors=7 must divide n_beams=180"),
        ({"laser_range": 0.0}, "laser_range"),
        ({"oracle_info": "yes"}, "oracle_info"),
        ({"num_obstacles": 64}, "do not fit"),
        ({"num_static_boxes": 2, "box_size": (5.0, 9.0)}, "box_size"),
        ({"v_min": -1.0}, "v_min"),
    ],
)
def test_bad_config_raises_naming_the_key(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(ID, **kwargs)


def test_bad_render_mode_raises():
    with pytest.raises(ValueError, match="render_mode='human'"):
        DynamicObstacleNavEnv(render_mode="human")


def test_effective_config_is_exposed_and_documented():
    env = gym.make(ID, num_obstacles=14, obstacle_speed=1.5)
    cfg = env.unwrapped.config
    assert cfg.num_obstacles == 14 and cfg.obstacle_speed == 1.5 and cfg.n_beams == 180
    table = describe(NavConfig)
    for f in dataclasses.fields(NavConfig):
        assert f"`{f.name}`" in table


def test_docstring_has_gymnasium_sections():
    doc = DynamicObstacleNavEnv.__doc__
    for section in ["Description", "Action Space", "Observation Space", "Rewards", "Starting State",
                    "Episode End", "Arguments", "Version History"]:
        assert f"## {section}" in doc


def test_nan_action_raises_and_out_of_box_action_is_clipped():
    env = gym.make(ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    a, b = gym.make(ID), gym.make(ID)
    a.reset(seed=1)
    b.reset(seed=1)
    big = a.step(np.array([5.0, -7.0], dtype=np.float32))[0]
    edge = b.step(np.array([1.0, -1.0], dtype=np.float32))[0]
    np.testing.assert_array_equal(big, edge)


def test_observation_layout_and_ranges():
    env = gym.make(ID)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (41,) and obs.dtype == np.float32
    layout = env.unwrapped.observation_layout
    e = env.unwrapped.engine
    sin_e, cos_e = obs[layout["heading"]]
    assert np.arctan2(sin_e, cos_e) == pytest.approx(e.heading_err[0], abs=1e-6)
    assert obs[layout["goal_distance"]][0] == pytest.approx(e.dtg[0] / (np.sqrt(2) * 10), abs=1e-6)
    np.testing.assert_allclose(obs[layout["sectors"]], (e.ranges[0] / 3.5).reshape(36, 5).min(1), rtol=1e-6)


def test_dict_observation():
    env = gym.make(ID, observation_type="dict")
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"scan", "goal", "velocity"} and obs["scan"].shape == (180,)
    assert env.observation_space.contains(obs)


def test_laser_noise_statistics_match_config():
    env = gym.make(ID, num_obstacles=0, laser_noise=0.05)
    env.reset(seed=0)
    e = env.unwrapped.engine
    clean = gym.make(ID, num_obstacles=0, laser_noise=0.0)
    clean.reset(seed=0)
    diffs = []
    for _ in range(30):
        env.step(np.array([-1.0, 0.0], dtype=np.float32))
        clean.step(np.array([-1.0, 0.0], dtype=np.float32))
        hit = clean.unwrapped.engine.ranges[0] < 3.5
        diffs.append((e.ranges[0] - clean.unwrapped.engine.ranges[0])[hit & (e.ranges[0] < 3.5) & (e.ranges[0] > 0)])
    d = np.concatenate(diffs)
    assert len(d) > 500
    assert abs(d.mean()) < 0.01 and d.std() == pytest.approx(0.05, rel=0.15)


def test_reward_terms_on_constructed_cases():
    cfg = NavConfig()
    one = np.ones(1)
    kw = dict(v=np.array([0.3]), cmd=np.array([[0.3, 0.0]]), prev_cmd=np.array([[0.3, 0.0]]),
              success=np.array([False]), collision=np.array([False]))
    t = reward_terms(cfg, 2.0 * one, 2.1 * one, 0.5 * one, 0.6 * one, **kw)
    assert (t["dtg"], t["htg"], t["action"], t["smooth"], t["time"]) == (1.0, 1.0, 0.0, 0.0, -2.0)
    t = reward_terms(cfg, 2.2 * one, 2.1 * one, 0.7 * one, 0.6 * one, **kw)  # moving away, turning away
    assert t["dtg"] == 0.0 and t["htg"] == 0.0
    t = reward_terms(cfg, 2.2 * one, 2.1 * one, 0.1 * one, 0.05 * one, **kw)  # inside the 10 deg cone
    assert t["htg"] == 1.0
    spin = dict(kw, v=np.array([0.0]), cmd=np.array([[0.0, 1.5]]), prev_cmd=np.array([[0.0, -1.5]]))
    t = reward_terms(cfg, 2.0 * one, 2.0 * one, 0.5 * one, 0.5 * one, **spin)
    assert t["action"] == -1.0 and t["smooth"] == pytest.approx(-0.5 * 2.0)
    t = reward_terms(cfg, one, one, one, one, **dict(kw, success=np.array([True])))
    assert t["goal"] == 200.0
    t = reward_terms(cfg, one, one, one, one, **dict(kw, collision=np.array([True])))
    assert t["collision"] == -200.0


def test_goal_reached_gives_success_and_reward():
    env = gym.make(ID, num_obstacles=0)
    env.reset(seed=0)
    e = env.unwrapped.engine
    e.goal[0] = e.robot_pos[0] + 0.31 * np.array([np.cos(e.robot_theta[0]), np.sin(e.robot_theta[0])])
    e.dtg[0] = 0.31  # one step at the ramped 0.2 m/s covers 0.02 m
    _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert terminated and not truncated and info["is_success"] and not info["collision"]
    assert reward == pytest.approx(200 + 1 + 1 - 0.5 * 1.0 - 2)  # goal, dtg, htg, smooth (command 0 -> v_max), time


def test_timeout_truncates_with_info():
    env = gym.make(ID, num_obstacles=0, max_steps=7)
    env.reset(seed=0)
    for _ in range(7):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], dtype=np.float32))
    assert truncated and not terminated and info["timeout"]
    assert info["time"] == pytest.approx(0.7)


def test_info_clearance_and_oracle_states():
    env = gym.make(ID, num_obstacles=4, num_poles=3, num_static_boxes=1, oracle_info=True)
    _, info = env.reset(seed=2)
    states = info["obstacle_states"]
    assert states.shape == (4, 5) and info["poles"].shape == (3, 2) and info["boxes"].shape == (1, 4)
    gap = np.linalg.norm(states[:, :2] - info["robot_pose"][:2], axis=1) - states[:, 4] - 0.2
    assert info["min_obstacle_dist"] == pytest.approx(gap.min())
    assert info["min_ttc"] >= 0
    plain = gym.make(ID)
    assert "obstacle_states" not in plain.reset(seed=0)[1]


def test_ten_thousand_random_steps_without_nan():
    env = gym.make(ID, obstacle_motion="social_force", num_static_boxes=2, num_poles=4, obstacle_speed=1.5)
    obs, _ = env.reset(seed=0)
    episodes = 0
    for a in random_actions(10_000, seed=1):
        obs, reward, terminated, truncated, info = env.step(a)
        assert np.isfinite(obs).all() and np.isfinite(reward)
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            episodes += 1
            obs, _ = env.reset()
    assert episodes > 5
