"""Differential-drive (unicycle) robot kinematics, batched over worlds.

The control period is ``dt``. The commanded twist (v, w) is first limited by the
acceleration bounds, ``|v_t - v_{t-1}| <= a_max dt`` and ``|w_t - w_{t-1}| <= alpha_max dt``,
and then held constant over the period, so the robot drives an exact circular arc:

    theta' = theta + w dt
    [x', y'] = [x, y] + v dt sinc(w dt / 2) [cos(theta + w dt / 2), sin(theta + w dt / 2)]

(the chord of the arc, with sinc(z) = sin z / z, which is exact for any w including 0).
The arc integration lives in ``navzoo.core.motion`` (the estimators use the same model) and
is re-exported here.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.motion import integrate_unicycle

__all__ = ["action_to_twist", "limit_twist", "integrate_unicycle"]


def action_to_twist(action, v_min: float, v_max: float, w_max: float):
    """Map normalised actions (B, 2) in [-1, 1] to commanded (v, w) in physical units."""
    v = v_min + (action[:, 0] + 1.0) * 0.5 * (v_max - v_min)
    w = action[:, 1] * w_max
    return v, w


def limit_twist(v_prev, w_prev, v_cmd, w_cmd, a_max: float, alpha_max: float, dt: float):
    """Apply the acceleration limits to a commanded twist."""
    dv, dw = a_max * dt, alpha_max * dt
    v = v_prev + np.minimum(np.maximum(v_cmd - v_prev, -dv), dv)
    w = w_prev + np.minimum(np.maximum(w_cmd - w_prev, -dw), dw)
    return v, w
