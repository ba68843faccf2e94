"""DynamicObstacleNav's reward terms (Eq. 6/7) term by term, on the cases where a wrong condition shows.

R_dtg pays +dtg_reward only when the distance to the goal *decreased*; spinning in place leaves it
unchanged, so a spinning robot must not collect it (a ``<=`` or a dropped condition would pay it on
every step).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.reward import reward_terms

CFG = NavConfig()


def terms_of(dtg, prev_dtg, err=0.5, prev_err=0.5, v=0.3, cmd=(0.3, 0.0), prev_cmd=(0.3, 0.0), success=False,
             collision=False, cfg=CFG):
    a = lambda x: np.atleast_1d(np.asarray(x, dtype=float))  # noqa: E731
    t = reward_terms(cfg, a(dtg), a(prev_dtg), a(err), a(prev_err), a(v), np.asarray([cmd], float),
                     np.asarray([prev_cmd], float), np.atleast_1d(success), np.atleast_1d(collision))
    return {k: float(v[0]) for k, v in t.items()}


def test_dtg_term_pays_only_a_strict_decrease():
    assert terms_of(4.0, 4.1)["dtg"] == CFG.dtg_reward
    assert terms_of(4.0, 4.0)["dtg"] == 0.0  # unchanged (spinning in place)
    assert terms_of(4.1, 4.0)["dtg"] == 0.0
    assert terms_of(4.0, 4.1, cfg=NavConfig(dtg_reward=2.5))["dtg"] == 2.5


def test_each_term_hand_computed():
    t = terms_of(3.0, 3.2, err=0.3, prev_err=0.4, v=0.02, cmd=(0.02, 1.5), prev_cmd=(0.5, 0.0), success=True)
    assert t["goal"] == 200.0 and t["collision"] == 0.0
    assert t["htg"] == 1.0 and t["action"] == -1.0 and t["time"] == -2.0
    assert t["smooth"] == pytest.approx(-0.5 * np.hypot((0.02 - 0.5) / 0.5, 1.5 / 1.5))
    t = terms_of(3.0, 3.0, err=-0.1, prev_err=-0.05, v=0.05, collision=True)
    assert t["collision"] == -200.0 and t["goal"] == 0.0
    assert t["htg"] == 1.0  # within the 10-degree cone although it grew
    assert t["action"] == 0.0  # v = spin_speed is not spinning
    assert terms_of(3.0, 3.0, err=0.3, prev_err=0.2)["htg"] == 0.0


def spin(env, v_action, steps=40, seed=1):
    """Spin with w = w_max and the given normalised linear action; the per-step terms of the engine."""
    env.reset(seed=seed)
    u = env.unwrapped
    out = []
    for _ in range(steps):
        _, _, _, terms = u.engine.step(np.array([[v_action, 1.0]]), (u.np_random,))
        out.append({k: float(v[0]) for k, v in terms.items()})
    return out


def test_spinning_in_place_earns_no_distance_reward():
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=0)
    terms = spin(env, -1.0)  # v = 0 exactly
    assert env.unwrapped.engine.v[0] == 0.0
    assert sum(t["dtg"] for t in terms) == 0.0
    assert all(t["action"] == -CFG.action_penalty for t in terms)  # and it is penalised as spinning
    # the env's reward is the sum of the same terms: no hidden distance pay either
    env.reset(seed=1)
    rewards = [env.step(np.array([-1.0, 1.0], np.float32))[1] for _ in range(40)]
    np.testing.assert_allclose(rewards, [sum(t.values()) for t in terms], rtol=0, atol=1e-9)
    env.close()


SPIN_LOOPHOLE = (
    "real loophole in navzoo/envs/nav2d/reward.py: R_dtg pays every step on which the distance shrank, also when "
    "v < spin_speed, where R_action already counts the robot as spinning in place; circling on the spot at 4 cm/s "
    "collects +1 on about half the steps (21 of 40). A fix (condition R_dtg on v >= spin_speed) changes the reward, "
    "so it needs a DynamicObstacleNav version bump; left to the env owner"
)


@pytest.mark.xfail(strict=True, reason=SPIN_LOOPHOLE)
def test_a_robot_counted_as_spinning_earns_no_distance_reward():
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=0)
    v = 0.04  # below spin_speed = 0.05 m/s: R_action counts this as spinning in place
    terms = spin(env, -1.0 + 2.0 * v / CFG.v_max)
    assert env.unwrapped.engine.v[0] == pytest.approx(v)
    assert all(t["action"] == -CFG.action_penalty for t in terms)
    assert sum(t["dtg"] for t in terms) == 0.0
