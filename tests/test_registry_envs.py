"""Registry-wide contract tests: every registered navzoo id is picked up automatically."""

from __future__ import annotations

import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import navzoo

from .conftest import NAVZOO_IDS


def rollout(env, seed: int, n: int = 150):
    """Observations, rewards and done flags of n steps of seeded random actions."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    trace = [obs]
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace.append((obs, reward, terminated, truncated, info["time"]))
        if terminated or truncated:
            obs, _ = env.reset()
            trace.append(obs)
    return trace


def assert_same(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    else:
        np.testing.assert_array_equal(a, b)


def batch_item(obs, i: int):
    """Element i of a batched (possibly Dict) observation."""
    return {k: v[i] for k, v in obs.items()} if isinstance(obs, dict) else obs[i]


def batch_size(obs) -> int:
    return len(next(iter(obs.values()))) if isinstance(obs, dict) else len(obs)


def test_registered_ids_cover_design():
    assert {"DynamicObstacleNav-v0", "QuadDepthAvoid-v1", "GravityFromImage-v0"} <= set(NAVZOO_IDS)


def test_register_is_idempotent():
    before = dict(gym.registry)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # re-registering would warn "Overriding environment"
        navzoo.register_envs()
        navzoo.register_envs()
    assert dict(gym.registry) == before


def test_make_with_module_prefix_without_import():
    code = "import gymnasium as gym; e = gym.make('navzoo:DynamicObstacleNav-v0'); print(e.reset(seed=0)[0].shape)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(41,)"


def test_gymnasium_check_env_without_warnings(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)



def test_sb3_check_env_without_warnings(env_id):
    env = gym.make(env_id)  # outside the filter: Gymnasium warns at make that a superseded version is out of date
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env, warn=True)


def test_same_seed_same_trajectory(env_id):
    a = rollout(gym.make(env_id), seed=3)
    b = rollout(gym.make(env_id), seed=3)
    assert_same(a, b)
    c = rollout(gym.make(env_id), seed=4)
    with pytest.raises(AssertionError):
        assert_same(a, c)


def test_every_render_mode(env_id):
    for mode in gym.make(env_id).metadata["render_modes"]:
        env = gym.make(env_id, render_mode=mode)
        env.reset(seed=0)
        frame = env.render()
        if mode == "rgb_array":
            assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
            assert frame.std() > 0  # something was drawn
        env.step(env.action_space.sample())
        env.render()
        env.close()


def test_pickle_round_trip_continues_identically(env_id):
    env = gym.make(env_id)
    env.reset(seed=5)
    for _ in range(10):
        env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    env.action_space.seed(0)
    action = env.action_space.sample()
    assert_same(env.step(action)[:4], clone.step(action)[:4])


def test_spawn_subprocess_vector_env(env_id):
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="async", vector_kwargs={"context": "spawn"})
    try:
        obs, _ = envs.reset(seed=0)
        assert batch_size(obs) == 2
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert reward.shape == (2,) and "is_success" in info
        single = gym.make(env_id)
        assert_same(single.reset(seed=1)[0], batch_item(envs.reset(seed=0)[0], 1))
        assert len({proc.pid for proc in envs.processes}) == 2  # one process per env
        if "_client" in vars(single.unwrapped):  # pybullet envs: each process holds its own connected client
            assert all(c >= 0 for c in envs.get_attr("_client"))
    finally:
        envs.close()


def test_sync_vector_env(env_id):
    envs = gym.make_vec(env_id, num_envs=3, vectorization_mode="sync")
    obs, _ = envs.reset(seed=0)
    assert batch_size(obs) == 3
    envs.step(envs.action_space.sample())
    envs.close()


def test_info_keys_every_step(env_id):
    env = gym.make(env_id)
    _, info = env.reset(seed=0)
    required = {"is_success", "collision", "time"}
    assert required <= info.keys()
    for _ in range(20):
        *_, info = env.step(env.action_space.sample())
        assert required <= info.keys()
