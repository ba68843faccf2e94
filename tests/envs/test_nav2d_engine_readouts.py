"""The engine's per-step read-outs by hand: path length along a straight ramp-up, the time to contact
of an obstacle straight ahead at the robot's speed (any heading), and backend='numpy' working without
numba at all.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import navzoo  # noqa: F401  (registers the envs)

ID = "DynamicObstacleNav-v0"


def test_path_length_adds_up_the_distance_driven():
    env = gym.make(ID, num_obstacles=0)
    env.reset(seed=0)
    lengths = [env.step(np.array([1.0, 0.0], np.float32))[4]["path_length"] for _ in range(4)]
    # v ramps 0.2, 0.4, 0.5, 0.5 m/s (a_max dt = 0.2) for 0.1 s each
    np.testing.assert_allclose(lengths, [0.02, 0.06, 0.11, 0.16], atol=1e-12)


@pytest.mark.parametrize("heading", [0.6, -2.0])
def test_time_to_contact_of_an_obstacle_dead_ahead(heading):
    env = gym.make(ID, num_obstacles=1, obstacle_motion="static", obstacle_radius=(0.3, 0.3), laser_noise=0.0)
    env.reset(seed=0)
    e = env.unwrapped.engine
    e.robot_pos[0], e.robot_theta[0] = (5.0, 5.0), heading
    ahead = np.array([math.cos(heading), math.sin(heading)])
    e.obstacle_pos[0, 0] = e.robot_pos[0] + 3.0 * ahead
    for _ in range(3):
        _, _, term, _, info = env.step(np.array([1.0, 0.0], np.float32))
    assert not term and e.v[0] == pytest.approx(0.5)
    gap = np.linalg.norm(e.obstacle_pos[0, 0] - e.robot_pos[0]) - 0.5  # contact at 0.3 + 0.2
    assert info["min_obstacle_dist"] == pytest.approx(gap, abs=1e-12)
    assert info["min_ttc"] == pytest.approx(gap / 0.5, abs=1e-9)  # closing at the robot's speed


def test_the_numpy_backend_needs_no_numba(monkeypatch):
    from navzoo.core import raycast
    from navzoo.envs.nav2d import relations

    monkeypatch.setattr(raycast, "HAVE_NUMBA", False)
    monkeypatch.setattr(relations, "HAVE_NUMBA", False)
    env = gym.make(ID, backend="numpy")
    env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step(np.array([0.5, 0.2], np.float32))
    assert np.isfinite(obs).all()
    with pytest.raises(RuntimeError, match="needs the numba package"):
        gym.make(ID).reset(seed=0)


@pytest.mark.parametrize("corner", [(0.6, 0.6), (9.4, 0.6), (9.4, 9.4), (0.6, 9.4)])
def test_the_laser_sees_the_four_arena_walls(corner):
    from navzoo.core.raycast import box_segments, cast_rays_numpy

    env = gym.make(ID, num_obstacles=0, laser_noise=0.0)
    env.reset(seed=0)
    e = env.unwrapped.engine
    e.robot_pos[0], e.robot_theta[0] = corner, 0.3
    ranges = e._scan(slice(0, 1), np.zeros((1, e.cfg.n_beams)))
    walls = box_segments(np.array([[[0.0, 0.0, 10.0, 10.0]]]))  # the arena's outline
    expected = cast_rays_numpy(e.robot_pos[:1], e.robot_theta[:1], e.offsets, np.zeros((1, 0, 3)), walls, 3.5)
    np.testing.assert_allclose(ranges, expected, atol=1e-9)
    assert (expected < 1.0).sum() > 20  # both walls of the corner are within reach


def test_clearance_read_outs_are_float_arrays():
    from navzoo.envs.nav2d import DynamicObstacleNavVectorEnv

    venv = DynamicObstacleNavVectorEnv(num_envs=2, num_obstacles=0)
    _, infos = venv.reset(seed=0)
    for key in ("min_obstacle_dist", "min_ttc"):
        assert infos[key].dtype == np.float64 and np.isinf(infos[key]).all(), key
