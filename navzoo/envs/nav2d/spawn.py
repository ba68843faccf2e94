"""Spawning one world: boxes, robot start, goal, poles and obstacles without overlap.

Objects are placed in that order by rejection sampling: candidates are drawn in batches
of 16 from the world's generator and the first one that keeps every required gap to the
walls and to what is already placed is taken. Boxes keep a passage wider than any disc
to the walls and to each other. Obstacles keep ``spawn_clearance`` (plus both radii) from
the robot start, 0.5 m from the goal and 0.1 m from each other and from static structure;
the goal keeps the robot's radius + 0.1 m from boxes and is at least ``min_goal_distance``
from the start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.core.geometry import point_box_distance

__all__ = ["SpawnedWorld", "spawn_world"]

_BATCH = 16
_MAX_BATCHES = 200


@dataclass
class SpawnedWorld:
    """Initial state of one world (world frame, metres and radians)."""

    robot_pos: np.ndarray  # (2,)
    robot_theta: float
    goal: np.ndarray  # (2,)
    boxes: np.ndarray  # (K, 4) [xmin, ymin, xmax, ymax]
    poles: np.ndarray  # (P, 2)
    obstacle_pos: np.ndarray  # (M, 2)
    obstacle_vel: np.ndarray  # (M, 2)
    obstacle_speed: np.ndarray  # (M,)
    obstacle_radius: np.ndarray  # (M,)
    waypoint: np.ndarray  # (M, 2)


def _sample_point(rng, what, margin, arena, centers, min_dist, boxes, box_gap, extra=None):
    """First candidate in [margin, arena - margin]^2 keeping the gaps; raises if none."""
    for _ in range(_MAX_BATCHES):
        cand = rng.uniform(margin, arena - margin, size=(_BATCH, 2))
        ok = np.ones(_BATCH, dtype=bool)
        if len(centers):
            d = np.sqrt(((cand[:, None, :] - centers[None]) ** 2).sum(-1))
            ok &= (d >= min_dist[None]).all(1)
        if len(boxes):
            ok &= (point_box_distance(cand, boxes[None])[0] >= box_gap).all(1)
        if extra is not None:
            ok &= extra(cand)
        if ok.any():
            return cand[int(np.argmax(ok))]
    raise RuntimeError(
        f"could not place the {what} after {_BATCH * _MAX_BATCHES} tries; "
        "the arena is too crowded for this config (fewer obstacles, boxes or poles, or less clearance)"
    )


def _sample_boxes(rng, cfg):
    boxes = np.zeros((cfg.num_static_boxes, 4))
    lo, hi = cfg.box_size
    # passages between boxes and walls stay wider than any obstacle and the robot
    gap = max(0.6, 2.0 * cfg.obstacle_radius[1] + 0.1, 2.0 * cfg.robot_radius + 0.1)
    for k in range(cfg.num_static_boxes):
        for _ in range(_MAX_BATCHES):
            size = rng.uniform(lo, hi, size=2)
            corner = rng.uniform(gap, cfg.arena_size - gap - size, size=2)
            box = np.concatenate([corner, corner + size])
            others = boxes[:k]
            if not len(others) or (
                (box[0] > others[:, 2] + gap)
                | (box[2] < others[:, 0] - gap)
                | (box[1] > others[:, 3] + gap)
                | (box[3] < others[:, 1] - gap)
            ).all():
                boxes[k] = box
                break
        else:
            raise RuntimeError(f"could not place static box {k}; reduce num_static_boxes or box_size")
    return boxes


def spawn_world(rng: np.random.Generator, cfg) -> SpawnedWorld:
    """Draw one world from ``rng`` following ``cfg`` (a ``NavConfig``)."""
    arena, rr = cfg.arena_size, cfg.robot_radius
    boxes = _sample_boxes(rng, cfg)
    none2, none1 = np.zeros((0, 2)), np.zeros(0)
    start = _sample_point(rng, "robot start", rr + 0.3, arena, none2, none1, boxes, rr + 0.3)
    theta = float(rng.uniform(-np.pi, np.pi))

    def far_from_start(cand):
        return np.sqrt(((cand - start) ** 2).sum(-1)) >= cfg.min_goal_distance

    goal = _sample_point(rng, "goal", rr + 0.1, arena, none2, none1, boxes, rr + 0.1, far_from_start)

    centers = [start, goal]
    gaps = [rr + 0.5, 0.5]
    poles = np.zeros((cfg.num_poles, 2))
    for k in range(cfg.num_poles):
        poles[k] = _sample_point(
            rng, f"pole {k}", cfg.pole_radius + 0.3, arena, np.array(centers),
            np.array(gaps) + cfg.pole_radius, boxes, cfg.pole_radius + 0.3,
        )
        centers.append(poles[k])
        gaps.append(cfg.pole_radius + 0.3)

    m = cfg.num_obstacles
    radius = rng.uniform(*cfg.obstacle_radius, size=m)
    pos = np.zeros((m, 2))
    base_gaps = np.array([rr + cfg.spawn_clearance, 0.5] + [cfg.pole_radius + 0.1] * cfg.num_poles)
    for j in range(m):
        placed_r = radius[:j] + 0.1
        min_dist = np.concatenate([base_gaps, placed_r]) + radius[j]
        all_centers = np.concatenate([np.array(centers), pos[:j]])
        pos[j] = _sample_point(
            rng, f"obstacle {j}", radius[j] + 0.05, arena, all_centers, min_dist, boxes, radius[j] + 0.1
        )
    heading = rng.uniform(0.0, 2.0 * np.pi, size=m)
    speed = cfg.obstacle_speed * (1.0 + cfg.obstacle_speed_jitter * rng.uniform(-1.0, 1.0, size=m))
    if cfg.obstacle_motion == "static":
        speed = np.zeros(m)
    vel = speed[:, None] * np.stack([np.cos(heading), np.sin(heading)], -1)
    margin = cfg.obstacle_radius[1] + 0.1
    waypoint = rng.uniform(margin, arena - margin, size=(m, 2))
    return SpawnedWorld(start, theta, goal, boxes, poles, pos, vel, speed, radius, waypoint)
