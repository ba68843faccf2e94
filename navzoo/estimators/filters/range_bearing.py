"""The range-bearing measurement of a point landmark from a planar pose, with its Jacobians.

For a pose ``(x, y, theta)`` and a landmark ``(l_x, l_y)``, with ``d = l - (x, y)`` and
``r = |d|``::

    z = (r, wrap(atan2(d_y, d_x) - theta))

    dz/dl    = [[ d_x / r,    d_y / r  ],          dz/dpose = [[-d_x / r,   -d_y / r,    0],
                [-d_y / r^2,  d_x / r^2]]                      [ d_y / r^2, -d_x / r^2, -1]]

(the measurement model of the seed's eq 35 and of RB-PHD-SLAM). Bearings are wrapped with
``navzoo.core.angles.wrap_angle`` to [-pi, pi). Batched: ``pose`` (..., 3) and
``landmark`` (..., 2) broadcast. The Jacobians are undefined at ``r = 0``, where
``range_bearing_jacobians`` raises; ``range_bearing`` returns bearing ``-theta`` there.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.angles import wrap_angle

from . import _checks

__all__ = ["range_bearing", "range_bearing_jacobians"]


def _offsets(pose, landmark):
    pose = _checks.vector(pose, "pose", 3)
    landmark = _checks.vector(landmark, "landmark", 2)
    _checks.batch_shape("landmark", pose.shape[:-1], landmark.shape[:-1])
    return pose, landmark[..., 0] - pose[..., 0], landmark[..., 1] - pose[..., 1]


def range_bearing(pose, landmark) -> np.ndarray:
    """``(range, bearing)`` (..., 2) of ``landmark`` (..., 2) seen from ``pose`` (..., 3)."""
    pose, dx, dy = _offsets(pose, landmark)
    return np.stack([np.hypot(dx, dy), wrap_angle(np.arctan2(dy, dx) - pose[..., 2])], axis=-1)


def range_bearing_jacobians(pose, landmark) -> tuple[np.ndarray, np.ndarray]:
    """``(dz/dlandmark (..., 2, 2), dz/dpose (..., 2, 3))`` of ``range_bearing``."""
    _, dx, dy = _offsets(pose, landmark)
    r2 = dx * dx + dy * dy
    if np.any(r2 == 0.0):
        raise ValueError("landmark coincides with pose: the range-bearing Jacobian is undefined at range 0")
    r = np.sqrt(r2)
    J_l = np.empty(dx.shape + (2, 2))
    J_l[..., 0, 0] = dx / r
    J_l[..., 0, 1] = dy / r
    J_l[..., 1, 0] = -dy / r2
    J_l[..., 1, 1] = dx / r2
    J_p = np.empty(dx.shape + (2, 3))
    J_p[..., :, :2] = -J_l
    J_p[..., 0, 2] = 0.0
    J_p[..., 1, 2] = -1.0
    return J_l, J_p
