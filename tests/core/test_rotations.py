"""Gravity-label convention of navzoo.core.rotations (spec/attitude.md, "Frames and labels")."""

import numpy as np
import pytest

from navzoo.core.rotations import (
    attitude_error_deg,
    attitude_from_gravity,
    euler_rate_matrix,
    euler_to_matrix,
    gravity_from_attitude,
    rot_x,
    rot_y,
)


def test_level_gives_down_vector():
    np.testing.assert_allclose(gravity_from_attitude(0.0, 0.0), [0, 0, -1], atol=1e-12)


def test_roll_and_pitch_signs():
    r = np.radians(20)
    np.testing.assert_allclose(gravity_from_attitude(r, 0.0), [0, -np.sin(r), -np.cos(r)], atol=1e-12)
    np.testing.assert_allclose(gravity_from_attitude(0.0, r), [np.sin(r), 0, -np.cos(r)], atol=1e-12)
    # a positive roll lowers the right side (-y); a positive pitch lowers the nose (+x)
    assert (rot_x(r) @ [0, -1, 0])[2] < 0
    assert (rot_y(r) @ [1, 0, 0])[2] < 0


def test_label_is_world_down_in_body_frame_for_any_yaw():
    rng = np.random.default_rng(0)
    r, p, y = rng.uniform(-0.5, 0.5, (3, 100))
    R = euler_to_matrix(r, p, y)
    g = np.einsum("nji,j->ni", R, [0.0, 0.0, -1.0])
    np.testing.assert_allclose(g, gravity_from_attitude(r, p), atol=1e-12)
    rr, pp = attitude_from_gravity(3.0 * g)
    np.testing.assert_allclose(rr, r, atol=1e-12)
    np.testing.assert_allclose(pp, p, atol=1e-12)


def test_errors_wrap():
    er, ep = attitude_error_deg(np.radians(179), 0.1, np.radians(-179), 0.1)
    assert er == pytest.approx(2.0)
    assert ep == pytest.approx(0.0)


def test_euler_rates_match_finite_differences():
    r, p, y, dt = 0.3, -0.4, 0.7, 1e-6
    w = np.array([0.2, -0.1, 0.5])
    R = euler_to_matrix(r, p, y)
    # integrate the body rates for dt and read the new roll/pitch
    wx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    R2 = R @ (np.eye(3) + wx * dt)
    r2, p2 = attitude_from_gravity(R2.T @ [0, 0, -1])
    np.testing.assert_allclose(((r2 - r) / dt, (p2 - p) / dt), euler_rate_matrix(r, p) @ w, rtol=1e-4)


def test_zero_gravity_vector_is_rejected():
    with pytest.raises(ValueError, match="zero"):
        attitude_from_gravity([0.0, 0.0, 0.0])


def test_pinhole_projection_inverts_pixel_rays():
    from navzoo.core.pinhole import camera_matrix, focal_length, pixel_rays, project

    rays = pixel_rays(48, 64, 70.0)
    uv = project(rays, 64, 48, 70.0)
    v, u = np.mgrid[0:48, 0:64]
    np.testing.assert_allclose(uv[..., 0], u, atol=1e-9)
    np.testing.assert_allclose(uv[..., 1], v, atol=1e-9)
    assert focal_length(64, 90.0) == pytest.approx(32.0)
    K = camera_matrix(64, 48, 90.0)
    assert K[0, 2] == pytest.approx(31.5) and K[1, 2] == pytest.approx(23.5)
    # left of the image is body +y, the top is body +z
    assert rays[0, 0, 1] > 0 and rays[0, 0, 2] > 0
    with pytest.raises(ValueError, match="fov"):
        focal_length(64, 180.0)
