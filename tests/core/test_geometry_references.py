"""core.geometry against independent references: dense sampling of the motion, hand-solved cases.

The older tests (test_geometry.py) move along the x axis only; here velocities and segments are
oblique, contact times fall below one second, and degenerate inputs (a touching or grazing obstacle,
a zero or underflowing motion, a point inside a box) must be answered without a RuntimeWarning.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from navzoo.core.geometry import point_box_distance, segment_min_distance, time_to_contact


def first_contact_by_sampling(p, u, r, t_max=20.0, n=200_001):
    """Smallest sampled t with |p + u t| <= r (inf if none up to t_max)."""
    t = np.linspace(0.0, t_max, n)
    d = np.hypot(p[0] + u[0] * t, p[1] + u[1] * t)
    inside = np.flatnonzero(d <= r)
    return t[inside[0]] if len(inside) else np.inf


def test_time_to_contact_matches_dense_sampling_for_oblique_motion():
    rng = np.random.default_rng(11)
    p = rng.uniform(-4, 4, (40, 2))
    u = -(p + rng.uniform(-1.5, 1.5, (40, 2))) * rng.uniform(0.2, 1.0, (40, 1))  # roughly toward the origin
    r = rng.uniform(0.3, 1.0, 40)
    p = p[np.hypot(*p.T) > r + 0.05]  # start outside contact
    u, r = u[: len(p)], r[: len(p)]
    got = time_to_contact(p, u, r)
    hits = 0
    for k in range(len(p)):
        ref = first_contact_by_sampling(p[k], u[k], r[k])
        if np.isinf(ref):
            assert np.isinf(got[k]) or got[k] > 20.0 - 1e-3, k
        else:
            hits += 1
            assert got[k] == pytest.approx(ref, abs=2e-4), k
            assert np.hypot(*(p[k] + u[k] * got[k])) == pytest.approx(r[k], abs=1e-9)
    assert hits >= 5 and hits < len(p)  # both outcomes occur


def test_time_to_contact_hand_cases_below_one_second_and_at_the_boundary():
    # 1.2 m apart, contact at 1 m, closing at 0.4 m/s: t = 0.2 / 0.4
    assert time_to_contact(np.array([1.2, 0.0]), np.array([-0.4, 0.0]), 1.0) == pytest.approx(0.5)
    # grazing: offset 1 m with contact distance 1 m touches once, at x = 0, after 3 s
    assert time_to_contact(np.array([3.0, 1.0]), np.array([-1.0, 0.0]), 1.0) == pytest.approx(3.0)
    # touching (|p| = R) counts as in contact even when moving apart
    assert time_to_contact(np.array([1.0, 0.0]), np.array([1.0, 0.0]), 1.0) == 0.0
    assert time_to_contact(np.array([0.6, 0.8]), np.array([0.0, 0.0]), 1.0) == 0.0


def closest_by_sampling(p0, p1, n=100_001):
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.hypot(*(p0 + s * (p1 - p0)).T).min()


def test_segment_min_distance_matches_dense_sampling():
    rng = np.random.default_rng(13)
    p0 = rng.uniform(-2, 2, (60, 2))
    p1 = p0 + rng.uniform(-1.5, 1.5, (60, 2))  # many motions shorter than 1 m
    got = segment_min_distance(p0, p1)
    for k in range(60):
        assert got[k] == pytest.approx(closest_by_sampling(p0[k], p1[k]), abs=1e-4), k
    assert (got <= np.minimum(np.hypot(*p0.T), np.hypot(*p1.T)) + 1e-12).all()


def test_segment_that_stops_short_of_the_closest_point_reads_its_end():
    # moving from 3 m to 2 m toward the origin: the end point is the closest
    assert segment_min_distance(np.array([3.0, 0.0]), np.array([2.0, 0.0])) == pytest.approx(2.0)
    assert segment_min_distance(np.array([0.0, -3.0]), np.array([0.6, -2.2])) == pytest.approx(np.hypot(0.6, 2.2))
    # a short pass (0.6 m long) 0.1 m beside the origin
    assert segment_min_distance(np.array([-0.3, 0.1]), np.array([0.3, 0.1])) == pytest.approx(0.1)


def test_point_box_distance_batched_and_normals_are_unit():
    boxes = np.array([[1.0, 1.0, 2.0, 3.0], [-3.0, -1.0, -2.0, 0.0]])
    points = np.array([[0.0, 2.0], [4.0, 2.0], [1.5, -2.0], [-1.0, 1.0], [1.5, 2.5]])
    dist, normal = point_box_distance(points, boxes)
    assert dist.shape == (5, 2) and normal.shape == (5, 2, 2)
    expected = np.array([[1.0, np.hypot(2.0, 2.0)], [2.0, np.hypot(6.0, 2.0)], [3.0, np.hypot(3.5, 1.0)],
                         [np.hypot(2.0, 0.0), np.hypot(1.0, 1.0)], [0.0, np.hypot(3.5, 2.5)]])
    np.testing.assert_allclose(dist, expected, atol=1e-12)
    norms = np.linalg.norm(normal, axis=-1)
    np.testing.assert_allclose(norms[dist > 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(normal[1, 0], [1.0, 0.0])  # 2 m right of box 0
    np.testing.assert_allclose(normal[3, 1], [1.0, 1.0] / np.sqrt(2.0))  # off box 1's top-right corner
    assert not normal[4, 0].any()  # inside


def test_degenerate_inputs_raise_no_warning():
    tiny = 1e-170  # squares underflow to 0: a motion too small to square
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert time_to_contact(np.array([3.0, 0.0]), np.array([0.0, 0.0]), 1.0) == np.inf  # still
        assert time_to_contact(np.array([3.0, 0.0]), np.array([tiny, 0.0]), 1.0) == np.inf
        assert time_to_contact(np.array([3.0, 0.0]), np.array([3.0, 0.0]), 1.0) == np.inf  # receding
        assert segment_min_distance(np.array([0.3, 0.4]), np.array([0.3, 0.4])) == pytest.approx(0.5)
        p0, p1 = np.array([1e-150, 0.0]), np.array([1e-150 + 1e-163, 0.0])
        d = segment_min_distance(p0, p1)
        assert d <= min(np.hypot(*p0), np.hypot(*p1))  # the closest approach is never beyond the start
        dist, normal = point_box_distance(np.array([[1.5, 2.0], [-tiny, 2.0]]), np.array([[0.0, 1.0, 2.0, 3.0]]))
        assert (dist == 0.0).all() and not normal[0].any()  # inside, and a hair outside


def test_an_obstacle_at_the_contact_distance_closing_in_is_in_contact_now():
    rng = np.random.default_rng(17)
    # contact distance = the current distance (to a rounding error either way): the time to contact is 0
    p = rng.uniform(-2, 2, (2000, 2))
    u = -p * rng.uniform(0.1, 2.0, (2000, 1)) + rng.uniform(-0.5, 0.5, (2000, 2))
    closing = (p * u).sum(-1) < 0
    p, u = p[closing], u[closing]
    assert len(p) > 1000
    t = time_to_contact(p, u, np.hypot(p[:, 0], p[:, 1]))
    assert np.all(t <= 1e-12), t.max()
