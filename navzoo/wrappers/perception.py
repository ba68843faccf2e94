"""Obstacle perception for the risk wrappers: what the robot knows about nearby obstacles.

Per world and step it provides robot-frame relative positions and velocities, radii and a
validity mask of the obstacles (``ObstacleView``), and the robot-frame laser returns.

* ``mode="laser"``: the ``LaserObstacleTracker`` (clustering + Hungarian + Kalman) runs on
  the env's own noisy scan with the robot pose as odometry; only confirmed tracks count.
* ``mode="oracle"``: the true obstacle states from the engine, restricted to obstacles whose
  boundary is within laser range (what the laser could see), for ablations and fast
  batched training.

``BatchPerception`` does the same for every world of a native vector env: oracle mode is
pure array operations over (B, M); laser mode keeps one tracker per world. Perception
reads the engine of a DynamicObstacleNav env (``env.unwrapped.engine``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.estimators.tracking import LaserObstacleTracker, relative_states

__all__ = ["ObstacleView", "BatchPerception", "MODES", "engine_of"]

MODES = ("laser", "oracle")


@dataclass(frozen=True)
class ObstacleView:
    """Obstacles as seen from each robot (robot frame), padded to a common count."""

    rel_pos: np.ndarray  # (B, M, 2)
    rel_vel: np.ndarray  # (B, M, 2) obstacle velocity minus the robot's (what collision risk needs)
    radius: np.ndarray  # (B, M)
    valid: np.ndarray  # (B, M) bool
    scan_points: np.ndarray  # (B, n, 2) laser returns in the robot frame (far beams at max range)
    robot_speed: np.ndarray  # (B,) forward speed of each robot (m/s): its velocity is (v, 0) in its own frame

    @property
    def own_vel(self) -> np.ndarray:
        """(B, M, 2) the obstacles' own velocities in the robot frame (where they will be, not how they close in)."""
        vel = self.rel_vel.copy()
        vel[..., 0] += self.robot_speed[:, None]
        return vel


def engine_of(env):
    """The ``NavEngine`` behind a DynamicObstacleNav env or vector env (``ValueError`` otherwise)."""
    engine = getattr(env.unwrapped, "engine", None)
    if engine is None or not hasattr(engine, "obstacle_pos"):
        raise ValueError(f"{env} is not a DynamicObstacleNav env; the risk wrappers read its engine")
    return engine


class BatchPerception:
    """Obstacle views of all worlds of an engine, in laser or oracle mode."""

    def __init__(self, engine, mode: str = "laser", max_tracks: int = 16, **tracker_kwargs):
        if mode not in MODES:
            raise ValueError(f"mode={mode!r} is not one of {list(MODES)}")
        self.engine, self.mode, self.max_tracks = engine, mode, max_tracks
        cfg = engine.cfg
        self.trackers = []
        if mode == "laser":
            self.trackers = [LaserObstacleTracker(engine.offsets, cfg.laser_range, cfg.dt, **tracker_kwargs)
                             for _ in range(engine.num_worlds)]
        self._beam_dirs = np.stack([np.cos(engine.offsets), np.sin(engine.offsets)], -1)[None]  # (1, n, 2)
        self.latest: ObstacleView | None = None

    def reset(self, worlds=None) -> None:
        """Forget the tracks of ``worlds`` (all by default): call when they start an episode."""
        for i in range(self.engine.num_worlds) if worlds is None else worlds:
            if self.trackers:
                self.trackers[int(i)].reset()

    def update(self, worlds=None) -> ObstacleView:
        """Perceive the engine's current state; laser trackers step only for ``worlds`` (default all)."""
        e, cfg = self.engine, self.engine.cfg
        speed = np.empty((e.num_worlds, 2))  # (B, 2) odometry
        speed[:, 0], speed[:, 1] = e.v * np.cos(e.robot_theta), e.v * np.sin(e.robot_theta)
        pts = e.ranges[:, :, None] * self._beam_dirs
        robot_speed = e.v.copy()  # (B,) the robot's velocity is (v, 0) in its own frame
        if self.mode == "oracle":
            poses = np.concatenate([e.robot_pos, e.robot_theta[:, None]], -1)
            rel_p, rel_v = relative_states(e.obstacle_pos, e.obstacle_vel, poses, speed)
            gap = np.sqrt((rel_p * rel_p).sum(-1)) - e.obstacle_radius
            view = ObstacleView(rel_p, rel_v, e.obstacle_radius.copy(), gap <= cfg.laser_range, pts, robot_speed)
        else:
            view = self._laser_view(speed, pts, robot_speed, worlds)
        self.latest = view
        return view

    def _laser_view(self, speed, pts, robot_speed, worlds):
        e, k = self.engine, self.max_tracks
        prev = self.latest
        b = e.num_worlds
        rel_p, rel_v = np.zeros((b, k, 2)), np.zeros((b, k, 2))
        radius, valid = np.zeros((b, k)), np.zeros((b, k), dtype=bool)
        todo = set(range(b) if worlds is None else (int(i) for i in worlds))
        for i in range(b):
            if i not in todo and prev is not None:
                rel_p[i], rel_v[i] = prev.rel_pos[i], prev.rel_vel[i]
                radius[i], valid[i] = prev.radius[i], prev.valid[i]
                continue
            pose = np.array([e.robot_pos[i, 0], e.robot_pos[i, 1], e.robot_theta[i]])
            tracks = self.trackers[i].step(e.ranges[i], pose)
            n = min(len(tracks.ids), k)
            if n:
                # nearest tracks first when there are more than max_tracks
                p, v = relative_states(tracks.positions, tracks.velocities, pose, speed[i])
                order = np.argsort((p * p).sum(-1))[:n]
                rel_p[i, :n], rel_v[i, :n], radius[i, :n] = p[order], v[order], tracks.radii[order]
                valid[i, :n] = True
        return ObstacleView(rel_p, rel_v, radius, valid, pts, robot_speed)
