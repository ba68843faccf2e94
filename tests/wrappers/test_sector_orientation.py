"""Sector passabilities are ordered right to left: sector 0 is the robot's right (-y), sector S-1 its left (+y).

The robot frame has x ahead and y to the left, angles counter-clockwise. Every test here puts an
obstacle on one side only, so a left/right mirror of the sectors (of their angles, of the
wrapper's features or of the heading reward's sector index) fails them; the symmetric cases of
the older tests (an obstacle dead ahead) cannot tell.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.estimators.risk import PassabilityParams, SectorPassability
from navzoo.wrappers.passability import Passability
from navzoo.wrappers.perception import ObstacleView

S = 5


def one_disc(angle, dist=0.7, radius=0.25):
    pos = np.array([[[dist * np.cos(angle), dist * np.sin(angle)]]])
    return pos, np.zeros((1, 1, 2)), np.full((1, 1), radius), np.ones((1, 1), bool)


def test_sector_angles_run_from_right_to_left():
    sp = SectorPassability(PassabilityParams(num_sectors=S))
    np.testing.assert_allclose(sp.sector_angles, np.radians([-72, -36, 0, 36, 72]), atol=1e-12)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_an_obstacle_on_the_left_blocks_the_last_sectors_only(backend):
    sp = SectorPassability(PassabilityParams(num_sectors=S), backend=backend)
    left = sp(*one_disc(np.radians(72)))[0]
    right = sp(*one_disc(np.radians(-72)))[0]
    assert left[4] < 0.8 and left[0] == 1.0 and left[1] == 1.0
    assert right[0] < 0.8 and right[4] == 1.0 and right[3] == 1.0
    np.testing.assert_allclose(left, right[::-1], atol=1e-12)  # mirror images of each other


def test_laser_returns_on_the_left_block_the_left_sector():
    sp = SectorPassability(PassabilityParams(num_sectors=S))
    # a short wall of returns 0.6 m away on the robot's left (+y), across the 72-degree corridor
    d = np.array([np.cos(np.radians(72)), np.sin(np.radians(72))])
    n = np.array([-d[1], d[0]])
    pts = (0.6 * d + np.linspace(-0.3, 0.3, 25)[:, None] * n)[None]
    none = np.zeros((1, 0, 2))
    pas = sp(none, none, np.zeros((1, 0)), np.zeros((1, 0), bool), scan_points=pts)[0]
    assert pas[4] < 1.0 and pas[0] == 1.0


def _env_with_obstacle_on_the_left(**kwargs):
    env = Passability(gym.make("DynamicObstacleNav-v0", num_obstacles=1, obstacle_motion="static"), mode="oracle",
                      **kwargs)
    env.reset(seed=0)
    e = env.unwrapped.engine
    th = e.robot_theta[0]
    e.obstacle_pos[0, 0] = e.robot_pos[0] + 0.75 * np.array([-np.sin(th), np.cos(th)])  # 0.75 m to the left
    e.obstacle_vel[0, 0] = 0.0
    return env, e


def test_wrapper_features_put_an_obstacle_on_the_left_in_the_last_sector():
    env, _ = _env_with_obstacle_on_the_left()
    obs, _, term, trunc, info = env.step(np.array([-1.0, 0.0], np.float32))  # stand still
    assert not (term or trunc)
    view = env.perception.latest
    assert view.valid[0, 0] and view.rel_pos[0, 0, 1] == pytest.approx(0.75, abs=1e-9)  # +y: the left
    pas = np.asarray(info["passability"]).reshape(-1)
    assert pas[4] < 0.8 and pas[0] == 1.0
    np.testing.assert_allclose(obs[-S:], pas, atol=1e-6)  # appended in the same order
    env.close()


@pytest.mark.parametrize("turn, sector", [(1.0, S - 1), (-1.0, 0)])
def test_heading_reward_reads_the_sector_of_the_turn(turn, sector):
    # turning left (w > 0) heads into the left sectors: the reward must read the left sector's passability
    env, e = _env_with_obstacle_on_the_left(heading_reward=1.0)
    sp = env.grid
    rel_pos, vel, radius, valid = one_disc(np.radians(72))
    view = ObstacleView(rel_pos, vel, radius, valid, np.zeros((1, 0, 2)), np.zeros(1))
    e.w[:] = turn * e.cfg.w_max
    env._prev_dtg = e.dtg + 0.1  # this step made progress
    pas, info, reward = env.compute(view)
    expected = sp(rel_pos, vel, radius, valid)[0]
    assert expected[S - 1] < 0.8 and expected[0] == 1.0
    assert reward[0] == pytest.approx(expected[sector])
    env.close()
