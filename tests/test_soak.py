"""Long-run reliability (slow; run with ``pytest -m slow``): 10^5 random steps, no NaN, no leak."""

from __future__ import annotations

import resource

import gymnasium as gym
import numpy as np
import pytest

from .conftest import random_actions


def rss_mb() -> float:
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.mark.slow
def test_hundred_thousand_random_steps_without_nan_or_leak():
    env = gym.make("DynamicObstacleNav-v0", obstacle_motion="social_force", num_static_boxes=2, num_poles=4)
    obs, _ = env.reset(seed=0)
    actions = random_actions(100_000, seed=7)
    baseline = None
    for k, a in enumerate(actions):
        obs, reward, terminated, truncated, _ = env.step(a)
        assert np.isfinite(obs).all() and np.isfinite(reward)
        if terminated or truncated:
            obs, _ = env.reset()
        if k == 10_000:
            baseline = rss_mb()
    assert rss_mb() - baseline < 20.0  # MB: steady state, no per-step growth
    assert rss_mb() < 300.0
