"""The DWA baseline on constructed scans."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from navzoo.agents.classical import DynamicWindowApproach


@pytest.fixture
def dwa_env():
    env = gym.make("DynamicObstacleNav-v0")
    return env, DynamicWindowApproach.from_env(env), env.unwrapped.observation_layout


def obs_with(layout, sectors=1.0, heading=(0.0, 1.0), dist=0.3, velocity=(0.5, 0.0)):
    obs = np.ones(41, np.float32)
    obs[layout["sectors"]] = sectors
    obs[layout["heading"]] = heading
    obs[layout["goal_distance"]] = dist
    obs[layout["velocity"]] = velocity
    return obs


def test_free_space_drives_toward_the_goal(dwa_env):
    _, dwa, layout = dwa_env
    action, _ = dwa.predict(obs_with(layout))
    assert action[0] > 0.5 and abs(action[1]) < 0.3
    left, _ = dwa.predict(obs_with(layout, heading=(1.0, 0.0)))  # goal 90 deg to the left
    assert left[1] > 0.3


def test_obstacle_ahead_slows_or_turns(dwa_env):
    _, dwa, layout = dwa_env
    sectors = np.ones(36)
    sectors[16:20] = 0.15  # ~0.5 m straight ahead
    action, _ = dwa.predict(obs_with(layout, sectors=sectors))
    free, _ = dwa.predict(obs_with(layout))
    assert action[0] < free[0] or abs(action[1]) > 0.3


def test_surrounded_robot_freezes(dwa_env):
    _, dwa, layout = dwa_env
    action, _ = dwa.predict(obs_with(layout, sectors=0.06, velocity=(0.0, 0.0)))
    assert action[0] == pytest.approx(-1.0) and dwa.frozen_steps == 1  # v = 0


def test_dwa_runs_episodes_and_rejects_bad_input(dwa_env):
    env, dwa, _ = dwa_env
    obs, _ = env.reset(seed=123)
    for _ in range(50):
        obs, _, term, trunc, _ = env.step(dwa.predict(obs)[0])
        if term or trunc:
            break
    with pytest.raises(ValueError, match="NaN"):
        dwa.predict(np.full(41, np.nan, np.float32))
    with pytest.raises(ValueError, match="observation_layout"):
        DynamicWindowApproach.from_env(gym.make("Pendulum-v1"))
