"""Motion models of the disc obstacles, batched over worlds (B) and obstacles (M).

Each model advances positions by one control period ``dt`` with explicit Euler (velocities
are constant within the period) and then keeps every disc inside the arena and out of the
static boxes and poles by reflection. Randomness comes in as a block of uniforms
``u`` (B, M, 3) drawn by the caller from each world's own generator, so a world's
trajectory only depends on its own seed.

* ``linear``: constant velocity; the heading is re-drawn uniformly as a Poisson event of
  rate ``1 / heading_change_interval``; reflection at walls and static structure.
* ``random_waypoint``: head at the nominal speed to a waypoint drawn uniformly in the
  arena; a new one on arrival (or, rarely, at random, so a waypoint hidden behind a box
  does not pin an obstacle forever).
* ``social_force`` (Helbing & Molnar 1995): the waypoint's desired velocity v0 is tracked
  with relaxation time tau, ``dv/dt = (v0 - v) / tau + sum_j A exp((r_i + r_j - d_ij) / B) n_ij``,
  the sum running over the other obstacles, the robot and the four walls; the speed is
  capped at 1.3 x the nominal speed.
* ``static``: obstacles do not move.
"""

from __future__ import annotations

import numpy as np

from navzoo.core.geometry import point_box_distance

__all__ = ["step_obstacles", "contain"]


def _unit(vec):
    norm = np.sqrt((vec * vec).sum(-1, keepdims=True))
    return np.divide(vec, norm, out=np.zeros_like(vec), where=norm > 1e-12), norm[..., 0]


def _new_waypoints(waypoint, pos, speed, u, cfg):
    _, dist = _unit(waypoint - pos)
    reached = dist < np.maximum(speed * cfg.dt, 0.1)
    stuck = u[..., 0] < cfg.dt / (5.0 * cfg.heading_change_interval)
    margin = cfg.obstacle_radius[1] + 0.1
    fresh = margin + (cfg.arena_size - 2.0 * margin) * u[..., 1:3]
    return np.where((reached | stuck)[..., None], fresh, waypoint)


def _social_acceleration(pos, vel, radius, desired, robot_pos, cfg):
    strength, length = cfg.social_force_strength, cfg.social_force_range
    acc = (desired - vel) / cfg.relaxation_time
    if pos.shape[1] > 1:
        n, d = _unit(pos[:, :, None, :] - pos[:, None, :, :])  # (B, M, M)
        mag = strength * np.exp((radius[:, :, None] + radius[:, None, :] - d) / length)
        idx = np.arange(pos.shape[1])
        mag[:, idx, idx] = 0.0
        acc = acc + (mag[..., None] * n).sum(2)
    n, d = _unit(pos - robot_pos[:, None, :])
    acc = acc + strength * np.exp((radius + cfg.robot_radius - d) / length)[..., None] * n
    walls = np.stack([pos[..., 0], pos[..., 1], cfg.arena_size - pos[..., 0], cfg.arena_size - pos[..., 1]], -1)
    push = strength * np.exp((radius[..., None] - walls) / length)  # (B, M, 4)
    acc = acc + np.stack([push[..., 0] - push[..., 2], push[..., 1] - push[..., 3]], -1)
    return acc


def contain(pos, vel, radius, arena_size, boxes, poles, pole_radius):
    """Reflect discs off the walls, the boxes (B, K, 4) and the poles (B, P, 2).

    Returns new (pos, vel) arrays; the inputs are left untouched. Discs are pushed out of
    boxes and poles along the contact normal (velocity mirrored if moving inward).
    """
    if boxes.shape[1]:
        dist, normal = point_box_distance(pos, boxes[:, None])  # (B, M, K)
        depth = np.maximum(radius[..., None] - dist, 0.0)
        pos = pos + (depth[..., None] * normal).sum(2)
        vn = np.minimum((vel[:, :, None, :] * normal).sum(-1), 0.0) * (depth > 0)
        vel = vel - 2.0 * (vn[..., None] * normal).sum(2)
    if poles.shape[1]:
        normal, dist = _unit(pos[:, :, None, :] - poles[:, None, :, :])  # (B, M, P)
        depth = np.maximum(radius[..., None] + pole_radius - dist, 0.0)
        pos = pos + (depth[..., None] * normal).sum(2)
        vn = np.minimum((vel[:, :, None, :] * normal).sum(-1), 0.0) * (depth > 0)
        vel = vel - 2.0 * (vn[..., None] * normal).sum(2)
    # walls last: they are hard limits even where a box squeezes a disc against them
    lo = radius[..., None]
    hi = arena_size - lo
    below, above = pos < lo, pos > hi
    pos = np.where(below, 2.0 * lo - pos, np.where(above, 2.0 * hi - pos, pos))
    pos = np.minimum(np.maximum(pos, lo), hi)
    speed = np.abs(vel)
    vel = np.where(below, speed, np.where(above, -speed, vel))
    return pos, vel


def step_obstacles(pos, vel, speed, radius, waypoint, u, robot_pos, boxes, poles, cfg):
    """Advance obstacles one control period; returns new (pos, vel, waypoint) arrays."""
    model = cfg.obstacle_motion
    if model == "static" or pos.shape[1] == 0:
        return pos.copy(), np.zeros_like(vel), waypoint
    if model == "linear":
        redraw = u[..., 0] < cfg.dt / cfg.heading_change_interval
        heading = 2.0 * np.pi * u[..., 1]
        vel = vel.copy()
        vel[..., 0] = np.where(redraw, speed * np.cos(heading), vel[..., 0])
        vel[..., 1] = np.where(redraw, speed * np.sin(heading), vel[..., 1])
    else:
        waypoint = _new_waypoints(waypoint, pos, speed, u, cfg)
        direction, _ = _unit(waypoint - pos)
        desired = speed[..., None] * direction
        if model == "random_waypoint":
            vel = desired
        else:  # social_force
            vel = vel + cfg.dt * _social_acceleration(pos, vel, radius, desired, robot_pos, cfg)
            cap = 1.3 * speed
            norm = np.sqrt((vel * vel).sum(-1))
            vel = vel * np.where(norm > cap, cap / np.maximum(norm, 1e-12), 1.0)[..., None]
    pos = pos + cfg.dt * vel
    pos, vel = contain(pos, vel, radius, cfg.arena_size, boxes, poles, cfg.pole_radius)
    return pos, vel, waypoint
