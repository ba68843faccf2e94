"""A short version of test_nav2d_vector.py's replay (world i of a vector env seeded s replays the
single env seeded s + i), cheap enough to run for every mutant of the engine: 2 worlds, 40-step
episodes with social-force obstacles, boxes and poles, so that every world finishes an episode.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)

from ..conftest import random_actions

ID = "DynamicObstacleNav-v0"
WORLD = dict(obstacle_motion="social_force", num_static_boxes=2, num_poles=3, oracle_info=True)


# 16 steps is one block of the engine's pre-drawn randomness: an episode that ends on a block boundary
@pytest.mark.parametrize("max_steps", [40, 16])
def test_each_world_of_a_vector_env_replays_the_single_env_seeded_with_seed_plus_i(max_steps):
    b, steps = 2, 90
    venv = gym.make_vec(ID, num_envs=b, vectorization_mode="vector_entry_point", max_steps=max_steps, **WORLD)
    acts = random_actions(steps, seed=3, batch=b)
    obs, _ = venv.reset(seed=30)
    trace = [(obs, None, None, None)]
    for t in range(steps):
        obs, rew, term, trunc, info = venv.step(acts[t])
        trace.append((obs, rew, term | trunc, info))
    assert sum(int(d.sum()) for _, _, d, _ in trace[1:]) >= b
    for i in range(b):
        env = gym.make(ID, max_steps=max_steps, **WORLD)
        obs, _ = env.reset(seed=30 + i)
        np.testing.assert_array_equal(obs, trace[0][0][i])
        done = False
        for t in range(steps):
            v_obs, v_rew, _, v_info = trace[t + 1]
            if done:
                obs, reward, done, info = env.reset()[0], 0.0, False, None
            else:
                obs, reward, term, trunc, info = env.step(acts[t, i])
                done = term or trunc
            np.testing.assert_array_equal(obs, v_obs[i], err_msg=f"world {i} step {t}")
            assert reward == v_rew[i]
            if info is not None:
                for key in ("robot_pose", "obstacle_states", "min_obstacle_dist", "min_ttc", "path_length"):
                    np.testing.assert_array_equal(info[key], v_info[key][i], err_msg=key)


def test_a_world_reset_on_its_own_still_replays_its_single_env():
    """A reset_mask desynchronises the worlds' randomness blocks; each world must still follow its env."""
    b, steps, cut = 2, 40, 5
    venv = gym.make_vec(ID, num_envs=b, vectorization_mode="vector_entry_point", max_steps=200, **WORLD)
    acts = random_actions(steps, seed=5, batch=b)
    venv.reset(seed=50)
    v_obs = []
    for t in range(steps):
        if t == cut:
            venv.reset(options={"reset_mask": np.array([False, True])})
        v_obs.append(venv.step(acts[t])[0])
    for i in range(b):
        env = gym.make(ID, max_steps=200, **WORLD)
        env.reset(seed=50 + i)
        for t in range(steps):
            if t == cut and i == 1:
                env.reset()
            obs, _, term, trunc, _ = env.step(acts[t, i])
            assert not (term or trunc), f"world {i} ended at step {t}; pick another seed"
            np.testing.assert_array_equal(obs, v_obs[t][i], err_msg=f"world {i} step {t}")
