"""Robot-obstacle relations by hand, on both backends: no obstacles in any batch size, a single
obstacle, contact exactly at the contact distance (not a collision: contact means closer than it),
and batches with fewer worlds than obstacles (and more), so a swapped axis shows.
"""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.raycast import HAVE_NUMBA
from navzoo.envs.nav2d.relations import relations

BACKENDS = ["numpy"] + (["numba"] if HAVE_NUMBA else [])


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("b", [1, 3])
def test_no_obstacles_means_no_hit_and_infinite_clearance(backend, b):
    empty = np.zeros((b, 0, 2))
    hit, gap, ttc = relations(empty, empty, empty, np.zeros((b, 0)), backend)
    assert hit.shape == gap.shape == ttc.shape == (b,)
    assert hit.dtype == np.bool_ and not hit.any()
    assert gap.dtype == ttc.dtype == np.float64 and np.isinf(gap).all() and np.isinf(ttc).all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_obstacle_hand_computed(backend):
    # world 0: passes 0.1 m from the robot (contact 0.5): a hit; gap at the end 1 - 0.5; closing at 2 m/s
    # world 1: stays 2 m away, receding
    start = np.array([[[-1.0, 0.1]], [[2.0, 0.0]]])
    end = np.array([[[1.0, 0.1]], [[2.5, 0.0]]])
    vel = np.array([[[-2.0, 0.0]], [[1.0, 0.0]]])
    contact = np.full((2, 1), 0.5)
    hit, gap, ttc = relations(start, end, vel, contact, backend)
    np.testing.assert_array_equal(hit, [True, False])
    np.testing.assert_allclose(gap, [np.hypot(1.0, 0.1) - 0.5, 2.0], atol=1e-12)
    t0 = (1.0 - np.sqrt(0.25 - 0.01)) / 2.0  # |(1 - 2t, 0.1)| = 0.5
    np.testing.assert_allclose(ttc, [t0, np.inf], atol=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_touching_at_exactly_the_contact_distance_is_not_a_collision(backend):
    start = np.array([[[-1.0, 0.5]]])
    end = np.array([[[1.0, 0.5]]])  # closest approach 0.5 = the contact distance
    hit, gap, _ = relations(start, end, np.zeros((1, 1, 2)), np.full((1, 1), 0.5), backend)
    assert not hit[0] and gap[0] == pytest.approx(np.hypot(1.0, 0.5) - 0.5)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("b, m", [(2, 5), (5, 2)])
def test_each_world_reduces_over_its_own_obstacles(backend, b, m):
    rng = np.random.default_rng(b * 10 + m)
    start = rng.uniform(-3, 3, (b, m, 2))
    end = start + rng.uniform(-0.5, 0.5, (b, m, 2))
    vel = -start * rng.uniform(0.1, 1.0, (b, m, 1))
    contact = rng.uniform(0.3, 0.6, (b, m))
    hit, gap, ttc = relations(start, end, vel, contact, backend)
    assert hit.shape == gap.shape == ttc.shape == (b,)
    for i in range(b):
        one = relations(start[i:i + 1], end[i:i + 1], vel[i:i + 1], contact[i:i + 1], backend)
        assert hit[i] == one[0][0] and gap[i] == one[1][0] and ttc[i] == one[2][0]
        np.testing.assert_allclose(gap[i], (np.hypot(*end[i].T) - contact[i]).min(), atol=1e-12)
