"""Pybullet bodies of a QuadDepthAvoid course (ground, trees, boxes, walls, movers)."""

from __future__ import annotations

import pybullet as p

from navzoo.envs.quad.levels import OBSTACLE_HEIGHT, Course

__all__ = ["build_world", "move_movers"]

_TREE = [0.35, 0.6, 0.3, 1.0]
_BOX = [0.6, 0.6, 0.65, 1.0]
_MOVER = [0.2, 0.4, 0.9, 1.0]
_GROUND = [0.8, 0.75, 0.65, 1.0]


def _cylinder(client: int, x: float, y: float, r: float, rgba) -> int:
    col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=OBSTACLE_HEIGHT, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_CYLINDER, radius=r, length=OBSTACLE_HEIGHT, rgbaColor=rgba,
                              physicsClientId=client)
    return p.createMultiBody(0.0, col, vis, [x, y, OBSTACLE_HEIGHT / 2], physicsClientId=client)


def _box(client: int, x: float, y: float, z: float, half, rgba) -> int:
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=client)
    return p.createMultiBody(0.0, col, vis, [x, y, z], physicsClientId=client)


def build_world(client: int, course: Course) -> list[int]:
    """Create the ground and the course's obstacles; returns the mover body ids in order."""
    extent = course.goal[0] + 20.0
    _box(client, extent / 2 - 10.0, 0.0, -0.05, [extent / 2, course.width + 10.0, 0.05], _GROUND)
    for x, y, r in course.trees:
        _cylinder(client, x, y, r, _TREE)
    for x, y, hx, hy in course.boxes:
        _box(client, x, y, OBSTACLE_HEIGHT / 2, [hx, hy, OBSTACLE_HEIGHT / 2], _BOX)
    movers = []
    for (x, y), r in zip(course.mover_positions(0.0), course.movers[:, 2]):
        movers.append(_cylinder(client, x, y, r, _MOVER))
    return movers


def move_movers(client: int, course: Course, bodies: list[int], t: float) -> None:
    """Place the movers at their positions at time t (kinematic bodies)."""
    for body, (x, y) in zip(bodies, course.mover_positions(t)):
        p.resetBasePositionAndOrientation(body, [x, y, OBSTACLE_HEIGHT / 2], [0, 0, 0, 1], physicsClientId=client)
