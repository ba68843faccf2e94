"""Multi-obstacle tracking: constant-velocity Kalman tracks with Hungarian association.

State of track j in the world frame: ``x = [p_x, p_y, v_x, v_y]``. Over a period dt
(simulated time, never wall-clock time):

    predict:  x <- F x,  P <- F P F^T + Q,   F = [[I, dt I], [0, I]],
              Q = q^2 [[dt^4/4 I, dt^3/2 I], [dt^3/2 I, dt^2 I]]   (white-acceleration model)
    update:   z = H x + v,  H = [I 0],  R = sigma^2 I,
              K = P H^T (H P H^T + R)^-1,  x <- x + K (z - H x),  P <- (I - K H) P

Association (Kuhn-Munkres): the cost of pairing track j with detection i is the distance
between the track's predicted position and the detection;
``scipy.optimize.linear_sum_assignment`` picks the minimum-cost assignment and pairs
costlier than ``gate`` are rejected. Unmatched detections start tentative tracks (zero
velocity, large velocity variance); a track is confirmed after ``confirm_hits`` updates
and deleted after ``max_misses`` consecutive missed frames. All tracks are predicted
and updated together with batched numpy (no loop over tracks).

``relative_states`` expresses the tracks in the robot frame, the form the risk module and
the policy consume.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["MultiObstacleTracker", "TrackSet", "relative_states", "to_world"]


@dataclass(frozen=True)
class TrackSet:
    """Confirmed tracks (world frame)."""

    ids: np.ndarray  # (T,)
    positions: np.ndarray  # (T, 2)
    velocities: np.ndarray  # (T, 2)
    radii: np.ndarray  # (T,)


def to_world(points, pose) -> np.ndarray:
    """Sensor/robot-frame points (N, 2) to the world frame for a pose (x, y, theta)."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    pts = np.asarray(points, dtype=np.float64)
    out = np.empty((len(pts), 2))
    out[:, 0] = pose[0] + c * pts[:, 0] - s * pts[:, 1]
    out[:, 1] = pose[1] + s * pts[:, 0] + c * pts[:, 1]
    return out


def relative_states(positions, velocities, pose, robot_velocity) -> tuple[np.ndarray, np.ndarray]:
    """World-frame obstacle positions/velocities as robot-frame relative position and velocity.

    One robot: positions (N, 2), pose (3,) = (x, y, theta), robot_velocity (2,) (its
    world-frame velocity vector). Batched: (B, N, 2), (B, 3) and (B, 2).
    """
    pose = np.asarray(pose, dtype=np.float64)
    c, s = np.cos(pose[..., 2])[..., None], np.sin(pose[..., 2])[..., None]
    robot_velocity = np.asarray(robot_velocity, dtype=np.float64)
    w = np.stack([np.asarray(positions, dtype=np.float64) - pose[..., None, :2],
                  np.asarray(velocities, dtype=np.float64) - robot_velocity[..., None, :]])
    out = np.empty(w.shape)  # both rotated by -theta in one pass: (2, ..., N, 2)
    out[..., 0] = c * w[..., 0] + s * w[..., 1]
    out[..., 1] = -s * w[..., 0] + c * w[..., 1]
    return out[0], out[1]


class MultiObstacleTracker:
    """Track disc obstacles from per-frame detections (world frame)."""

    def __init__(self, dt: float, gate: float = 0.6, accel_std: float = 2.0, meas_std: float = 0.05,
                 confirm_hits: int = 2, max_misses: int = 3, init_speed_std: float = 1.5):
        if dt <= 0 or gate <= 0 or meas_std <= 0 or accel_std < 0:
            raise ValueError(f"dt={dt}, gate={gate}, meas_std={meas_std} must be > 0 and accel_std={accel_std} >= 0")
        if confirm_hits < 1 or max_misses < 0:
            raise ValueError(f"confirm_hits={confirm_hits} must be >= 1 and max_misses={max_misses} >= 0")
        self.dt, self.gate = dt, gate
        self.confirm_hits, self.max_misses = confirm_hits, max_misses
        eye = np.eye(2)
        self.F = np.block([[eye, dt * eye], [np.zeros((2, 2)), eye]])
        self.Q = accel_std**2 * np.block([[dt**4 / 4 * eye, dt**3 / 2 * eye], [dt**3 / 2 * eye, dt**2 * eye]])
        self.R = meas_std**2 * eye
        self.P0 = np.diag([meas_std**2, meas_std**2, init_speed_std**2, init_speed_std**2])
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self.x = np.zeros((0, 4))
        self.P = np.zeros((0, 4, 4))
        self.ids = np.zeros(0, dtype=np.int64)
        self.hits = np.zeros(0, dtype=np.int64)
        self.misses = np.zeros(0, dtype=np.int64)
        self.radius = np.zeros(0)
        self._next_id = 0

    def update(self, detections, radii=None) -> TrackSet:
        """One frame: predict all tracks, associate ``detections`` (N, 2), update, birth, death."""
        z = np.asarray(detections, dtype=np.float64).reshape(-1, 2)
        if not np.isfinite(z).all():
            raise ValueError("detections contain NaN or inf")
        r = np.zeros(len(z)) if radii is None else np.asarray(radii, dtype=np.float64).reshape(-1)
        # predict
        self.x = self.x @ self.F.T
        self.P = self.F @ self.P @ self.F.T + self.Q
        # associate
        matched_t = matched_d = np.zeros(0, dtype=np.int64)
        if len(self.x) and len(z):
            cost = np.sqrt(((self.x[:, None, :2] - z[None]) ** 2).sum(-1))  # (T, N)
            rows, cols = linear_sum_assignment(np.where(cost > self.gate, 1e6, cost))
            ok = cost[rows, cols] <= self.gate
            matched_t, matched_d = rows[ok], cols[ok]
        # update matched tracks together
        any_matched = len(matched_t) > 0
        if len(matched_t) == len(self.x):  # every track matched (rows come sorted): no gathers
            matched_t = slice(None)
        if any_matched:
            P = self.P[matched_t]
            S = P[:, :2, :2] + self.R
            K = P[:, :, :2] @ np.linalg.inv(S)  # (M, 4, 2)
            x = self.x[matched_t]
            self.x[matched_t] = x + (K @ (z[matched_d] - x[:, :2])[..., None])[..., 0]
            P = P - K @ P[:, :2, :]
            self.P[matched_t] = 0.5 * (P + np.swapaxes(P, 1, 2))
            self.radius[matched_t] = 0.7 * self.radius[matched_t] + 0.3 * r[matched_d]
        self.hits[matched_t] += 1  # matched_t holds each track at most once
        self.misses += 1
        self.misses[matched_t] = 0
        # death
        alive = self.misses <= self.max_misses
        if not alive.all():
            self.x, self.P, self.ids = self.x[alive], self.P[alive], self.ids[alive]
            self.hits, self.misses, self.radius = self.hits[alive], self.misses[alive], self.radius[alive]
        # birth
        if len(matched_d) < len(z):
            new = np.setdiff1d(np.arange(len(z)), matched_d, assume_unique=True)
            k = len(new)
            self.x = np.concatenate([self.x, np.concatenate([z[new], np.zeros((k, 2))], 1)])
            self.P = np.concatenate([self.P, np.broadcast_to(self.P0, (k, 4, 4))])
            self.ids = np.concatenate([self.ids, self._next_id + np.arange(k)])
            self._next_id += k
            self.hits = np.concatenate([self.hits, np.ones(k, dtype=np.int64)])
            self.misses = np.concatenate([self.misses, np.zeros(k, dtype=np.int64)])
            self.radius = np.concatenate([self.radius, r[new]])
        return self.confirmed()

    def confirmed(self) -> TrackSet:
        """Tracks updated at least ``confirm_hits`` times (coasting ones included)."""
        ok = self.hits >= self.confirm_hits  # boolean indexing copies
        x = self.x[ok]
        return TrackSet(self.ids[ok], x[:, :2], x[:, 2:], self.radius[ok])
