"""The dynamic window approach (Fox, Burgard & Thrun 1997) on the laser scan: the nav_risk
paper's "traditional method".

At every step, from the current twist (v, w) the window of reachable twists within one
control period is

    V_d = [v - a_max dt, v + a_max dt] x [w - alpha_max dt, w + alpha_max dt]

intersected with the speed limits. Each sampled twist is rolled out as a circular arc over
the horizon ``horizon`` (exact unicycle arcs, as in the env). Obstacles are the laser
returns (sector minima at the sector centre angles, robot frame), treated as static. A
twist is *admissible* when its arc keeps ``safety_margin`` clearance and the robot can still
stop before the nearest return: ``v <= sqrt(2 a_max (clearance - margin))``. Among the
admissible twists DWA maximises

    G(v, w) = alpha * heading(v, w) + beta * clearance(v, w) + gamma * velocity(v)

(heading: 1 - |goal bearing at the arc's end| / pi; clearance capped at ``clearance_cap``
and normalised; velocity: v / v_max). When no twist is admissible the robot stops and
turns in place toward the goal: this is where DWA "freezes" among moving obstacles, and
such episodes end as time-outs.

The planner reads the flat observation through the layout the env publishes and the
robot limits from ``env.unwrapped.config`` (``from_env``), so it imports no env.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.agents.classical.observation import as_batch, require_layout
from navzoo.core.angles import wrap_angle

__all__ = ["DynamicWindowApproach", "RobotLimits"]


@dataclass(frozen=True)
class RobotLimits:
    """Kinematic limits and sensor scale the planner needs (from the env config)."""

    v_min: float
    v_max: float
    w_max: float
    a_max: float
    alpha_max: float
    dt: float
    robot_radius: float
    laser_range: float
    arena_size: float

    @classmethod
    def from_config(cls, config) -> RobotLimits:
        return cls(**{f: float(getattr(config, f)) for f in cls.__dataclass_fields__})


class DynamicWindowApproach:
    """DWA local planner with SB3's ``predict`` call."""

    def __init__(self, layout: dict, limits: RobotLimits, horizon: float = 2.0, n_v: int = 7, n_w: int = 15,
                 alpha: float = 0.8, beta: float = 0.2, gamma: float = 0.1, safety_margin: float = 0.05,
                 clearance_cap: float = 1.0):
        require_layout(layout, ("sectors", "heading", "goal_distance", "velocity"))
        if horizon <= 0 or n_v < 2 or n_w < 2:
            raise ValueError(f"horizon={horizon}, n_v={n_v}, n_w={n_w} must be > 0, >= 2, >= 2")
        self.layout, self.limits = layout, limits
        self.horizon, self.n_v, self.n_w = horizon, n_v, n_w
        self.alpha, self.beta, self.gamma = alpha, beta, gamma
        self.safety_margin, self.clearance_cap = safety_margin, clearance_cap
        s = layout["sectors"].stop - layout["sectors"].start
        self.sector_angles = -np.pi + (np.arange(s) + 0.5) * (2 * np.pi / s)
        self.times = np.arange(1, int(round(horizon / limits.dt)) + 1) * limits.dt
        self.frozen_steps = 0  # steps on which no twist was admissible

    @classmethod
    def from_env(cls, env, **kwargs) -> DynamicWindowApproach:
        """Build from an env that exposes ``observation_layout`` and a ``config`` with the robot limits."""
        unwrapped = env.unwrapped
        layout = getattr(unwrapped, "observation_layout", None)
        config = getattr(unwrapped, "config", None)
        if layout is None or config is None:
            raise ValueError(f"{env} has no observation_layout/config; DWA needs a flat DynamicObstacleNav observation")
        return cls(layout, RobotLimits.from_config(config), **kwargs)

    def _plan(self, obs: np.ndarray) -> np.ndarray:
        lim = self.limits
        ranges = obs[self.layout["sectors"]] * lim.laser_range
        seen = ranges < lim.laser_range * 0.999
        pts = np.stack([ranges[seen] * np.cos(self.sector_angles[seen]),
                        ranges[seen] * np.sin(self.sector_angles[seen])], -1)  # (P, 2) robot frame
        dtg = float(obs[self.layout["goal_distance"]][0]) * np.sqrt(2.0) * lim.arena_size
        sin_e, cos_e = obs[self.layout["heading"]]
        goal = dtg * np.array([cos_e, sin_e])
        v0, w0 = obs[self.layout["velocity"]] * np.array([lim.v_max, lim.w_max])

        vs = np.linspace(max(lim.v_min, v0 - lim.a_max * lim.dt), min(lim.v_max, v0 + lim.a_max * lim.dt), self.n_v)
        ws = np.linspace(max(-lim.w_max, w0 - lim.alpha_max * lim.dt), min(lim.w_max, w0 + lim.alpha_max * lim.dt),
                         self.n_w)
        v, w = (a.ravel() for a in np.meshgrid(vs, ws, indexing="ij"))  # (K,)
        t = self.times[None, :]
        th = w[:, None] * t
        safe_w = np.where(np.abs(w) < 1e-9, 1.0, w)[:, None]
        x = np.where(np.abs(w[:, None]) < 1e-9, v[:, None] * t, v[:, None] / safe_w * np.sin(th))
        y = np.where(np.abs(w[:, None]) < 1e-9, 0.0, v[:, None] / safe_w * (1.0 - np.cos(th)))  # (K, T)
        if len(pts):
            d = np.sqrt((x[..., None] - pts[:, 0]) ** 2 + (y[..., None] - pts[:, 1]) ** 2)  # (K, T, P)
            clearance = d.min(axis=(1, 2)) - lim.robot_radius
        else:
            clearance = np.full(v.shape, np.inf)
        stop_ok = v <= np.sqrt(2.0 * lim.a_max * np.maximum(clearance - self.safety_margin, 0.0))
        admissible = (clearance > self.safety_margin) & stop_ok
        bearing_end = np.arctan2(goal[1] - y[:, -1], goal[0] - x[:, -1]) - th[:, -1]
        bearing_end = wrap_angle(bearing_end)
        heading = 1.0 - np.abs(bearing_end) / np.pi
        clear = np.minimum(clearance, self.clearance_cap) / self.clearance_cap
        speed = v / lim.v_max
        score = np.where(admissible, self.alpha * heading + self.beta * clear + self.gamma * speed, -np.inf)
        if not admissible.any():
            self.frozen_steps += 1
            bearing = np.arctan2(sin_e, cos_e)
            return np.array([lim.v_min if lim.v_min > 0 else 0.0, np.clip(2.0 * bearing, -lim.w_max, lim.w_max)])
        k = int(np.argmax(score))
        return np.array([v[k], w[k]])

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """Normalised actions for flat observations (D,) or (B, D); returns (action, state)."""
        obs, single = as_batch(observation)
        lim = self.limits
        twists = np.array([self._plan(o) for o in obs])
        a_v = 2.0 * (twists[:, 0] - lim.v_min) / (lim.v_max - lim.v_min) - 1.0
        action = np.stack([a_v, twists[:, 1] / lim.w_max], -1).clip(-1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state
