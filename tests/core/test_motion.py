"""The unicycle arc integration of navzoo.core.motion (shared by nav2d and PHD-SLAM)."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.motion import integrate_pose, integrate_unicycle
from navzoo.envs.nav2d import robot


def test_nav2d_re_exports_the_core_function():
    assert robot.integrate_unicycle is integrate_unicycle


def test_a_zero_turn_rate_drives_a_straight_line():
    pos, theta = integrate_unicycle(np.array([[1.0, 2.0]]), np.array([np.pi / 2]), np.array([0.5]),
                                    np.array([0.0]), 2.0)
    np.testing.assert_allclose(pos, [[1.0, 3.0]], atol=1e-15)
    np.testing.assert_allclose(theta, [np.pi / 2])


def test_the_arc_is_exact_a_full_turn_returns_to_the_start():
    v, w = 0.7, 0.9
    pos, theta = integrate_unicycle(np.array([[0.0, 0.0]]), np.array([0.3]), np.array([v]), np.array([w]),
                                    2 * np.pi / w)
    np.testing.assert_allclose(pos, [[0.0, 0.0]], atol=1e-12)
    # a quarter turn from heading 0 ends on the circle of radius v / w centred at (0, v / w)
    r = v / w
    pos, theta = integrate_unicycle(np.zeros((1, 2)), np.zeros(1), np.array([v]), np.array([w]), np.pi / 2 / w)
    np.testing.assert_allclose(pos, [[r, r]], atol=1e-12)
    np.testing.assert_allclose(theta, [np.pi / 2], atol=1e-12)


def test_the_arc_is_the_limit_of_many_small_euler_steps():
    p, th = np.array([[0.5, -1.0]]), np.array([2.0])
    v, w, dt = np.array([1.2]), np.array([-2.5]), 0.8
    exact, exact_th = integrate_unicycle(p, th, v, w, dt)
    n = 20000
    for _ in range(n):
        p = p + v[:, None] * dt / n * np.stack([np.cos(th), np.sin(th)], -1)
        th = th + w * dt / n
    np.testing.assert_allclose(exact, p, atol=1e-4)
    np.testing.assert_allclose(np.cos(exact_th), np.cos(th), atol=1e-9)


def test_the_heading_is_wrapped():
    _, theta = integrate_unicycle(np.zeros((1, 2)), np.array([3.0]), np.array([0.0]), np.array([2.0]), 0.5)
    np.testing.assert_allclose(theta, [4.0 - 2 * np.pi])


def test_any_leading_axes_broadcast_like_a_loop():
    rng = np.random.default_rng(0)
    pos, theta = rng.normal(size=(4, 5, 2)), rng.normal(size=(4, 5))
    v, w = rng.normal(size=(4, 5)), rng.normal(size=(4, 5))
    v[0, 0] = w[1, 1] = 0.0
    out, out_th = integrate_unicycle(pos, theta, v, w, 0.3)
    for i in range(4):
        flat, flat_th = integrate_unicycle(pos[i], theta[i], v[i], w[i], 0.3)
        np.testing.assert_array_equal(out[i], flat)
        np.testing.assert_array_equal(out_th[i], flat_th)
    # one twist for many particles
    many, _ = integrate_unicycle(pos[0], theta[0], 0.5, 0.1, 0.3)
    assert many.shape == (5, 2)


def test_integrate_pose_is_integrate_unicycle_on_x_y_theta():
    pose = np.array([[1.0, 2.0, 0.5], [0.0, 0.0, -3.0]])
    out = integrate_pose(pose, np.array([0.4, 1.0]), np.array([0.2, -0.7]), 0.5)
    pos, th = integrate_unicycle(pose[:, :2], pose[:, 2], np.array([0.4, 1.0]), np.array([0.2, -0.7]), 0.5)
    np.testing.assert_array_equal(out, np.concatenate([pos, th[:, None]], axis=1))
    assert integrate_pose(np.zeros(3), 1.0, 0.0, 1.0).tolist() == [1.0, 0.0, 0.0]


@pytest.mark.parametrize("bad", [np.zeros((2, 3)), np.zeros(()), np.zeros(2)[:, None]])
def test_positions_must_end_in_an_xy_axis(bad):
    with pytest.raises(ValueError, match=r"pos must have shape \(\.\.\., 2\)"):
        integrate_unicycle(bad, 0.0, 1.0, 0.0, 0.1)


@pytest.mark.parametrize("bad", [np.zeros((2, 2)), np.zeros(())])
def test_poses_must_end_in_an_x_y_theta_axis(bad):
    with pytest.raises(ValueError, match=r"pose must have shape \(\.\.\., 3\)"):
        integrate_pose(bad, 1.0, 0.0, 0.1)


def test_one_start_with_many_twists_gives_one_end_per_twist():
    v, w = np.array([0.5, 1.0, 1.0]), np.array([0.0, 0.0, np.pi])
    pos, theta = integrate_unicycle(np.array([1.0, 1.0]), 0.0, v, w, 1.0)
    np.testing.assert_allclose(pos, [[1.5, 1.0], [2.0, 1.0], [1.0, 1.0 + 2 / np.pi]], atol=1e-12)
    np.testing.assert_allclose(theta, [0.0, 0.0, -np.pi])


def test_a_straight_line_raises_no_floating_point_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pos, _ = integrate_unicycle(np.zeros((2, 2)), np.zeros(2), np.ones(2), np.array([0.0, 1.0]), 1.0)
    assert np.isfinite(pos).all()


def test_positions_and_poses_of_any_real_number_type_are_read_as_floats():
    from decimal import Decimal

    pos, _ = integrate_unicycle([[Decimal(1), Decimal(2)]], 0.0, 1.0, 0.0, 1.0)
    np.testing.assert_array_equal(pos, [[2.0, 2.0]])
    pose = integrate_pose([Decimal(1), Decimal(2), Decimal(0)], 1.0, 0.0, 1.0)
    np.testing.assert_array_equal(pose, [2.0, 2.0, 0.0])
