"""Unicycle (differential-drive) motion: exact arc integration of a constant twist.

Shared by the nav2d env (``navzoo.envs.nav2d.robot`` re-exports it) and the estimators that
need the same motion model (PHD-SLAM's odometry prediction), which may not import the envs.

A twist (v, w) held constant over ``dt`` drives an exact circular arc:

    theta' = theta + w dt
    [x', y'] = [x, y] + v dt sinc(w dt / 2) [cos(theta + w dt / 2), sin(theta + w dt / 2)]

(the chord of the arc, with sinc(z) = sin z / z, which is exact for any w including 0).
Batched over leading axes: positions (..., 2), headings and speeds broadcastable to (...).
"""

from __future__ import annotations

import numpy as np

from navzoo.core.angles import wrap_angle

__all__ = ["integrate_unicycle", "integrate_pose"]


def integrate_unicycle(pos, theta, v, w, dt: float):
    """Exact arc integration of a constant twist over ``dt``; returns (pos', theta').

    ``pos`` (..., 2); ``theta``, ``v``, ``w`` broadcastable to ``pos.shape[:-1]``; theta' is
    wrapped to [-pi, pi).
    """
    pos = np.asarray(pos, dtype=float)
    if pos.ndim < 1 or pos.shape[-1] != 2:
        raise ValueError(f"pos must have shape (..., 2), got {pos.shape}")
    half = 0.5 * w * dt
    safe = np.where(half == 0.0, 1.0, half)
    sinc = np.where(half == 0.0, 1.0, np.sin(safe) / safe)
    chord = v * dt * sinc
    mid = theta + half
    new_pos = np.empty(np.broadcast_shapes(pos.shape, np.shape(chord) + (2,)))
    new_pos[..., 0] = pos[..., 0] + chord * np.cos(mid)
    new_pos[..., 1] = pos[..., 1] + chord * np.sin(mid)
    return new_pos, wrap_angle(theta + w * dt)


def integrate_pose(pose, v, w, dt: float):
    """``integrate_unicycle`` on poses (..., 3) = (x, y, theta); returns the poses after ``dt``."""
    pose = np.asarray(pose, dtype=float)
    if pose.ndim < 1 or pose.shape[-1] != 3:
        raise ValueError(f"pose must have shape (..., 3), got {pose.shape}")
    pos, theta = integrate_unicycle(pose[..., :2], pose[..., 2], v, w, dt)
    return np.concatenate([pos, np.asarray(theta)[..., None]], axis=-1)
