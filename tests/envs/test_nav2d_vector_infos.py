"""The nav vector env's per-world infos in both autoreset modes: success and collision flags are the
step's own (bool, False for a world that is being reset), SAME_STEP's fresh infos after a reset are
all False, ``final_obs`` holds one entry per world (None where nothing ended, a dict for dict
observations); the oracle read-outs; and the never-reset error names the method and the worlds.
"""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode

import navzoo  # noqa: F401  (registers the envs)
from navzoo.envs.nav2d import DynamicObstacleNavVectorEnv

STILL = np.tile([-1.0, 0.0], (3, 1))


def crash_world_0(venv):
    """Put an obstacle on world 0's robot: its next step is a collision."""
    e = venv.unwrapped.engine
    e.obstacle_pos[0, 0] = e.robot_pos[0]
    e.obstacle_vel[0, 0] = 0.0


def check_flags(info, success, collision, timeout):
    for key, want in (("is_success", success), ("collision", collision), ("timeout", timeout)):
        assert info[key].dtype == np.bool_, key
        np.testing.assert_array_equal(info[key], want, err_msg=key)


def test_next_step_flags_are_the_steps_own_and_false_while_resetting():
    venv = DynamicObstacleNavVectorEnv(num_envs=3, obstacle_motion="static", max_steps=50)
    venv.reset(seed=0)
    _, _, term, _, info = venv.step(STILL)
    check_flags(info, [False] * 3, [False] * 3, [False] * 3)
    crash_world_0(venv)
    _, _, term, _, info = venv.step(STILL)
    np.testing.assert_array_equal(term, [True, False, False])
    check_flags(info, [False] * 3, [True, False, False], [False] * 3)
    _, reward, term, trunc, info = venv.step(STILL)  # world 0 is reset now: nothing of it counts
    assert reward[0] == 0.0 and not term[0] and not trunc[0]
    check_flags(info, [False] * 3, [False] * 3, [False] * 3)


@pytest.mark.parametrize("observation_type", ["flat", "dict"])
def test_same_step_final_obs_and_fresh_infos(observation_type):
    venv = DynamicObstacleNavVectorEnv(num_envs=3, obstacle_motion="static", autoreset_mode=AutoresetMode.SAME_STEP,
                                       observation_type=observation_type)
    venv.reset(seed=1)
    _, _, _, _, info = venv.step(STILL)
    check_flags(info, [False] * 3, [False] * 3, [False] * 3)
    assert "final_obs" not in info
    crash_world_0(venv)
    obs, _, term, _, info = venv.step(STILL)
    np.testing.assert_array_equal(term, [True, False, False])
    check_flags(info, [False] * 3, [False] * 3, [False] * 3)  # the fresh infos after the reset
    assert info["final_info"]["collision"].tolist() == [True, False, False]
    final = info["final_obs"]
    assert final.shape == (3,) and final[1] is None and final[2] is None
    if observation_type == "dict":
        assert isinstance(final[0], dict) and set(final[0]) == {"scan", "goal", "velocity"}
        assert final[0]["scan"].shape == (180,)
    else:
        assert final[0].shape == (41,)
    np.testing.assert_array_equal(info["_final_obs"], [True, False, False])
    np.testing.assert_array_equal(info["_final_info"], [True, False, False])


def test_oracle_info_reads_the_engine_state():
    env = gym.make("DynamicObstacleNav-v0", oracle_info=True)
    _, info = env.reset(seed=2)
    env.step(np.array([1.0, 0.5], np.float32))
    _, _, _, _, info = env.step(np.array([1.0, 0.5], np.float32))
    e = env.unwrapped.engine
    np.testing.assert_array_equal(info["robot_velocity"], [e.v[0], e.w[0]])
    assert e.v[0] > 0 and e.w[0] > 0
    np.testing.assert_array_equal(info["robot_pose"], [*e.robot_pos[0], e.robot_theta[0]])
    np.testing.assert_array_equal(info["goal_position"], e.goal[0])
    assert info["obstacle_states"].shape == (8, 5)
    venv = DynamicObstacleNavVectorEnv(num_envs=2, oracle_info=True)
    _, infos = venv.reset(seed=2)
    assert infos["robot_velocity"].shape == (2, 2) and infos["goal_position"].shape == (2, 2)
    np.testing.assert_array_equal(infos["goal_position"], venv.engine.goal)


def test_stepping_before_every_world_was_reset_names_the_missing_worlds():
    venv = DynamicObstacleNavVectorEnv(num_envs=3)
    venv.reset(seed=0, options={"reset_mask": np.array([True, False, True])})
    message = ("DynamicObstacleNavVectorEnv: cannot call env.step() before calling env.reset() "
               "(worlds [1] were never reset)")
    with pytest.raises(ResetNeeded, match="^" + re.escape(message) + "$"):
        venv.step(STILL)
