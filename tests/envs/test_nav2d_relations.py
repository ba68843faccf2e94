"""The fused robot-obstacle relations kernel against its numpy reference, and backend parity."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.envs.nav2d.relations import relations, relations_numpy

from ..conftest import random_actions

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")


def test_numba_relations_match_numpy():
    rng = np.random.default_rng(0)
    b, m = 32, 9
    start = rng.uniform(-3, 3, (b, m, 2))
    end = start + rng.uniform(-0.6, 0.6, (b, m, 2))
    vel = rng.uniform(-2, 2, (b, m, 2))
    contact = rng.uniform(0.3, 0.6, (b, m))
    ref = relations_numpy(start, end, vel, contact)
    fast = relations(start, end, vel, contact, "numba")
    np.testing.assert_array_equal(fast[0], ref[0])
    np.testing.assert_allclose(fast[1], ref[1], atol=1e-12)
    np.testing.assert_allclose(fast[2], ref[2], atol=1e-9)
    assert ref[0].any() and not ref[0].all() and np.isinf(ref[2]).any() and np.isfinite(ref[2]).any()


def test_relations_without_obstacles_and_bad_backend():
    empty = np.zeros((2, 0, 2))
    hit, gap, ttc = relations(empty, empty, empty, np.zeros((2, 0)), "numba")
    assert not hit.any() and np.isinf(gap).all() and np.isinf(ttc).all()
    with pytest.raises(ValueError, match="backend"):
        relations(empty, empty, empty, np.zeros((2, 0)), "fortran")


def test_numpy_backend_env_follows_numba_env():
    a = gym.make("DynamicObstacleNav-v0", backend="numba", num_static_boxes=2, num_poles=2)
    b = gym.make("DynamicObstacleNav-v0", backend="numpy", num_static_boxes=2, num_poles=2)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    np.testing.assert_allclose(oa, ob, atol=1e-6)
    for act in random_actions(300, seed=2):
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_allclose(ra[0], rb[0], atol=1e-6)
        assert ra[1:4] == pytest.approx(rb[1:4]) and ra[4]["min_ttc"] == pytest.approx(rb[4]["min_ttc"])
        if ra[2] or ra[3]:
            oa, ob = a.reset()[0], b.reset()[0]
