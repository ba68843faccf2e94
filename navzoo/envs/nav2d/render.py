"""Headless top-down rendering of one DynamicObstacleNav world with OpenCV.

Draws the arena walls, static boxes and poles, the laser beams to their hit points, the
obstacles with velocity arrows (one second ahead), the goal with its tolerance circle and
the robot with its heading. Returns an RGB ``uint8`` array (H, W, 3).
"""

from __future__ import annotations

import numpy as np

__all__ = ["render_world"]


def render_world(engine, i: int = 0) -> np.ndarray:
    """Frame of world ``i`` of a ``NavEngine``."""
    import cv2  # imported lazily: only rendering needs OpenCV

    cfg = engine.cfg
    size = cfg.render_size
    scale = (size - 1) / cfg.arena_size

    def px(xy):
        xy = np.asarray(xy, dtype=float)
        return np.stack([xy[..., 0] * scale, (cfg.arena_size - xy[..., 1]) * scale], -1).round().astype(np.int32)

    img = np.full((size, size, 3), 255, np.uint8)
    aa = cv2.LINE_AA
    for box in engine.boxes[i]:
        cv2.rectangle(img, tuple(px(box[:2])), tuple(px(box[2:])), (150, 150, 150), -1)
    pos, theta = engine.robot_pos[i], engine.robot_theta[i]
    ends = pos + engine.ranges[i][:, None] * np.stack(
        [np.cos(theta + engine.offsets), np.sin(theta + engine.offsets)], -1
    )
    origin = tuple(px(pos))
    for end, r in zip(px(ends), engine.ranges[i]):
        colour = (255, 190, 190) if r < cfg.laser_range else (215, 235, 215)
        cv2.line(img, origin, tuple(end), colour, 1, aa)
    for pole in engine.poles[i]:
        cv2.circle(img, tuple(px(pole)), max(2, int(cfg.pole_radius * scale)), (40, 40, 160), -1, aa)
    goal = tuple(px(engine.goal[i]))
    cv2.circle(img, goal, max(3, int(cfg.goal_tolerance * scale)), (0, 170, 0), 2, aa)
    cv2.drawMarker(img, goal, (0, 170, 0), cv2.MARKER_CROSS, 10, 2)
    for p, v, r in zip(engine.obstacle_pos[i], engine.obstacle_vel[i], engine.obstacle_radius[i]):
        c = tuple(px(p))
        cv2.circle(img, c, max(2, int(r * scale)), (220, 60, 50), -1, aa)
        if np.hypot(*v) > 1e-6:
            cv2.arrowedLine(img, c, tuple(px(p + v)), (120, 20, 20), 2, aa, tipLength=0.25)
    cv2.circle(img, origin, max(2, int(cfg.robot_radius * scale)), (30, 90, 220), -1, aa)
    nose = pos + cfg.robot_radius * 1.6 * np.array([np.cos(theta), np.sin(theta)])
    cv2.line(img, origin, tuple(px(nose)), (0, 0, 90), 2, aa)
    cv2.rectangle(img, (0, 0), (size - 1, size - 1), (0, 0, 0), 3)
    return img
