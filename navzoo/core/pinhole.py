"""The pinhole camera model of navzoo's body-fixed cameras (one home for the intrinsics).

The camera looks along body +x (FLU body frame, see ``navzoo.core.rotations``); image
column u grows to the right (body -y) and row v downward (body -z); square pixels,
horizontal field of view ``fov_deg``, focal length ``f = (W / 2) / tan(fov / 2)`` pixels,
principal point at the image centre. Coordinates are pixel indices: the centre of column
u is at u, so the principal point is ``((W - 1) / 2, (H - 1) / 2)`` and a left-right
mirror ``u -> W - 1 - u`` is exact. A body direction d with d_x > 0 projects to
``u = cx - f d_y / d_x``, ``v = cy - f d_z / d_x``; the ray of pixel (u, v) is
``(1, -(u - cx) / f, -(v - cy) / f)``. pybullet's symmetric projection
(``computeProjectionMatrixFOV``, aspect 1) renders exactly this camera, and the gravity
CNN's augmentation warps images with it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["focal_length", "camera_matrix", "pixel_rays", "project", "BODY_TO_CAMERA"]

#: body (x fwd, y left, z up) to OpenCV camera coordinates (x right, y down, z forward)
BODY_TO_CAMERA = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])


def _check_fov(fov_deg: float) -> float:
    fov = float(fov_deg)
    if not (0.0 < fov < 180.0):
        raise ValueError(f"fov_deg must be in (0, 180), got {fov_deg!r}")
    return fov


def focal_length(width: int, fov_deg: float) -> float:
    """Focal length in pixels of an image ``width`` pixels wide with horizontal field of view ``fov_deg``."""
    return (width / 2.0) / math.tan(math.radians(_check_fov(fov_deg)) / 2.0)


def camera_matrix(width: int, height: int, fov_deg: float) -> np.ndarray:
    """Pinhole intrinsics ``K`` (3 x 3) of the convention above."""
    if int(width) < 1 or int(height) < 1:
        raise ValueError(f"image size must be positive, got width={width} height={height}")
    f = focal_length(width, fov_deg)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def pixel_rays(height: int, width: int, fov_deg: float) -> np.ndarray:
    """Body-frame ray ``(1, -(u - cx) / f, -(v - cy) / f)`` of every pixel, shape ``(H, W, 3)`` (not unit)."""
    K = camera_matrix(width, height, fov_deg)
    f, cx, cy = K[0, 0], K[0, 2], K[1, 2]
    v, u = np.mgrid[0:height, 0:width].astype(float)
    return np.stack([np.ones_like(u), -(u - cx) / f, -(v - cy) / f], axis=-1)


def project(directions, width: int, height: int, fov_deg: float) -> np.ndarray:
    """Pixel coordinates (u, v) of body-frame directions ``(..., 3)`` with d_x > 0."""
    d = np.asarray(directions, dtype=float)
    K = camera_matrix(width, height, fov_deg)
    f, cx, cy = K[0, 0], K[0, 2], K[1, 2]
    return np.stack([cx - f * d[..., 1] / d[..., 0], cy - f * d[..., 2] / d[..., 0]], axis=-1)
