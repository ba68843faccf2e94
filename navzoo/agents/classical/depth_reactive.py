"""A scripted depth-reactive controller for QuadDepthAvoid-v1: steer away from the nearest depth.

From the depth image it takes a horizontal band around the horizon (rows ``band`` as
fractions of the height, above most of the ground seen in the lower rows) and the
per-column minimum depth ``c_j`` (normalised), eroded over ``width`` columns so a
column only counts as open when the vehicle fits. With ``d* = min_j c_j``:

- ``d* < danger``: turn away from the nearest depth at a yaw-rate action scaled by the
  urgency ``(danger - d*) / (danger - stop)`` (at least 0.5), at low speed. When the
  nearest depth is dead ahead (within ``centre`` rad) the side is the one already
  turning to (the recurrent ``state`` of ``predict``), or at the onset the side of the
  most open column (the deepest ``c_j``; a gap in a wall), so the vehicle does not
  dither in front of a wall;
- otherwise: steer to the open column (``c_j > clear``) whose direction is closest to
  the goal bearing, ``k_bearing`` per rad, at a speed rising with ``d*``; with no open
  column, or the goal outside the field of view, turn toward the goal. The speed
  action rises from -1 with ``d*`` up to ``2 max_speed - 1``.

Columns left of the image centre are to the vehicle's left; a positive yaw-rate action
turns left. It is the classical baseline of the quad levels, not a learned agent, and
reads the observation through the env's ``state_layout``, so it imports no env.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DepthReactiveController"]


class DepthReactiveController:
    """Reactive obstacle avoidance from a depth image, with the SB3 ``predict`` call."""

    def __init__(self, state_layout: list[str], danger: float = 0.15, stop: float = 0.08, clear: float = 0.45,
                 k_bearing: float = 2.0, band: tuple[float, float] = (0.3, 0.55), width: int = 17,
                 fov: float = 90.0, max_speed: float = 0.6, centre: float = 0.15):
        if "goal_bearing" not in state_layout:
            raise ValueError(f"state_layout has no 'goal_bearing' entry; got {state_layout}")
        if not 0.0 < stop < danger < 1.0:
            raise ValueError(f"need 0 < stop < danger < 1 (normalised depth); got stop={stop}, danger={danger}")
        if not 0.0 <= band[0] < band[1] <= 1.0:
            raise ValueError(f"band={band!r} must be (top, bottom) fractions with 0 <= top < bottom <= 1")
        self.bearing_index = state_layout.index("goal_bearing")
        self.n_actions = 3 if "prev_climb_action" in state_layout else 2
        if width < 1:
            raise ValueError(f"width={width!r} must be at least one column")
        self.danger, self.stop, self.clear, self.k_bearing, self.band = danger, stop, clear, k_bearing, band
        self.width, self.half_fov, self.max_speed = int(width), np.radians(fov) / 2.0, float(max_speed)
        self.centre = float(centre)

    @classmethod
    def from_env(cls, env, **kwargs) -> DepthReactiveController:
        layout = getattr(env.unwrapped, "state_layout", None)
        if layout is None:
            raise ValueError(f"{env} has no state_layout; the depth-reactive controller needs QuadDepthAvoid-v1")
        return cls(layout, **kwargs)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """Actions (B, n) or (n,) for a Dict observation, one or batched; returns (action, state)."""
        depth = np.asarray(observation["depth"])
        single = depth.ndim == 3
        depth = depth[..., -1:, :, :]  # the newest image of a stack (depth_frames > 1)
        scale = 255.0 if depth.dtype == np.uint8 else 1.0
        depth = np.atleast_3d(depth.reshape((-1, *depth.shape[-2:]))).astype(np.float64) / scale
        bearing = np.atleast_2d(np.asarray(observation["state"], dtype=np.float64))[:, self.bearing_index] * np.pi
        h, w = depth.shape[1:]
        rows = slice(int(self.band[0] * h), max(int(self.band[1] * h), int(self.band[0] * h) + 1))
        raw = depth[:, rows, :].min(axis=1)  # (B, W)
        pad = self.width // 2
        padded = np.pad(raw, ((0, 0), (pad, pad)), mode="edge")
        columns = np.lib.stride_tricks.sliding_window_view(padded, self.width, axis=1).min(axis=2)
        # direction of each column, positive to the left
        angles = -np.arctan(((np.arange(w) + 0.5) / w * 2.0 - 1.0) * np.tan(self.half_fov))
        nearest = raw.min(axis=1)
        deepest = angles[columns.argmax(axis=1)]
        urgency = np.clip((self.danger - nearest) / (self.danger - self.stop), 0.0, 1.0)
        danger = nearest < self.danger
        side = np.zeros(len(nearest)) if state is None else np.asarray(state, dtype=np.float64).reshape(-1).copy()
        if episode_start is not None:
            side[np.asarray(episode_start, dtype=bool).reshape(-1)] = 0.0
        nearest_angle = angles[raw.argmin(axis=1)]
        toward_open = np.where(deepest >= 0.0, 1.0, -1.0)
        ahead = np.where(side != 0.0, side, toward_open)  # obstacle dead ahead: keep the side taken
        side = np.where(danger, np.where(np.abs(nearest_angle) < self.centre, ahead, -np.sign(nearest_angle)), 0.0)
        away = side * np.maximum(urgency, 0.5)
        cost = np.where(columns > self.clear, np.abs(angles[None] - bearing[:, None]), np.inf)
        has_open = np.isfinite(cost).any(axis=1) & (np.abs(bearing) < self.half_fov + 0.3)
        target = np.where(has_open, angles[np.argmin(cost, axis=1)], bearing)
        yaw = np.where(danger, away, np.clip(self.k_bearing * target, -1.0, 1.0))
        free = np.clip((nearest - self.stop) / (self.clear - self.stop), 0.0, 1.0)
        speed = np.where(danger, -1.0, -1.0 + 2.0 * self.max_speed * free)
        action = np.zeros((len(nearest), self.n_actions), dtype=np.float32)
        action[:, 0], action[:, 1] = speed, yaw
        return (action[0] if single else action), side
