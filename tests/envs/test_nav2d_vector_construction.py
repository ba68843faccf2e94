"""The nav vector env's own constructor arguments: num_envs (default 1, a real integer), gym.make_vec's
``max_episode_steps`` as the env's ``max_steps`` (1 allowed), render_mode and autoreset_mode, each
refused with its message.
"""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.envs.nav2d import DynamicObstacleNavVectorEnv


def test_defaults_and_the_time_limit_keyword():
    venv = DynamicObstacleNavVectorEnv()
    assert venv.num_envs == 1
    assert venv.metadata["render_modes"] == ["rgb_array"] and venv.metadata["render_fps"] == 10
    assert DynamicObstacleNavVectorEnv(dt=0.05).metadata["render_fps"] == 20
    assert DynamicObstacleNavVectorEnv(num_envs=np.int64(3)).num_envs == 3
    venv = DynamicObstacleNavVectorEnv(num_envs=2, max_episode_steps=1)
    assert venv.config.max_steps == 1
    venv.reset(seed=0)
    _, _, _, trunc, _ = venv.step(np.tile([-1.0, 0.0], (2, 1)))
    assert trunc.all()
    made = gym.make_vec("DynamicObstacleNav-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        max_episode_steps=7)
    assert made.unwrapped.config.max_steps == 7


@pytest.mark.parametrize("kwargs, message", [
    ({"num_envs": True}, "num_envs=True must be an integer >= 1"),
    ({"num_envs": 2.0}, "num_envs=2.0 must be an integer >= 1"),
    ({"num_envs": 0}, "num_envs=0 must be an integer >= 1"),
    ({"max_episode_steps": 0}, "max_episode_steps=0 must be a positive integer or None"),
    ({"max_episode_steps": 2.5}, "max_episode_steps=2.5 must be a positive integer or None"),
    ({"render_mode": "human"}, "render_mode='human' is not one of ['rgb_array']"),
    ({"autoreset_mode": "Disabled"}, "autoreset_mode='Disabled' is not supported; use NextStep or SameStep"),
])
def test_bad_arguments_raise_their_messages(kwargs, message):
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        DynamicObstacleNavVectorEnv(**kwargs)
