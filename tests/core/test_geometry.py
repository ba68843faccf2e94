"""Hand-computed cases for the shared planar geometry."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.angles import wrap_angle
from navzoo.core.geometry import point_box_distance, segment_min_distance, time_to_contact


def test_time_to_contact_head_on_receding_and_touching():
    # 3 m apart, closing at 2 m/s, contact at 1 m: t = (3 - 1) / 2
    assert time_to_contact(np.array([3.0, 0.0]), np.array([-2.0, 0.0]), 1.0) == pytest.approx(1.0)
    assert time_to_contact(np.array([3.0, 0.0]), np.array([2.0, 0.0]), 1.0) == np.inf  # receding
    assert time_to_contact(np.array([3.0, 0.0]), np.array([0.0, 0.0]), 1.0) == np.inf  # still
    assert time_to_contact(np.array([0.5, 0.0]), np.array([1.0, 0.0]), 1.0) == 0.0  # overlapping
    # passing at a lateral offset of 2 m with contact distance 1 m never touches
    assert time_to_contact(np.array([3.0, 2.0]), np.array([-1.0, 0.0]), 1.0) == np.inf
    # lateral offset 0.6: contact when the x gap is sqrt(1 - 0.36) = 0.8
    assert time_to_contact(np.array([3.0, 0.6]), np.array([-1.0, 0.0]), 1.0) == pytest.approx(2.2)


def test_segment_min_distance_catches_a_pass_through():
    # relative motion from (-1, 0.1) to (1, 0.1) passes 0.1 from the origin
    assert segment_min_distance(np.array([-1.0, 0.1]), np.array([1.0, 0.1])) == pytest.approx(0.1)
    assert segment_min_distance(np.array([2.0, 0.0]), np.array([3.0, 0.0])) == pytest.approx(2.0)
    assert segment_min_distance(np.array([0.3, 0.4]), np.array([0.3, 0.4])) == pytest.approx(0.5)


def test_point_box_distance_and_normal():
    boxes = np.array([[1.0, 1.0, 2.0, 3.0]])
    d, n = point_box_distance(np.array([0.0, 2.0]), boxes)
    assert d[0] == pytest.approx(1.0)
    np.testing.assert_allclose(n[0], [-1.0, 0.0])
    d, _ = point_box_distance(np.array([3.0, 4.0]), boxes)  # corner
    assert d[0] == pytest.approx(np.sqrt(2.0))
    d, n = point_box_distance(np.array([1.5, 2.0]), boxes)  # inside
    assert d[0] == 0.0 and not n.any()


def test_wrap_angle_range():
    a = wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi + 0.1, -0.1]))
    assert ((a >= -np.pi) & (a < np.pi)).all()
    np.testing.assert_allclose(a[2:], [-np.pi + 0.1, -0.1])
