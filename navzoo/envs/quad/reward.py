"""Reward of QuadDepthAvoid-v1: ``R = r_c + r_d + r_g + r_h + r_s`` (paper Eqs. 3-10), plus r_m (ours).

- r_c (Eqs. 4-5): with d_min the minimum depth of the central window, 0 when
  d_min >= threshold, ``clearance_scale (d_min - threshold)`` below it (the paper's
  (d_min - 50) in cm is clearance_scale = 100 per m; we default to 20), and
  ``-collision_penalty`` on a crash (collision, out of bounds or flip).
- r_d (Eq. 6): ``progress_scale (d_{t-1} - d_t)`` for the decrease of the goal distance.
- r_g (Eq. 7): ``goal_reward`` when the goal is reached.
- r_h (Eq. 8): ``heading_scale cos(angle between velocity and goal bearing)``.
- r_s (Eqs. 9-10): ``-step_cost`` each step and ``-timeout_penalty`` when the budget runs out.
- r_m (ours, not the paper's; off by default): with d_cpa the predicted closest approach to
  a mover's edge over the next ``mover_clearance_horizon`` seconds (vehicle extent removed;
  ``levels.mover_closest_approach``), ``mover_clearance_scale (d_cpa -
  mover_clearance_distance)`` below that distance, else 0, and 0 on the crash step (r_c
  already holds the penalty). It reads the simulator's mover states, so it is a training
  signal only: the observation, and so the trained policy, do not use them. Why: the
  level-4 collisions of every GRU-A3C model are mostly movers it had in view; the -200
  comes when they hit, often from the side after leaving the image, while r_c only sees
  the central window now. r_m puts a cost on being in a mover's path while it is still ahead.
"""

from __future__ import annotations

import math

from navzoo.envs.quad.config import QuadConfig

__all__ = ["reward_terms"]


def reward_terms(config: QuadConfig, *, d_min: float, goal_distance_before: float, goal_distance: float,
                 heading_error: float, success: bool, crash: bool, timeout: bool,
                 mover_approach: float = float("inf")) -> dict[str, float]:
    """The terms of one step (``heading_error`` in rad, ``mover_approach`` d_cpa in m)."""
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
        "mover": float(config.mover_clearance_scale * (mover_approach - config.mover_clearance_distance)
                       if config.mover_clearance_scale and not crash
                       and mover_approach < config.mover_clearance_distance else 0.0),
    }
