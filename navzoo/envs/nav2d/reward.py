"""Reward of DynamicObstacleNav (Eq. 6 of the nav_risk paper), batched over worlds.

    R = R_goal + R_dtg + R_htg + R_action + R_smooth + R_collision - time_cost

* R_goal = +goal_reward when the goal is reached; R_collision = -collision_penalty.
* R_dtg = +dtg_reward when the distance to goal decreased this step (Eq. 7).
* R_htg = +htg_reward when |heading error| decreased or is within ``htg_cone``.
* R_action = -action_penalty when the robot spins in place (v < spin_speed) or reverses;
  the paper conditions this term on the signs of v and w.
* R_smooth = -smooth_penalty |(dv/v_max, dw/w_max)| on the change of the commanded twist.
"""

from __future__ import annotations

import numpy as np

__all__ = ["reward_terms"]


def reward_terms(cfg, dtg, prev_dtg, heading_err, prev_heading_err, v, cmd, prev_cmd, success, collision):
    """Each term of Eq. 6 as a (B,) array, keyed by name; their sum is the reward."""
    abs_err, prev_abs = np.abs(heading_err), np.abs(prev_heading_err)
    dv = (cmd[:, 0] - prev_cmd[:, 0]) / cfg.v_max
    dw = (cmd[:, 1] - prev_cmd[:, 1]) / cfg.w_max
    return {
        "goal": cfg.goal_reward * success,
        "collision": -cfg.collision_penalty * collision,
        "dtg": cfg.dtg_reward * (dtg < prev_dtg),
        "htg": cfg.htg_reward * ((abs_err < prev_abs) | (abs_err <= cfg.htg_cone)),
        "action": -cfg.action_penalty * (v < cfg.spin_speed),
        "smooth": -cfg.smooth_penalty * np.sqrt(dv * dv + dw * dw),
        "time": np.full(dtg.shape, -cfg.time_cost),
    }
