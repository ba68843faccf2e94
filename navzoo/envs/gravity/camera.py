"""The body-fixed RGB camera of GravityFromImage-v0 (pybullet TinyRenderer, headless).

The camera model is ``navzoo.core.pinhole`` (shared with the CNN's augmentation): it sits
at the body origin and looks along body +x, image column u to the right (body -y), row v
downward (body -z), field of view ``fov`` both ways. So the image rolls and pitches with
the vehicle, and the gravity label in the body frame
is exactly what the picture shows. Pixels that see nothing (beyond the 4 km ground)
are painted the scene's sky colour.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

__all__ = ["render_rgb"]

NEAR, FAR = 0.1, 5000.0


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
