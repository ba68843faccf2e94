"""Laser layout, sector pooling, observation layout and the evaluation policy specs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.lidar import beam_offsets, pool_sectors
from navzoo.envs.nav2d.spaces import observation_layout, observation_space
from navzoo.zoo.policies import make_policy


def test_beam_layout_is_counter_clockwise_from_behind():
    off = beam_offsets(180)
    assert off[0] == pytest.approx(-np.pi + np.pi / 180) and np.all(np.diff(off) > 0)
    assert off[89] < 0 < off[90] and off[90] == pytest.approx(-off[89])  # front between the middle beams


def test_pool_sectors_is_a_min_over_contiguous_beams():
    ranges = np.random.default_rng(0).uniform(0, 3.5, (3, 180))
    np.testing.assert_array_equal(pool_sectors(ranges, 36), ranges.reshape(3, 36, 5).min(-1))
    np.testing.assert_array_equal(pool_sectors(ranges, 180), ranges)


def test_layout_covers_the_flat_observation():
    cfg = NavConfig(num_sectors=18)
    layout = observation_layout(cfg)
    covered = sorted(i for s in layout.values() for i in range(s.start, s.stop))
    assert covered == list(range(observation_space(cfg).shape[0])) and len(covered) == 23


def test_policy_specs():
    env = gym.make("DynamicObstacleNav-v0")
    with pytest.raises(ValueError, match="unknown agent kind 'ppo'"):
        make_policy({"kind": "ppo"}, env)
    a = make_policy({"kind": "random", "seed": 3}, env)
    b = make_policy({"kind": "random", "seed": 3}, env)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(a.predict(obs)[0], b.predict(obs)[0])
    assert make_policy({"kind": "go_to_goal"}, env).predict(obs)[0].shape == (2,)
