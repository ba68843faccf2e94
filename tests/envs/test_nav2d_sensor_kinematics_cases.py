"""Hand-computed cases of the action mapping, the acceleration limits when slowing down and
reversing, the laser's noise clipping, the flat and dict observation spaces' bounds, and the
observation's normalisation (spaces.py's table), each on one constructed world.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)
from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.lidar import beam_offsets, noisy_scan, pool_sectors
from navzoo.envs.nav2d.robot import action_to_twist, limit_twist
from navzoo.envs.nav2d.spaces import observation_layout, observation_space


def test_actions_map_linearly_onto_the_speed_ranges():
    a = np.array([[-1.0, -1.0], [0.0, 0.5], [1.0, 1.0], [0.5, -0.2]])
    v, w = action_to_twist(a, -0.3, 0.5, 1.5)
    np.testing.assert_allclose(v, [-0.3, 0.1, 0.5, 0.3])
    np.testing.assert_allclose(w, [-1.5, 0.75, 1.5, -0.3])


def test_the_limits_hold_when_braking_and_reversing():
    v, w = limit_twist(np.array([0.5, 0.1]), np.array([1.5, -0.2]), np.array([0.0, -0.3]),
                       np.array([-1.5, 0.0]), a_max=2.0, alpha_max=6.0, dt=0.1)
    np.testing.assert_allclose(v, [0.3, -0.1])  # at most 0.2 m/s less
    np.testing.assert_allclose(w, [0.9, 0.0])  # at most 0.6 rad/s less; a small change is taken whole


def test_noisy_ranges_are_clipped_to_the_range_and_misses_stay_exact():
    cfg = NavConfig(laser_noise=1.0, backend="numpy")
    offsets = beam_offsets(8)
    pos, theta = np.array([[1.0, 5.0]]), np.zeros(1)
    discs, segs = np.zeros((1, 0, 3)), np.array([[[0.0, 0.0, 0.0, 10.0]]])  # the wall x = 0 only
    clean = noisy_scan(pos, theta, offsets, discs, segs, np.zeros((1, 8)), cfg)
    for noise in (np.full((1, 8), 10.0), np.full((1, 8), -10.0), np.linspace(-2, 2, 8)[None]):
        r = noisy_scan(pos, theta, offsets, discs, segs, noise, cfg)
        hits = clean < cfg.laser_range
        assert hits.any() and (~hits).any()
        np.testing.assert_array_equal(r[~hits], cfg.laser_range)  # a miss reads exactly the range
        np.testing.assert_allclose(r[hits], np.clip(clean[hits] + noise[hits], 0.0, cfg.laser_range))
    quiet = NavConfig(laser_noise=0.0, backend="numpy")
    np.testing.assert_array_equal(noisy_scan(pos, theta, offsets, discs, segs, np.full((1, 8), 5.0), quiet), clean)


def test_one_beam_per_sector_pools_to_the_beams_themselves():
    ranges = np.arange(12.0).reshape(2, 6)
    out = pool_sectors(ranges, 6)
    np.testing.assert_array_equal(out, ranges)
    assert out is not ranges and not np.shares_memory(out, ranges)
    np.testing.assert_array_equal(pool_sectors(ranges, 2), [[0.0, 3.0], [6.0, 9.0]])


def test_space_bounds_follow_the_table():
    flat = observation_space(NavConfig(num_sectors=4, n_beams=8))
    np.testing.assert_array_equal(flat.low, [0, 0, 0, 0, 0, -1, -1, -1, -1])
    np.testing.assert_array_equal(flat.high, [1, 1, 1, 1, 1, 1, 1, 1, 1])
    assert flat.dtype == np.float32
    d = observation_space(NavConfig(observation_type="dict", n_beams=8, num_sectors=4))
    assert d["scan"].shape == (8,) and d["scan"].low.min() == 0 and d["scan"].high.max() == 1
    np.testing.assert_array_equal(d["goal"].low, [0, -1, -1])
    np.testing.assert_array_equal(d["velocity"].low, [-1, -1])
    layout = observation_layout(NavConfig(num_sectors=4, n_beams=8))
    assert layout == {"sectors": slice(0, 4), "goal_distance": slice(4, 5), "heading": slice(5, 7),
                      "velocity": slice(7, 9)}


def test_the_observation_normalises_each_entry():
    env = gym.make("DynamicObstacleNav-v0", num_obstacles=0, laser_noise=0.0, v_min=-0.5)
    env.reset(seed=4)
    e = env.unwrapped.engine
    obs, *_ = env.step(np.array([-1.0, -1.0], np.float32))  # full reverse, full right turn
    cfg = e.cfg
    np.testing.assert_allclose(obs[:36], pool_sectors(e.ranges / cfg.laser_range, 36)[0], atol=1e-7)
    assert obs[36] == pytest.approx(e.dtg[0] / (np.sqrt(2.0) * cfg.arena_size), abs=1e-7)
    assert obs[37] == pytest.approx(np.sin(e.heading_err[0]), abs=1e-7)
    assert obs[38] == pytest.approx(np.cos(e.heading_err[0]), abs=1e-7)
    assert obs[39] == pytest.approx(e.v[0] / cfg.v_max, abs=1e-7) and obs[39] < 0
    assert obs[40] == pytest.approx(e.w[0] / cfg.w_max, abs=1e-7) and obs[40] < 0
    d = gym.make("DynamicObstacleNav-v0", num_obstacles=0, observation_type="dict")
    dobs, _ = d.reset(seed=4)
    assert dobs["scan"].shape == (180,) and dobs["goal"].shape == (3,) and dobs["velocity"].shape == (2,)
    np.testing.assert_array_equal(dobs["velocity"], [0.0, 0.0])
    assert dobs["goal"][0] == pytest.approx(d.unwrapped.engine.dtg[0] / (np.sqrt(2.0) * 10.0), abs=1e-7)


def test_driving_straight_raises_no_warning():
    import warnings

    from navzoo.envs.nav2d.robot import integrate_unicycle

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pos, theta = integrate_unicycle(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([0.3, -1.0]),
                                        np.array([0.5, 0.2]), np.array([0.0, 0.0]), 0.1)
    np.testing.assert_allclose(pos, [[1.0 + 0.05 * np.cos(0.3), 2.0 + 0.05 * np.sin(0.3)],
                                     [3.0 + 0.02 * np.cos(-1.0), 4.0 + 0.02 * np.sin(-1.0)]])
