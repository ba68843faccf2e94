"""SB3 on the native batched env: VecEnv semantics and training speed-up."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import TD3

from navzoo.agents.sb3_vec import GymnasiumVecEnvAdapter, make_sb3_vec_env


def test_adapter_reports_terminal_observation_and_truncation():
    venv = make_sb3_vec_env("DynamicObstacleNav-v0", n_envs=2, seed=0, env_kwargs={"num_obstacles": 0, "max_steps": 3})
    obs = venv.reset()
    assert obs.shape == (2, 41)
    still = np.tile([-1.0, 0.0], (2, 1))
    for _ in range(2):
        obs, rew, dones, infos = venv.step(still)
        assert not dones.any()
    obs, rew, dones, infos = venv.step(still)
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] and info["timeout"]
        assert info["terminal_observation"].shape == (41,)
        assert not np.array_equal(info["terminal_observation"], obs[i])  # obs is the next episode's
        assert info["episode"]["l"] == 3  # VecMonitor closed the episode


def test_adapter_seeding_matches_single_env():
    venv = make_sb3_vec_env("DynamicObstacleNav-v0", n_envs=3, seed=7)
    obs = venv.reset()
    np.testing.assert_array_equal(obs[2], gym.make("DynamicObstacleNav-v0").reset(seed=9)[0])


def test_adapter_needs_same_step_autoreset():
    with pytest.raises(ValueError, match="SameStep"):
        GymnasiumVecEnvAdapter(gym.make_vec("DynamicObstacleNav-v0", num_envs=2))


def test_generic_ids_use_sb3_vec_env():
    venv = make_sb3_vec_env("Pendulum-v1", n_envs=2, seed=0)
    assert venv.reset().shape == (2, 3)


def test_td3_trains_on_the_native_vector_env():
    venv = make_sb3_vec_env("DynamicObstacleNav-v0", n_envs=4, seed=0)
    model = TD3("MlpPolicy", venv, learning_starts=100, buffer_size=2000, seed=0,
                policy_kwargs={"net_arch": [32, 32]})
    model.learn(600)
    assert model.num_timesteps == 600 and len(model.ep_info_buffer) > 0
    assert "is_success" in model.ep_info_buffer[0]
