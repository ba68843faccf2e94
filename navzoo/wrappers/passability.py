"""``Passability``: the path-selection module as a wrapper (docs/papers/nav_risk.md).

Appends the S sector passabilities (``estimators.risk.SectorPassability``: the fraction of
each sector's swept corridor not occupied by the perceived obstacles' swept discs or by
laser returns) to the flat observation; ``info["passability"]`` holds them. The corridor is
the robot's own motion over the horizon, so each obstacle's disc is swept along its *own*
velocity (tracked or true, in the robot frame), not along its velocity relative to the
robot, which would count the robot's motion twice (a static obstacle would look like it
closes in). ``fov`` sets the span of the S sectors (default the front half plane). With
``heading_reward > 0`` the reward gains ``heading_reward * passability[s]`` on steps that
reduce the distance to the goal, s being the sector containing the robot's direction of
motion over the horizon (the arc's chord angle ``w T_h / 2``).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from navzoo.estimators.risk import PassabilityParams, SectorPassability
from navzoo.wrappers.features import PerceptionFeatureVectorWrapper, PerceptionFeatureWrapper
from navzoo.wrappers.perception import engine_of

__all__ = ["Passability", "PassabilityVector"]


class _PassabilityFeatures:
    def _configure(self, env, num_sectors: int, horizon: float, margin: float, cell: float, heading_reward: float,
                   fov: float):
        if heading_reward < 0:
            raise ValueError(f"heading_reward={heading_reward} must be >= 0")
        self.engine = engine_of(env)
        cfg = self.engine.cfg
        self.grid = SectorPassability(PassabilityParams(num_sectors=num_sectors, fov=fov, horizon=horizon,
                                                        v_max=cfg.v_max, robot_radius=cfg.robot_radius, margin=margin,
                                                        cell=cell))
        self.heading_reward = float(heading_reward)
        self.feature_low = np.zeros(num_sectors, np.float32)
        self.feature_high = np.ones(num_sectors, np.float32)
        self._prev_dtg = self.engine.dtg.copy()

    def compute(self, view):
        # the corridor already sweeps the robot's own motion, so obstacles advance by their own velocity
        pas = self.grid(view.rel_pos, view.own_vel, view.radius, view.valid, view.scan_points)
        e = self.engine
        reward = np.zeros(len(pas))
        if self.heading_reward:
            direction = e.w * self.grid.params.horizon / 2
            width = self.grid.params.fov / self.grid.params.num_sectors
            s = np.clip(((direction + self.grid.params.fov / 2) // width).astype(int), 0, pas.shape[1] - 1)
            progress = e.dtg < self._prev_dtg
            reward = self.heading_reward * pas[np.arange(len(pas)), s] * progress
        self._prev_dtg = e.dtg.copy()
        return pas, {"passability": pas}, reward


class Passability(_PassabilityFeatures, PerceptionFeatureWrapper, gym.utils.RecordConstructorArgs):
    """Sector passabilities for a single DynamicObstacleNav env."""

    def __init__(self, env, mode: str = "laser", num_sectors: int = 5, horizon: float = 2.0, margin: float = 0.1,
                 cell: float = 0.05, heading_reward: float = 0.0, fov: float = np.pi,
                 perception_kwargs: dict | None = None):
        gym.utils.RecordConstructorArgs.__init__(self, mode=mode, num_sectors=num_sectors, horizon=horizon,
                                                 margin=margin, cell=cell, heading_reward=heading_reward, fov=fov,
                                                 perception_kwargs=perception_kwargs)
        self._configure(env, num_sectors, horizon, margin, cell, heading_reward, fov)
        PerceptionFeatureWrapper.__init__(self, env, mode, perception_kwargs)


class PassabilityVector(_PassabilityFeatures, PerceptionFeatureVectorWrapper):
    """Batched ``Passability`` for the native vector env."""

    def __init__(self, env, mode: str = "oracle", num_sectors: int = 5, horizon: float = 2.0, margin: float = 0.1,
                 cell: float = 0.05, heading_reward: float = 0.0, fov: float = np.pi,
                 perception_kwargs: dict | None = None):
        self._configure(env, num_sectors, horizon, margin, cell, heading_reward, fov)
        PerceptionFeatureVectorWrapper.__init__(self, env, mode, perception_kwargs)


Passability.vector_class = PassabilityVector
