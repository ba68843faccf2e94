"""``rgb_array`` frames of QuadDepthAvoid-v1: a chase-camera view beside the depth image.

Both come from pybullet's TinyRenderer, so rendering works headless.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pybullet as p

from navzoo.core.rotations import quat_to_euler

__all__ = ["render_frame", "depth_to_rgb"]


def depth_to_rgb(depth: np.ndarray, max_depth: float, height: int) -> np.ndarray:
    """A metric depth image as an (height, height, 3) uint8 grey picture (near = dark)."""
    grey = np.rint(np.clip(depth / max_depth, 0.0, 1.0) * 255).astype(np.uint8)
    grey = cv2.resize(grey, (height, height), interpolation=cv2.INTER_NEAREST)
    return np.repeat(grey[:, :, None], 3, axis=2)


def render_frame(env) -> np.ndarray:
    """(H, W + H, 3) uint8: chase view behind and above the vehicle, then its depth image."""
    cfg = env.config
    c = env._client
    pos, orn, _, _ = env._state
    yaw = quat_to_euler(orn)[2]
    back = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    eye = np.asarray(pos) - 3.0 * back + np.array([0.0, 0.0, 1.5])
    target = np.asarray(pos) + 2.0 * back
    view = p.computeViewMatrix(list(eye), list(target), [0, 0, 1], physicsClientId=c)
    w, h = cfg.render_width, cfg.render_height
    proj = p.computeProjectionMatrixFOV(70.0, w / h, 0.1, 60.0, physicsClientId=c)
    _, _, rgba, _, _ = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER,
                                        flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=c)
    chase = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
    frame = np.concatenate([chase, depth_to_rgb(env._last_depth, cfg.max_depth, h)], axis=1)
    return np.ascontiguousarray(frame)
