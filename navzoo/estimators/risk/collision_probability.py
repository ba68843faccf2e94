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
clipped to [-1, 1]) so they can enter a policy's observation directly. It runs as one
numba kernel per call (``backend="numba"``, the default: the wrappers call it every env step,
where the ~40 small numpy calls of ``backend="numpy"`` cost ~10x more); the numpy version
stays as the tested reference and the two give the same floating-point values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["RiskParams", "collision_probability", "risk_features"]


@dataclass(frozen=True)
class RiskParams:
    """Constants of the CP formulas (all configurable; defaults from docs/papers/nav_risk.md)."""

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
    px, py, ux, uy = p[..., 0], p[..., 1], u[..., 0], u[..., 1]
    norm = np.sqrt(px * px + py * py)
    dist = norm - np.asarray(radius, dtype=np.float64) - robot_radius
    closing = -(px * ux + py * uy) / np.maximum(norm, 1e-9)
    ttc = np.divide(np.maximum(dist, 0.0), closing, out=np.full(dist.shape, np.inf), where=closing > 0)
    ttc[dist <= 0] = 0.0
    p_t = np.minimum(1.0, params.dt_ref / np.maximum(ttc, 1e-12))  # 0 for ttc = inf
    p_d = np.clip((params.r_max - dist) / (params.r_max - params.r_min), 0.0, 1.0)
    cp = params.a * p_t + (1.0 - params.a) * p_d
    return cp, p_t, p_d, ttc, dist


def risk_features(rel_pos, rel_vel, radius, valid, robot_radius: float, k: int, params: RiskParams = RiskParams(),
                  backend: str = "numba"):
    """Top-K features (B, K, 5), cp_max (B,) and danger flags (B,) for (B, M) obstacles.

    ``valid`` (B, M) masks obstacles that are tracked / within sensing range. Ties in CP keep
    the obstacles' order (a stable sort).
    """
    if backend not in ("numba", "numpy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    if backend == "numpy" or not HAVE_NUMBA:
        return _risk_features_numpy(rel_pos, rel_vel, radius, valid, robot_radius, k, params)
    rel_pos = np.ascontiguousarray(rel_pos, dtype=np.float64)
    b, m = rel_pos.shape[:2]
    feats, cp_max, danger = np.zeros((b, k, 5)), np.zeros(b), np.zeros(b, dtype=np.bool_)
    if m and k:
        shape = (b, m)
        _risk_kernel(rel_pos, np.ascontiguousarray(rel_vel, dtype=np.float64),
                     np.ascontiguousarray(np.broadcast_to(radius, shape), dtype=np.float64),
                     np.ascontiguousarray(np.broadcast_to(valid, shape), dtype=np.bool_), float(robot_radius),
                     params.dt_ref, params.r_min, params.r_max, params.a, params.safety_radius,
                     params.position_scale, params.velocity_scale, feats, cp_max, danger)
    return feats, cp_max, danger


def _risk_features_numpy(rel_pos, rel_vel, radius, valid, robot_radius, k, params):
    """The numpy reference of ``risk_features``."""
    rel_pos = np.asarray(rel_pos, dtype=np.float64)
    b = rel_pos.shape[0]
    feats = np.zeros((b, k, 5))
    if rel_pos.shape[1] == 0 or k == 0:
        return feats, np.zeros(b), np.zeros(b, dtype=bool)
    cp, _, _, _, dist = collision_probability(rel_pos, rel_vel, radius, robot_radius, params)
    cp = np.where(valid, cp, -1.0)
    order = np.argsort(-cp, axis=1, kind="stable")[:, :k]  # highest CP first
    world = np.arange(b)[:, None]
    top_cp = cp[world, order]
    rows = np.empty((*order.shape, 5))
    rows[..., :2] = rel_pos[world, order] / params.position_scale
    rows[..., 2:4] = np.asarray(rel_vel, dtype=np.float64)[world, order] / params.velocity_scale
    np.clip(rows[..., :4], -1.0, 1.0, out=rows[..., :4])
    rows[..., 4] = np.maximum(top_cp, 0.0)
    feats[:, :order.shape[1]] = np.where((top_cp >= 0)[..., None], rows, 0.0)
    cp_max = np.maximum(cp.max(1), 0.0)
    danger = (np.where(valid, dist, np.inf) < params.safety_radius).any(1)
    return feats, cp_max, danger


if HAVE_NUMBA:
    import math

    import numba

    @numba.njit(cache=True)
    def _risk_kernel(pos, vel, radius, valid, robot_radius, dt_ref, r_min, r_max, a, safety, pscale, vscale,
                     feats, cp_max, danger):  # pragma: no cover - compiled
        nb, m = radius.shape
        k = feats.shape[1]
        cp = np.empty(m)
        order = np.empty(m, dtype=np.int64)
        for b in range(nb):
            best = 0.0
            for j in range(m):  # the same operations, in the same order, as collision_probability
                px, py, ux, uy = pos[b, j, 0], pos[b, j, 1], vel[b, j, 0], vel[b, j, 1]
                norm = math.sqrt(px * px + py * py)
                dist = norm - radius[b, j] - robot_radius
                closing = -(px * ux + py * uy) / max(norm, 1e-9)
                ttc = max(dist, 0.0) / closing if closing > 0 else math.inf
                if dist <= 0:
                    ttc = 0.0
                p_t = min(1.0, dt_ref / max(ttc, 1e-12))
                p_d = min(max((r_max - dist) / (r_max - r_min), 0.0), 1.0)
                cp[j] = a * p_t + (1.0 - a) * p_d if valid[b, j] else -1.0
                if valid[b, j]:
                    best = max(best, cp[j])
                    if dist < safety:
                        danger[b] = True
            cp_max[b] = best
            for j in range(m):  # stable insertion sort, highest CP first
                t = j
                while t > 0 and cp[order[t - 1]] < cp[j]:
                    order[t] = order[t - 1]
                    t -= 1
                order[t] = j
            for r in range(min(k, m)):
                j = order[r]
                if cp[j] < 0:
                    break
                feats[b, r, 0] = min(max(pos[b, j, 0] / pscale, -1.0), 1.0)
                feats[b, r, 1] = min(max(pos[b, j, 1] / pscale, -1.0), 1.0)
                feats[b, r, 2] = min(max(vel[b, j, 0] / vscale, -1.0), 1.0)
                feats[b, r, 3] = min(max(vel[b, j, 1] / vscale, -1.0), 1.0)
                feats[b, r, 4] = cp[j]
