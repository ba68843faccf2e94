"""Headless top-down rendering of one ExploreRooms world with OpenCV.

Draws the free floor (light grey), the seen part of the explorable area (light green), the
walls, each depth wedge's beams to their ends (blind and no-return beams dimmer) and the
robot with its heading. Returns an RGB ``uint8`` array whose longest side is ``render_size``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["render_world"]


def render_world(env) -> np.ndarray:
    """Frame of an ``ExploreRoomsEnv`` after ``reset``."""
    import cv2  # imported lazily: only rendering needs OpenCV

    cfg, layout = env.config, env.layout
    w, h = layout.size
    scale = (cfg.render_size - 1) / max(w, h)
    width, height = int(round(w * scale)) + 1, int(round(h * scale)) + 1

    def px(xy):
        xy = np.asarray(xy, dtype=float)
        return np.stack([xy[..., 0] * scale, (h - xy[..., 1]) * scale], -1).round().astype(np.int32)

    tone = np.full(env._free.shape + (3,), 255, np.uint8)
    tone[env._free] = (235, 235, 235)
    tone[env._seen.seen & env._explorable] = (200, 235, 200)
    img = cv2.resize(np.ascontiguousarray(tone[::-1]), (width, height), interpolation=cv2.INTER_NEAREST)
    aa = cv2.LINE_AA
    pose = env._pose()
    origin = tuple(px(pose[:2]))
    world = env.angles + pose[2]
    reach = np.maximum(env._true, cfg.min_range)
    ends = pose[:2] + reach[..., None] * np.stack([np.cos(world), np.sin(world)], -1)
    for end, ok in zip(px(ends).reshape(-1, 2), env._valid.ravel()):
        cv2.line(img, origin, tuple(int(v) for v in end), (230, 120, 120) if ok else (240, 200, 200), 1, aa)
    for x0, y0, x1, y1 in env._walls:  # with the rgbd furniture's edges
        cv2.line(img, tuple(px((x0, y0))), tuple(px((x1, y1))), (30, 30, 30), 2, aa)
    radius = max(2, int(round(cfg.robot_radius * scale)))
    cv2.circle(img, origin, radius, (40, 90, 200), -1, aa)
    nose = pose[:2] + cfg.robot_radius * np.array([np.cos(pose[2]), np.sin(pose[2])])
    cv2.line(img, origin, tuple(px(nose)), (255, 255, 255), 2, aa)
    return img
