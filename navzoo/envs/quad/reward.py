"""Reward of QuadDepthAvoid-v0: ``R = r_c + r_d + r_g + r_h + r_s`` (paper Eqs. 3-10).

- r_c (Eqs. 4-5): with d_min the minimum depth of the central window, 0 when
  d_min >= threshold, ``clearance_scale (d_min - threshold)`` below it (the paper's
  (d_min - 50) in cm is clearance_scale = 100 per m; we default to 20), and
  ``-collision_penalty`` on a crash (collision, out of bounds or flip).
- r_d (Eq. 6): ``progress_scale (d_{t-1} - d_t)`` for the decrease of the goal distance.
- r_g (Eq. 7): ``goal_reward`` when the goal is reached.
- r_h (Eq. 8): ``heading_scale cos(angle between velocity and goal bearing)``.
- r_s (Eqs. 9-10): ``-step_cost`` each step and ``-timeout_penalty`` when the budget runs out.
"""

from __future__ import annotations

import math

from navzoo.envs.quad.config import QuadConfig

__all__ = ["reward_terms"]


def reward_terms(config: QuadConfig, *, d_min: float, goal_distance_before: float, goal_distance: float,
                 heading_error: float, success: bool, crash: bool, timeout: bool) -> dict[str, float]:
    """The five terms of one step (``heading_error`` in rad)."""
    if crash:
        clearance = -config.collision_penalty
    elif d_min < config.clearance_threshold:
        clearance = config.clearance_scale * (d_min - config.clearance_threshold)
    else:
        clearance = 0.0
    return {
        "clearance": float(clearance),
        "progress": float(config.progress_scale * (goal_distance_before - goal_distance)),
        "goal": float(config.goal_reward if success and not crash else 0.0),
        "heading": float(config.heading_scale * math.cos(heading_error)),
        "step": float(-config.step_cost - (config.timeout_penalty if timeout else 0.0)),
    }
