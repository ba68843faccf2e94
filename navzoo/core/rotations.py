"""Rotations, quaternions and the gravity-label convention shared by the envs and estimators.

Frames: world x forward (east-ish), y left, z up; body frame FLU (x forward, y left,
z up). Attitude is ZYX Euler (yaw psi, pitch theta, roll phi): ``R = Rz(psi) Ry(theta)
Rx(phi)`` maps body vectors to world vectors. A positive roll lowers the right side
(+y rotates toward +z), a positive pitch lowers the nose (+z rotates toward +x).

The gravity label is the **down** unit vector in the body frame (docs/papers/attitude.md,
"Frames and labels"): ``g_b = R^T (0, 0, -1) = (sin p, -sin r cos p, -cos r cos p)``,
which is also the EKF's measurement model h(x). Level gives (0, 0, -1); rolling by +r
gives (0, -sin r, -cos r); pitching by +p gives (sin p, 0, -cos p). Inverse:
``roll = atan2(-g_y, -g_z)``, ``pitch = atan2(g_x, sqrt(g_y^2 + g_z^2))``.

The rotation and attitude functions broadcast over leading dimensions (numpy, no loops).

Quaternions come in two orders. pybullet's (x, y, z, w), scalar last: ``quat_to_matrix`` and
``quat_to_euler`` take one such quaternion as plain Python floats, because the quadrotor's
controller calls them per physics tick, where numpy's per-call overhead would cost more than
the arithmetic. ``ahrs``' (w, x, y, z), scalar first: ``quaternion_from_roll_pitch`` and
``roll_pitch_from_quaternion`` (numpy, broadcasting).
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.angles import wrap_angle

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "euler_to_matrix",
    "gravity_from_attitude",
    "attitude_from_gravity",
    "attitude_error_deg",
    "euler_rate_matrix",
    "quat_to_matrix",
    "quat_to_euler",
    "quaternion_from_roll_pitch",
    "roll_pitch_from_quaternion",
]


def _stack(rows, shape):
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2).reshape(*shape, 3, 3)


def rot_x(a):
    """Rotation about x by ``a`` rad, shape ``a.shape + (3, 3)``."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return _stack([(o, z, z), (z, c, -s), (z, s, c)], a.shape)


def rot_y(a):
    """Rotation about y by ``a`` rad."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return _stack([(c, z, s), (z, o, z), (-s, z, c)], a.shape)


def rot_z(a):
    """Rotation about z by ``a`` rad."""
    a = np.asarray(a, dtype=float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    return _stack([(c, -s, z), (s, c, z), (z, z, o)], a.shape)


def euler_to_matrix(roll, pitch, yaw):
    """Body-to-world rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (ZYX Euler)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def gravity_from_attitude(roll, pitch):
    """Down unit vector in the body frame, ``(..., 3)``: (sin p, -sin r cos p, -cos r cos p)."""
    r, p = np.asarray(roll, dtype=float), np.asarray(pitch, dtype=float)
    return np.stack([np.sin(p), -np.sin(r) * np.cos(p), -np.cos(r) * np.cos(p)], axis=-1)


def attitude_from_gravity(g):
    """(roll, pitch) in rad from body-frame down vectors ``(..., 3)`` (any positive scale).

    Raises ``ValueError`` for a zero or non-finite vector: it carries no attitude.
    """
    g = np.asarray(g, dtype=float)
    if g.shape[-1] != 3:
        raise ValueError(f"gravity vectors must have 3 components, got shape {g.shape}")
    norm = np.linalg.norm(g, axis=-1)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0):
        raise ValueError("gravity vector is zero or not finite; it has no attitude")
    roll = np.arctan2(-g[..., 1], -g[..., 2])
    pitch = np.arctan2(g[..., 0], np.hypot(g[..., 1], g[..., 2]))
    return roll, pitch


def attitude_error_deg(est_roll, est_pitch, true_roll, true_pitch):
    """Absolute roll and pitch errors in degrees, the differences wrapped to [-pi, pi) first."""
    er = np.abs(wrap_angle(np.asarray(est_roll) - np.asarray(true_roll)))
    ep = np.abs(wrap_angle(np.asarray(est_pitch) - np.asarray(true_pitch)))
    return np.degrees(er), np.degrees(ep)


def euler_rate_matrix(roll, pitch):
    """Matrix E with (roll_dot, pitch_dot) = E @ body rates w, shape (..., 2, 3).

    E = [[1, sin r tan p, cos r tan p], [0, cos r, -sin r]] (docs/papers/attitude.md, "EKF").
    """
    r, p = np.asarray(roll, dtype=float), np.asarray(pitch, dtype=float)
    sr, cr, tp = np.sin(r), np.cos(r), np.tan(p)
    o, z = np.ones_like(r), np.zeros_like(r)
    row0 = np.stack([o, sr * tp, cr * tp], axis=-1)
    row1 = np.stack([z, cr, -sr], axis=-1)
    return np.stack([row0, row1], axis=-2)


def quat_to_matrix(q) -> tuple[float, ...]:
    """Row-major body-to-world rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (
        1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
        2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
        2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy),
    )  # fmt: skip


def quat_to_euler(q) -> tuple[float, float, float]:
    """Roll, pitch, yaw (ZYX, rad) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def quaternion_from_roll_pitch(roll, pitch):
    """Unit quaternion (w, x, y, z) of R = Ry(pitch) Rx(roll) (yaw 0), body to world."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    return np.array([cp * cr, cp * sr, sp * cr, -sp * sr])


def roll_pitch_from_quaternion(q):
    """(roll, pitch) in our convention from body-to-world quaternions (..., 4), (w, x, y, z)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    # third row of R(q), negated: the world down vector (0, 0, -1) in the body frame
    g = -np.stack([2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)], axis=-1)
    return attitude_from_gravity(g)
