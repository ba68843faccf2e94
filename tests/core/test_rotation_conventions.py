"""core.rotations and core.angles against scipy's Rotation on random draws (kills mutmut's survivors there).

tests/core/test_rotations.py checks the conventions on hand cases; these compare every function
with an independent implementation over many random angles, so a swapped sign or index shows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from navzoo.core import rotations as rot
from navzoo.core.angles import wrap_angle, wrap_angle_float

RNG = np.random.default_rng(0)
N = 200
ROLL = RNG.uniform(-math.pi, math.pi, N)
PITCH = RNG.uniform(-1.4, 1.4, N)
YAW = RNG.uniform(-math.pi, math.pi, N)


@pytest.mark.parametrize("fn, axis", [(rot.rot_x, "x"), (rot.rot_y, "y"), (rot.rot_z, "z")])
def test_elementary_rotations_equal_scipy(fn, axis):
    np.testing.assert_allclose(fn(ROLL), Rotation.from_euler(axis, ROLL[:, None]).as_matrix(), atol=1e-12)
    assert fn(np.float64(0.3)).shape == (3, 3)


def test_euler_to_matrix_is_zyx():
    expected = Rotation.from_euler("ZYX", np.stack([YAW, PITCH, ROLL], -1)).as_matrix()
    np.testing.assert_allclose(rot.euler_to_matrix(ROLL, PITCH, YAW), expected, atol=1e-12)


def test_quaternion_helpers_equal_scipy():
    R = Rotation.from_euler("ZYX", np.stack([YAW, PITCH, ROLL], -1))
    for k in range(0, N, 7):
        q_xyzw = R[k].as_quat()  # scipy: (x, y, z, w)
        np.testing.assert_allclose(rot.quat_to_matrix(q_xyzw), R[k].as_matrix().ravel(), atol=1e-12)
        np.testing.assert_allclose(rot.quat_to_euler(q_xyzw), (ROLL[k], PITCH[k], YAW[k]), atol=1e-9)
    # the asin clamp: a quaternion a hair off unit length at pitch +-90 deg stays finite
    q = np.array([0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)]) * (1 + 1e-12)
    assert rot.quat_to_euler(q)[1] == pytest.approx(math.pi / 2)
    q = np.array([0.0, -math.sqrt(0.5), 0.0, math.sqrt(0.5)]) * (1 + 1e-12)
    assert rot.quat_to_euler(q)[1] == pytest.approx(-math.pi / 2)


def test_roll_pitch_quaternion_round_trip_and_scipy():
    for r, p in zip(ROLL[:60], PITCH[:60]):
        q = rot.quaternion_from_roll_pitch(r, p)  # (w, x, y, z)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        expected = Rotation.from_matrix(rot.rot_y(p) @ rot.rot_x(r))
        np.testing.assert_allclose(Rotation.from_quat(np.roll(q, -1)).as_matrix(), expected.as_matrix(), atol=1e-12)
        np.testing.assert_allclose(rot.roll_pitch_from_quaternion(q), (r, p), atol=1e-9)
        np.testing.assert_allclose(rot.roll_pitch_from_quaternion(3.0 * q), (r, p), atol=1e-9)  # any scale
    # batched, with yaw: yaw does not change the down vector
    q = Rotation.from_euler("ZYX", np.stack([YAW, PITCH, ROLL], -1)).as_quat()[:, [3, 0, 1, 2]]
    r, p = rot.roll_pitch_from_quaternion(q)
    np.testing.assert_allclose(r, ROLL, atol=1e-9)
    np.testing.assert_allclose(p, PITCH, atol=1e-9)


def test_gravity_attitude_round_trip_and_world_down():
    g = rot.gravity_from_attitude(ROLL, PITCH)
    # the world down vector (0, 0, -1) seen in the body frame: R^T (0, 0, -1)
    R = rot.euler_to_matrix(ROLL, PITCH, YAW)
    np.testing.assert_allclose(g, np.einsum("nji,j->ni", R, [0.0, 0.0, -1.0]), atol=1e-12)
    r, p = rot.attitude_from_gravity(2.5 * g)
    np.testing.assert_allclose(r, ROLL, atol=1e-12)
    np.testing.assert_allclose(p, PITCH, atol=1e-12)
    for bad in ([0.0, 0.0, 0.0], [np.nan, 0.0, -1.0], [np.inf, 0.0, -1.0]):
        with pytest.raises(ValueError, match="zero or not finite"):
            rot.attitude_from_gravity(bad)
    with pytest.raises(ValueError, match="3 components"):
        rot.attitude_from_gravity([0.0, -1.0])


def test_attitude_error_wraps_before_taking_the_absolute_value():
    er, ep = rot.attitude_error_deg(math.pi - 0.01, 0.2, -math.pi + 0.01, 0.25)
    assert er == pytest.approx(math.degrees(0.02)) and ep == pytest.approx(math.degrees(0.05))


def test_euler_rate_matrix_maps_body_rates_to_euler_rates():
    # finite differences of ZYX Euler angles of R(t) = R0 expm(t [w]x) (body rates w)
    for k in range(0, 40, 4):
        w = RNG.normal(size=3)
        R0 = Rotation.from_euler("ZYX", [YAW[k], PITCH[k], ROLL[k]])
        h = 1e-6
        a = (R0 * Rotation.from_rotvec(h * w)).as_euler("ZYX")
        b = (R0 * Rotation.from_rotvec(-h * w)).as_euler("ZYX")
        rates = (a - b) / (2 * h)
        E = rot.euler_rate_matrix(ROLL[k], PITCH[k])
        assert E.shape == (2, 3)
        np.testing.assert_allclose(E @ w, [rates[2], rates[1]], atol=1e-6)
    assert rot.euler_rate_matrix(ROLL, PITCH).shape == (N, 2, 3)


def test_wrap_angle_range_and_float_agreement():
    a = np.concatenate([RNG.uniform(-50, 50, 500), [-math.pi, math.pi, 0.0, 3 * math.pi, -3 * math.pi]])
    w = wrap_angle(a)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-9)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-9)
    assert wrap_angle(math.pi) == -math.pi and wrap_angle(-math.pi) == -math.pi
    for x in a:
        assert wrap_angle_float(float(x)) == float(wrap_angle(x))  # bit for bit
    assert wrap_angle(np.float32(4.0)).dtype == np.float32
    assert wrap_angle_float(0.5) == 0.5 and wrap_angle_float(-0.5) == -0.5
