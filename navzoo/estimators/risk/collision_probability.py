"""Collision probability (CP) of tracked obstacles: the nav_risk paper's risk-perception module.

For obstacle i with robot-frame relative position p_i, relative velocity u_i, radius r_i
and the robot radius r_r:

* boundary distance ``d_i = |p_i| - r_i - r_r``;
* time to collision ``t_i = d_i / c_i`` with the closing speed ``c_i = -(p_i . u_i) / |p_i|``;
  ``t_i = inf`` when the obstacle is not closing in (c_i <= 0), 0 when in contact;
* time-based probability ``P_t = min(1, dt_ref / t_i)`` (0 for t_i = inf), dt_ref = 0.15 s;
* distance-based probability ``P_d = clip((r_max - d_i) / (r_max - r_min), 0, 1)`` over
  the sensing band [r_min, r_max];
* ``CP_i = a P_t + (1 - a) P_d`` with a = 0.5;
* the situation is dangerous (paper Eq. 1) when ``min_i d_i < d_s``, the safety radius.

``risk_features`` batches this over worlds and obstacles and returns the K highest-CP
obstacles, sorted by CP descending and zero-padded, as (rel_x, rel_y, rel_vx, rel_vy, CP)
with positions divided by ``position_scale`` and velocities by ``velocity_scale`` (then
clipped to [-1, 1]) so they can enter a policy's observation directly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RiskParams", "collision_probability", "risk_features"]


@dataclass(frozen=True)
class RiskParams:
    """Constants of the CP formulas (all configurable; defaults from spec/nav_risk.md)."""

    dt_ref: float = 0.15  # s
    r_min: float = 0.1  # m, sensing band lower edge (P_d = 1 inside)
    r_max: float = 2.5  # m, sensing band upper edge (P_d = 0 beyond)
    a: float = 0.5  # weight of P_t
    safety_radius: float = 0.5  # m, d_s of Eq. 1
    position_scale: float = 3.5  # m, feature normalisation (the laser range)
    velocity_scale: float = 3.0  # m/s, feature normalisation

    def __post_init__(self):
        if not (self.dt_ref > 0 and 0 <= self.a <= 1 and self.r_max > self.r_min >= 0):
            raise ValueError(
                f"need dt_ref > 0, 0 <= a <= 1 and r_max > r_min >= 0; got dt_ref={self.dt_ref}, a={self.a}, "
                f"r_min={self.r_min}, r_max={self.r_max}"
            )
        if self.safety_radius < 0 or self.position_scale <= 0 or self.velocity_scale <= 0:
            raise ValueError("safety_radius must be >= 0 and the feature scales > 0")


def collision_probability(rel_pos, rel_vel, radius, robot_radius: float, params: RiskParams = RiskParams()):
    """Per-obstacle (cp, p_t, p_d, ttc, distance) arrays of shape (...,) for inputs (..., 2)."""
    p = np.asarray(rel_pos, dtype=np.float64)
    u = np.asarray(rel_vel, dtype=np.float64)
    norm = np.sqrt((p * p).sum(-1))
    dist = norm - np.asarray(radius, dtype=np.float64) - robot_radius
    closing = -(p * u).sum(-1) / np.maximum(norm, 1e-9)
    with np.errstate(divide="ignore", invalid="ignore"):
        ttc = np.where(closing > 0, np.maximum(dist, 0.0) / closing, np.inf)
    ttc = np.where(dist <= 0, 0.0, ttc)
    with np.errstate(divide="ignore"):
        p_t = np.where(np.isinf(ttc), 0.0, np.minimum(1.0, params.dt_ref / np.maximum(ttc, 1e-12)))
    p_d = np.clip((params.r_max - dist) / (params.r_max - params.r_min), 0.0, 1.0)
    cp = params.a * p_t + (1.0 - params.a) * p_d
    return cp, p_t, p_d, ttc, dist


def risk_features(rel_pos, rel_vel, radius, valid, robot_radius: float, k: int, params: RiskParams = RiskParams()):
    """Top-K features (B, K, 5), cp_max (B,) and danger flags (B,) for (B, M) obstacles.

    ``valid`` (B, M) masks obstacles that are tracked / within sensing range.
    """
    rel_pos = np.asarray(rel_pos, dtype=np.float64)
    b = rel_pos.shape[0]
    feats = np.zeros((b, k, 5))
    if rel_pos.shape[1] == 0 or k == 0:
        return feats, np.zeros(b), np.zeros(b, dtype=bool)
    cp, _, _, _, dist = collision_probability(rel_pos, rel_vel, radius, robot_radius, params)
    cp = np.where(valid, cp, -1.0)
    order = np.argsort(-cp, axis=1, kind="stable")[:, :k]  # highest CP first
    take = np.take_along_axis
    top_cp = take(cp, order, 1)
    present = top_cp >= 0
    rows = np.stack([
        take(rel_pos[..., 0], order, 1) / params.position_scale,
        take(rel_pos[..., 1], order, 1) / params.position_scale,
        take(np.asarray(rel_vel)[..., 0], order, 1) / params.velocity_scale,
        take(np.asarray(rel_vel)[..., 1], order, 1) / params.velocity_scale,
        np.maximum(top_cp, 0.0),
    ], -1)
    rows[..., :4] = np.clip(rows[..., :4], -1.0, 1.0)
    m = min(k, order.shape[1])
    feats[:, :m] = np.where(present[..., None], rows, 0.0)
    cp_max = np.maximum(cp.max(1), 0.0)
    danger = (np.where(valid, dist, np.inf) < params.safety_radius).any(1)
    return feats, cp_max, danger
