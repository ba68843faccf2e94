"""SameStepAutoreset when only some worlds end: the others keep their episode, observation and infos;
the ended ones restart at once with the terminal step in ``final_obs`` / ``final_info``; and info
keys that only the step reports (or whose masks differ) pass through untouched.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import navzoo  # noqa: F401  (registers the envs)
from navzoo.wrappers import SameStepAutoreset

ID = "DynamicObstacleNav-v0"
STILL = np.tile([-1.0, 0.0], (2, 1)).astype(np.float32)


def test_only_the_worlds_that_ended_restart():
    inner = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", max_steps=3)
    venv = SameStepAutoreset(inner)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    venv.reset(seed=0)
    venv.step(STILL)
    venv.reset(options={"reset_mask": np.array([False, True])})  # world 1 starts over: the two are out of step
    venv.step(STILL)
    engine = inner.unwrapped.engine
    pose1 = engine.robot_pos[1].copy()
    obs, _, term, trunc, info = venv.step(STILL)  # world 0's third step: it times out, world 1 goes on
    np.testing.assert_array_equal(trunc, [True, False])
    np.testing.assert_array_equal(info["_final_obs"], [True, False])
    np.testing.assert_array_equal(info["_final_info"], [True, False])
    assert info["final_obs"][1] is None and info["final_obs"][0].shape == (41,)
    assert info["final_info"]["timeout"][0] and info["final_info"]["time"][0] == pytest.approx(0.3)
    np.testing.assert_allclose(info["time"], [0.0, 0.2])  # world 0 restarted, world 1 keeps its clock
    np.testing.assert_array_equal(engine.robot_pos[1], pose1)  # standing still, and not respawned
    fresh = inner.unwrapped.engine.observation("flat")
    np.testing.assert_array_equal(obs, fresh)  # world 0: its new first observation; world 1: its current one
    assert engine.steps.tolist() == [0, 2]


class Scripted(VectorEnv):
    """Two worlds; world 0 ends at every step. The step reports a key the reset does not, and its own mask."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self):
        self.num_envs = 2
        self.single_observation_space = gym.spaces.Box(-10, 10, (1,))
        self.single_action_space = gym.spaces.Box(-1, 1, (1,))
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, 2)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, 2)
        self.t = np.zeros(2)
        self.masks = []

    def reset(self, *, seed=None, options=None):
        mask = np.ones(2, bool) if not options else np.asarray(options["reset_mask"])
        self.masks.append(mask)
        self.t[mask] = 0.0
        return self.t[:, None].copy(), {"t": self.t.copy(), "_t": np.array([False, True])}

    def step(self, actions):
        self.t += 1.0
        infos = {"t": self.t.copy(), "_t": np.array([True, False]), "cost": np.array([0.5, 0.25]),
                 "_cost": np.array([True, True])}
        return self.t[:, None].copy(), np.zeros(2), np.array([True, False]), np.zeros(2, bool), infos


def test_step_only_info_keys_and_their_masks_pass_through():
    venv = SameStepAutoreset(Scripted())
    venv.reset()
    obs, _, _, _, info = venv.step(np.zeros((2, 1)))
    np.testing.assert_array_equal(venv.env.masks[-1], [True, False])  # only world 0 was reset
    np.testing.assert_array_equal(obs[:, 0], [0.0, 1.0])
    np.testing.assert_array_equal(info["t"], [0.0, 1.0])  # the restarted world's info comes from its reset
    np.testing.assert_array_equal(info["cost"], [0.5, 0.25])  # reported by the step only: kept as is
    np.testing.assert_array_equal(info["_t"], [True, False])  # masks are the step's
    np.testing.assert_array_equal(info["final_info"]["t"], [1.0, 1.0])


def test_a_same_step_env_is_refused():
    with pytest.raises(ValueError, match=r"^SameStepAutoreset wraps a vector env with NextStep autoreset$"):
        SameStepAutoreset(gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point",
                                       autoreset_mode=AutoresetMode.SAME_STEP))
