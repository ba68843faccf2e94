"""The forward depth camera of QuadDepthAvoid-v1 (pybullet TinyRenderer, headless).

pybullet's depth buffer z in [0, 1] is non-linear in distance; the metric (planar,
along the optical axis) depth is ``far * near / (far - (far - near) * z)``
(``spec/quad_gru_a3c.md``). With the far plane at ``max_depth`` anything beyond it reads
exactly ``max_depth``. The camera is fixed to the body, ``CAMERA_OFFSET`` ahead of the
centre, looking along body x with body z up, so it pitches and rolls with the vehicle.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from navzoo.core.rotations import quat_to_matrix
from navzoo.envs.quad.config import QuadConfig

__all__ = ["DepthCamera", "zbuffer_to_depth", "body_column_fractions", "CAMERA_OFFSET"]

CAMERA_OFFSET = 0.2  # m ahead of the body centre, outside the collision box


def zbuffer_to_depth(z: np.ndarray, near: float, far: float) -> np.ndarray:
    """Metric planar depth (m) of an OpenGL depth-buffer image with planes ``near``/``far``."""
    z = np.asarray(z, dtype=np.float64)
    return far * near / (far - (far - near) * z)


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues rotation of v about a unit axis."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1.0 - c)


def body_column_fractions(segmentation: np.ndarray, bodies, strip: int) -> np.ndarray:
    """Per strip of ``strip`` image columns (left first), the fraction of its pixels whose
    segmentation id is one of ``bodies``: (W / strip,) in [0, 1]."""
    seg = np.asarray(segmentation)
    if strip < 1 or seg.ndim != 2 or seg.shape[1] % strip:
        raise ValueError(f"strip={strip!r} must be >= 1 and divide the image width {seg.shape[-1]}")
    hit = np.isin(seg, np.asarray(list(bodies), dtype=np.int64))
    return hit.reshape(seg.shape[0], -1, strip).mean(axis=(0, 2))


class DepthCamera:
    """Renders metric depth images from the vehicle's pose."""

    def __init__(self, client: int, config: QuadConfig):
        self.client = client
        self.config = config
        self.size = config.image_size
        self.projection = p.computeProjectionMatrixFOV(config.fov, 1.0, config.near, config.max_depth,
                                                       physicsClientId=client)

    def pose(self, position, quaternion, rng: np.random.Generator | None = None):
        """Camera eye, forward and up vectors (world frame), with optional pose jitter."""
        R = np.array(quat_to_matrix(quaternion)).reshape(3, 3)
        forward, up = R[:, 0], R[:, 2]
        eye = np.asarray(position) + CAMERA_OFFSET * forward
        sigma = math.radians(self.config.camera_jitter)
        if sigma > 0 and rng is not None:
            angles = rng.normal(0.0, sigma, size=3)
            for axis, angle in zip(R.T, angles):
                forward, up = _rotate(forward, axis, angle), _rotate(up, axis, angle)
        return eye, forward, up

    def depth(self, eye, forward, up) -> np.ndarray:
        """(size, size) metric depth in [near, max_depth] (m), row 0 at the top."""
        return self._render(eye, forward, up, segmentation=False)[0]

    def depth_and_segmentation(self, eye, forward, up) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`depth` and the (size, size) int body id seen at each pixel (-1: nothing)."""
        return self._render(eye, forward, up, segmentation=True)

    def _render(self, eye, forward, up, segmentation: bool):
        view = p.computeViewMatrix(list(eye), list(eye + forward), list(up), physicsClientId=self.client)
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        _, _, _, zbuf, seg = p.getCameraImage(self.size, self.size, view, self.projection,
                                              renderer=p.ER_TINY_RENDERER, flags=flags,
                                              physicsClientId=self.client)
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(self.size, self.size)
        depth = np.minimum(zbuffer_to_depth(zbuf, self.config.near, self.config.max_depth), self.config.max_depth)
        return depth, (np.asarray(seg, dtype=np.int64).reshape(self.size, self.size) if segmentation else None)

    def corrupt(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Sensor noise: Gaussian depth noise and dropout (dropped pixels read max depth)."""
        cfg = self.config
        out = depth
        if cfg.depth_noise > 0:
            out = out + rng.normal(0.0, cfg.depth_noise, size=out.shape)
        if cfg.depth_dropout > 0:
            out = np.where(rng.random(out.shape) < cfg.depth_dropout, cfg.max_depth, out)
        return np.clip(out, 0.0, cfg.max_depth)

    def encode(self, depth: np.ndarray) -> np.ndarray:
        """Depth (m) as the observation: (1, size, size) uint8 grey levels or float32 in [0, 1]."""
        unit = depth / self.config.max_depth
        if self.config.depth_dtype == "uint8":
            return np.rint(unit * 255.0).astype(np.uint8)[None]
        return unit.astype(np.float32)[None]
