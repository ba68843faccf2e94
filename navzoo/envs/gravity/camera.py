"""The body-fixed RGB camera of GravityFromImage-v0 (pybullet TinyRenderer, headless).

Convention (shared with ``navzoo.estimators.attitude.augment``): the camera sits at the
body origin and looks along body +x; image column u grows to the right (body -y) and
row v grows downward (body -z). Pinhole, square pixels, principal point at the image
centre, field of view ``fov`` both ways: a body direction d with d_x > 0 projects to
``u = c - f d_y / d_x``, ``v = c - f d_z / d_x``, ``f = (size / 2) / tan(fov / 2)``.
So the image rolls and pitches with the vehicle, and the gravity label in the body frame
is exactly what the picture shows. Pixels that see nothing (beyond the 4 km ground)
are painted the scene's sky colour.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

__all__ = ["render_rgb", "focal_length", "project"]

NEAR, FAR = 0.1, 5000.0


def focal_length(size: int, fov_deg: float) -> float:
    """Focal length in pixels of a square image of side ``size`` and field of view ``fov_deg``."""
    return (size / 2.0) / np.tan(np.radians(fov_deg) / 2.0)


def project(directions: np.ndarray, size: int, fov_deg: float) -> np.ndarray:
    """Pixel coordinates (u, v) of body-frame directions ``(..., 3)`` with d_x > 0 (the camera model above)."""
    d = np.asarray(directions, dtype=float)
    f, c = focal_length(size, fov_deg), size / 2.0
    return np.stack([c - f * d[..., 1] / d[..., 0], c - f * d[..., 2] / d[..., 0]], axis=-1)


def render_rgb(client: int, position, rotation: np.ndarray, size: int, fov_deg: float, sky: np.ndarray,
               light_direction, light: tuple, shadows: bool = False) -> np.ndarray:
    """(size, size, 3) uint8 image seen from ``position`` with body-to-world ``rotation``."""
    eye = np.asarray(position, dtype=float)
    forward, up = rotation[:, 0], rotation[:, 2]
    view = p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist(), physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(fov_deg, 1.0, NEAR, FAR, physicsClientId=client)
    ambient, diffuse, specular = light
    _, _, rgba, zbuf, _ = p.getCameraImage(
        size, size, view, proj, renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
        lightDirection=list(light_direction), shadow=int(shadows), lightAmbientCoeff=ambient,
        lightDiffuseCoeff=diffuse, lightSpecularCoeff=specular, physicsClientId=client,
    )
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[:, :, :3].copy()
    empty = np.asarray(zbuf, dtype=np.float32).reshape(size, size) >= 1.0
    rgb[empty] = sky
    return rgb
