"""Overlay for GravityFromImage-v0's ``rgb_array`` frames: the true horizon line.

The horizon is where rays meet the plane orthogonal to gravity: body directions d with
d . g = 0. With the camera model of ``navzoo.core.pinhole`` (ray through pixel (u, v):
d = (f, c - u, c - v), c = (size - 1) / 2 in pixel indices), that is the image line
``f g_x + (c - u) g_y + (c - v) g_z = 0``.
"""

from __future__ import annotations

import cv2
import numpy as np

from navzoo.core.pinhole import focal_length

__all__ = ["horizon_line", "draw_horizon"]


def horizon_line(gravity, size: int, fov_deg: float) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """Two far-apart image points (u, v) on the horizon of ``gravity``, or None if it has no line."""
    gx, gy, gz = np.asarray(gravity, dtype=float)
    f, c = focal_length(size, fov_deg), (size - 1) / 2.0
    # a u + b v + k = 0 with a = -g_y, b = -g_z, k = f g_x + c (g_y + g_z)
    a, b, k = -gy, -gz, f * gx + c * (gy + gz)
    if abs(a) < 1e-12 and abs(b) < 1e-12:
        return None
    point = -k * np.array([a, b]) / (a * a + b * b)
    direction = np.array([-b, a]) / np.hypot(a, b)
    span = 4.0 * size
    return tuple(point - span * direction), tuple(point + span * direction)


def draw_horizon(frame: np.ndarray, gravity, fov_deg: float, color=(255, 60, 60)) -> np.ndarray:
    """A copy of ``frame`` with the horizon of ``gravity`` drawn across it."""
    out = np.ascontiguousarray(frame.copy())
    line = horizon_line(gravity, out.shape[1], fov_deg)
    if line is not None:
        (u0, v0), (u1, v1) = line
        cv2.line(out, (int(round(u0)), int(round(v0))), (int(round(u1)), int(round(v1))), color,
                 max(1, out.shape[1] // 128), cv2.LINE_AA)
    return out
