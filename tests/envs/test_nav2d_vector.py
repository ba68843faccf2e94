"""Native vector env: exact equivalence with the single env and Gymnasium 1.x autoreset."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from navzoo.envs.nav2d import DynamicObstacleNavVectorEnv

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
WORLD = dict(obstacle_motion="social_force", num_static_boxes=2, num_poles=3, max_steps=120)


def test_make_vec_uses_native_engine():
    venv = gym.make_vec(ID, num_envs=4)
    assert isinstance(venv.unwrapped, DynamicObstacleNavVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (4, 41) and venv.observation_space.contains(obs)
    assert info["is_success"].shape == (4,) and info["_is_success"].all()


def test_env_i_replays_single_env_seeded_with_seed_plus_i():
    b, steps = 4, 400
    venv = gym.make_vec(ID, num_envs=b, vectorization_mode="vector_entry_point", **WORLD)
    acts = random_actions(steps, seed=1, batch=b)
    obs, _ = venv.reset(seed=10)
    v_obs, v_rew, v_done = [obs], [], []
    for t in range(steps):
        obs, rew, term, trunc, _ = venv.step(acts[t])
        v_obs.append(obs)
        v_rew.append(rew)
        v_done.append(term | trunc)
    assert np.array(v_done).sum() >= b  # every world finished at least one episode
    for i in range(b):
        env = gym.make(ID, **WORLD)
        obs, _ = env.reset(seed=10 + i)
        np.testing.assert_array_equal(obs, v_obs[0][i])
        done = False
        for t in range(steps):
            if done:  # NEXT_STEP: this vector step reset world i and ignored its action
                obs, reward, done = env.reset()[0], 0.0, False
            else:
                obs, reward, term, trunc, _ = env.step(acts[t, i])
                done = term or trunc
            np.testing.assert_array_equal(obs, v_obs[t + 1][i], err_msg=f"world {i} step {t}")
            assert reward == v_rew[t][i]


def test_next_step_autoreset_semantics():
    venv = DynamicObstacleNavVectorEnv(num_envs=2, num_obstacles=0, max_steps=3)
    venv.reset(seed=0)
    still = np.tile([-1.0, 0.0], (2, 1))
    for _ in range(2):
        _, _, term, trunc, _ = venv.step(still)
        assert not trunc.any()
    _, _, term, trunc, info = venv.step(still)
    assert trunc.all() and not term.any() and info["timeout"].all()
    obs, reward, term, trunc, info = venv.step(still)  # the reset step
    np.testing.assert_array_equal(reward, 0.0)
    assert not term.any() and not trunc.any() and (info["time"] == 0).all()


def test_same_step_autoreset_returns_final_obs():
    venv = DynamicObstacleNavVectorEnv(num_envs=2, num_obstacles=0, max_steps=2, autoreset_mode="SameStep")
    venv.reset(seed=0)
    still = np.tile([-1.0, 0.0], (2, 1))
    venv.step(still)
    obs, _, _, trunc, info = venv.step(still)
    assert trunc.all() and info["_final_obs"].all()
    assert info["final_info"]["timeout"].all()
    assert (info["time"] == 0).all()  # obs and info are already the next episode's
    assert info["final_obs"][0].shape == (41,) and not np.array_equal(info["final_obs"][0], obs[0])


def test_reset_mask_and_seed_list():
    venv = DynamicObstacleNavVectorEnv(num_envs=3)
    obs, _ = venv.reset(seed=[5, 6, 7])
    single = gym.make(ID)
    np.testing.assert_array_equal(obs[2], single.reset(seed=7)[0])
    before = obs.copy()
    obs, _ = venv.reset(seed=[50, 60, 70], options={"reset_mask": np.array([False, True, False])})
    np.testing.assert_array_equal(obs[0], before[0])
    np.testing.assert_array_equal(obs[1], single.reset(seed=60)[0])


def test_vector_errors_name_the_problem():
    with pytest.raises(ValueError, match="num_envs"):
        DynamicObstacleNavVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match="num_obstacles"):
        DynamicObstacleNavVectorEnv(num_envs=2, num_obstacles=-3)
    venv = DynamicObstacleNavVectorEnv(num_envs=2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        venv.step(np.array([[0.0, 0.0], [np.nan, 0.0]]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 2)))


def test_vector_dict_observation_and_render():
    venv = DynamicObstacleNavVectorEnv(num_envs=2, observation_type="dict", render_mode="rgb_array", oracle_info=True)
    obs, info = venv.reset(seed=0)
    assert obs["scan"].shape == (2, 180) and venv.observation_space.contains(obs)
    assert info["obstacle_states"].shape == (2, 8, 5)
    frames = venv.render()
    assert len(frames) == 2 and frames[0].shape == (400, 400, 3)
