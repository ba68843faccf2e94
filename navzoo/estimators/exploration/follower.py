"""Pure-pursuit path following for the exploration planners (issue 57; Coulter 1992).

The frontier and POMDP explorers plan a grid path; this turns it into a unicycle twist
``(v, w)`` each control step. With the robot at ``(x, y, theta)``, the lookahead point is the
first path point at least ``lookahead`` from the robot, searched from the path point nearest
the robot onwards (so the robot never aims backwards along the path). With ``alpha`` the
bearing of that point in the robot frame and ``L`` its distance, the arc through it has
curvature ``kappa = 2 sin(alpha) / L`` and the command is ``v = v_max``, ``w = v kappa``;
when ``|w|`` would exceed ``w_max`` both are scaled down so the arc is kept. A point more than
``rotate_angle`` off the heading is turned to on the spot (``v = 0``, ``w = +-w_max``, the
proportional part ``turn_gain * alpha`` clipped). ``done`` once the robot is within
``goal_tolerance`` of the path's last point; a path of one point is its goal.

Defaults (ours, from the issue's robot: v 0.7 m/s, w pi rad/s): lookahead 0.4 m, goal
tolerance 0.15 m, rotate in place beyond 60 deg, turn gain 2 per second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from navzoo.core.angles import wrap_angle_float

__all__ = ["PurePursuit", "Twist"]


class Twist(NamedTuple):
    """A command: ``v`` (m/s), ``w`` (rad/s), and ``done`` (the goal is reached)."""

    v: float
    w: float
    done: bool


@dataclass(frozen=True)
class PurePursuit:
    """Pure-pursuit follower (module docstring)."""

    v_max: float = 0.7
    w_max: float = math.pi
    lookahead: float = 0.4
    goal_tolerance: float = 0.15
    rotate_angle: float = math.radians(60.0)
    turn_gain: float = 2.0

    def __post_init__(self) -> None:
        for name in ("v_max", "w_max", "lookahead", "goal_tolerance", "turn_gain"):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0 and math.isfinite(value)
            if not ok:
                raise ValueError(f"{name}={value!r} must be a finite number > 0")
        if not (isinstance(self.rotate_angle, (int, float)) and 0.0 < self.rotate_angle <= math.pi):
            raise ValueError(f"rotate_angle={self.rotate_angle!r} must lie in (0, pi]")

    def command(self, pose, path) -> Twist:
        """The twist that follows ``path`` (P, 2) of world points from ``pose`` (x, y, theta)."""
        pose = np.asarray(pose, dtype=float)
        pts = np.asarray(path, dtype=float)
        if pose.shape != (3,) or not np.isfinite(pose).all():
            raise ValueError(f"pose must be 3 finite numbers, got {pose.tolist()}")
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0 or not np.isfinite(pts).all():
            raise ValueError(f"path must be a non-empty finite (P, 2) array, got shape {pts.shape}")
        d = np.hypot(pts[:, 0] - pose[0], pts[:, 1] - pose[1])
        if d[-1] <= self.goal_tolerance:
            return Twist(0.0, 0.0, True)
        nearest = int(np.argmin(d))
        ahead = np.flatnonzero(d[nearest:] >= self.lookahead)
        target = pts[nearest + ahead[0]] if len(ahead) else pts[-1]
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        dist = math.hypot(dx, dy)
        alpha = wrap_angle_float(math.atan2(dy, dx) - pose[2])
        if abs(alpha) > self.rotate_angle:
            w = max(-self.w_max, min(self.w_max, self.turn_gain * alpha))
            if abs(w) < 0.25 * self.w_max:  # keep turning decisively near the threshold
                w = math.copysign(0.25 * self.w_max, alpha)
            return Twist(0.0, w, False)
        kappa = 2.0 * math.sin(alpha) / max(dist, 1e-9)
        v = self.v_max
        w = v * kappa
        if abs(w) > self.w_max:
            v *= self.w_max / abs(w)
            w = math.copysign(self.w_max, w)
        return Twist(v, w, False)
