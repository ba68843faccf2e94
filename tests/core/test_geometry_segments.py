"""core.geometry point-to-segment distances against independent references.

References: a scalar closed form written differently (endpoint distances, or the perpendicular
distance |e x w| / |e| when the foot falls inside the segment) and dense sampling of each
segment. shapely is not installed here, so it is not used.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from navzoo.core.geometry import min_point_segment_distance, point_segment_distance


def closed_form(p, s):
    """Distance from point p to segment s by cases (no clipping of a parameter)."""
    ax, ay, bx, by = s
    ex, ey = bx - ax, by - ay
    da, db = math.hypot(p[0] - ax, p[1] - ay), math.hypot(p[0] - bx, p[1] - by)
    length = math.hypot(ex, ey)
    if length == 0.0:
        return da
    along = ((p[0] - ax) * ex + (p[1] - ay) * ey) / length
    if along <= 0.0 or along >= length:
        return min(da, db)
    return abs(ex * (p[1] - ay) - ey * (p[0] - ax)) / length


def sampled(p, s, n=20_001):
    u = np.linspace(0.0, 1.0, n)
    x = s[0] + u * (s[2] - s[0])
    y = s[1] + u * (s[3] - s[1])
    return np.hypot(x - p[0], y - p[1]).min()


def test_hand_cases():
    seg = np.array([[-1.0, 0.0, 1.0, 0.0]])
    pts = np.array([[0.0, 1.0], [3.0, 0.0], [-2.0, -1.0], [0.5, 0.0], [1.0, 0.0]])
    got = point_segment_distance(pts, seg)[:, 0]
    np.testing.assert_allclose(got, [1.0, 2.0, math.sqrt(2.0), 0.0, 0.0], atol=1e-15)
    # oblique: the segment (0, 0)-(2, 2) and the point (2, 0) meet at (1, 1), sqrt 2 away
    assert point_segment_distance(np.array([2.0, 0.0]), np.array([[0.0, 0.0, 2.0, 2.0]]))[0] == pytest.approx(
        math.sqrt(2.0)
    )


def test_random_cases_match_closed_form_and_sampling():
    rng = np.random.default_rng(5)
    pts = rng.uniform(-3, 3, (60, 2))
    segs = rng.uniform(-2, 2, (25, 4))
    got = point_segment_distance(pts, segs)
    assert got.shape == (60, 25)
    ref = np.array([[closed_form(p, s) for s in segs] for p in pts])
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)
    for k in range(0, 60, 6):  # dense sampling: within the sampling step of the true value
        for m in range(0, 25, 5):
            step = math.hypot(segs[m, 2] - segs[m, 0], segs[m, 3] - segs[m, 1]) / 20_000
            s = sampled(pts[k], segs[m])
            assert got[k, m] <= s + 1e-12
            assert s - got[k, m] <= step


def test_zero_length_segments_are_points_without_warnings():
    segs = np.array([[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1e-300, 0.0]])
    pts = np.array([[4.0, 5.0], [0.0, 0.0], [-3.0, 4.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = point_segment_distance(pts, segs)
        mins = min_point_segment_distance(pts, segs)
    np.testing.assert_allclose(got[:, 0], [5.0, math.sqrt(2.0), math.hypot(4.0, 3.0)])
    np.testing.assert_allclose(got[:, 1], [math.hypot(4, 5), 0.0, 5.0])
    np.testing.assert_allclose(got[:, 2], got[:, 1], atol=1e-12)
    np.testing.assert_allclose(mins, got.min(axis=1))


def test_broadcasting_over_leading_axes_and_empty_segment_sets():
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 5, (3, 4, 2))
    segs = rng.uniform(0, 5, (7, 4))
    got = point_segment_distance(pts, segs)
    assert got.shape == (3, 4, 7)
    np.testing.assert_allclose(got.reshape(12, 7), point_segment_distance(pts.reshape(12, 2), segs))
    assert point_segment_distance(np.array([1.0, 2.0]), segs).shape == (7,)
    assert point_segment_distance(pts, np.zeros((0, 4))).shape == (3, 4, 0)
    mins = min_point_segment_distance(pts, np.zeros((0, 4)))
    assert mins.shape == (3, 4) and np.isinf(mins).all()


def test_min_distance_is_the_minimum_at_any_chunk_size():
    rng = np.random.default_rng(9)
    pts = rng.uniform(0, 10, (50, 40, 2))
    segs = rng.uniform(0, 10, (33, 4))
    ref = point_segment_distance(pts, segs).min(axis=-1)
    for chunk in (1, 2_000, 1 << 22):  # one segment at a time, a few, all at once
        np.testing.assert_array_equal(min_point_segment_distance(pts, segs, chunk_elements=chunk), ref)


def test_disc_contact_reads_off_the_clearance():
    # a robot disc of radius 0.18 at 0.17 m from a wall touches it; at 0.19 m it does not
    wall = np.array([[0.0, 0.0, 4.0, 0.0]])
    centres = np.array([[2.0, 0.17], [2.0, 0.19], [4.1, 0.1], [4.2, 0.0]])
    contact = min_point_segment_distance(centres, wall) < 0.18
    np.testing.assert_array_equal(contact, [True, False, True, False])


@pytest.mark.parametrize(
    ("points", "segments", "what"),
    [
        (np.zeros((3, 3)), np.zeros((1, 4)), "points"),
        (np.zeros((3, 2)), np.zeros((2, 3)), "segments"),
        (np.zeros((3, 2)), np.zeros(4), "segments"),
    ],
)
def test_bad_shapes_raise(points, segments, what):
    with pytest.raises(ValueError, match=what):
        point_segment_distance(points, segments)
    with pytest.raises(ValueError, match=what):
        min_point_segment_distance(points, segments)
