"""Observation and action spaces of DynamicObstacleNav.

Flat observation (``observation_type="flat"``, float32), in this order:

| index | content | range |
|---|---|---|
| 0 .. S-1 | laser ranges min-pooled into S sectors (counter-clockwise from behind), / range | [0, 1] |
| S | distance to goal / (sqrt(2) * arena_size) | [0, 1] |
| S+1, S+2 | sin, cos of the heading error to the goal (robot frame) | [-1, 1] |
| S+3, S+4 | executed (v / v_max, w / w_max) of the previous step | [-1, 1] |

Dict observation (``observation_type="dict"``): ``scan`` (n_beams,) in [0, 1], ``goal``
(3,) = (distance, sin, cos) as above, ``velocity`` (2,).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

__all__ = ["action_space", "observation_space", "observation_layout"]


def action_space() -> spaces.Box:
    """Normalised (linear, angular) speed command in [-1, 1]^2."""
    return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


def observation_layout(cfg) -> dict:
    """Slices of the flat observation by name."""
    s = cfg.num_sectors
    return {"sectors": slice(0, s), "goal_distance": slice(s, s + 1), "heading": slice(s + 1, s + 3),
            "velocity": slice(s + 3, s + 5)}


def observation_space(cfg) -> spaces.Space:
    """The flat Box or the Dict space for ``cfg``."""
    goal = spaces.Box(np.array([0, -1, -1], np.float32), np.array([1, 1, 1], np.float32), dtype=np.float32)
    vel = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    if cfg.observation_type == "dict":
        scan = spaces.Box(0.0, 1.0, shape=(cfg.n_beams,), dtype=np.float32)
        return spaces.Dict({"scan": scan, "goal": goal, "velocity": vel})
    s = cfg.num_sectors
    low = np.concatenate([np.zeros(s), goal.low, vel.low]).astype(np.float32)
    high = np.concatenate([np.ones(s), goal.high, vel.high]).astype(np.float32)
    return spaces.Box(low, high, dtype=np.float32)
