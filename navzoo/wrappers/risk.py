"""``CollisionProbability``: the risk-perception module as a wrapper (docs/papers/nav_risk.md).

Appends to the flat observation the K obstacles with the highest collision probability,
sorted by CP descending and zero-padded, each as (rel_x, rel_y, rel_vx, rel_vy, CP) in
the robot frame (``estimators.risk.risk_features``), and the danger flag of Eq. 1
(boundary distance below the safety radius). ``info["cp_max"]`` and ``info["danger"]`` at
every step; ``risk_penalty > 0`` adds ``-risk_penalty * cp_max`` to the reward.

    env = CollisionProbability(gym.make("DynamicObstacleNav-v0"), mode="laser", k=3)
    venv = CollisionProbability.vector_class(gym.make_vec("DynamicObstacleNav-v0", num_envs=8), mode="oracle")
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from navzoo.estimators.risk import RiskParams, risk_features
from navzoo.wrappers.features import PerceptionFeatureVectorWrapper, PerceptionFeatureWrapper

__all__ = ["CollisionProbability", "CollisionProbabilityVector"]


class _CollisionProbabilityFeatures:
    def _configure(self, k: int, risk_penalty: float, params: dict | None, robot_radius: float):
        if k < 1:
            raise ValueError(f"k={k} must be >= 1")
        if risk_penalty < 0:
            raise ValueError(f"risk_penalty={risk_penalty} must be >= 0")
        self.k, self.risk_penalty, self.robot_radius = int(k), float(risk_penalty), robot_radius
        self.params = RiskParams(**(params or {}))
        low = np.tile(np.array([-1, -1, -1, -1, 0], np.float32), self.k)
        self.feature_low = np.append(low, 0.0).astype(np.float32)
        self.feature_high = np.ones(5 * self.k + 1, np.float32)

    def compute(self, view):
        feats, cp_max, danger = risk_features(view.rel_pos, view.rel_vel, view.radius, view.valid,
                                              self.robot_radius, self.k, self.params)
        b = feats.shape[0]
        out = np.concatenate([feats.reshape(b, -1), danger[:, None].astype(np.float64)], 1)
        return out, {"cp_max": cp_max, "danger": danger}, -self.risk_penalty * cp_max


def _robot_radius(env):
    from navzoo.wrappers.perception import engine_of

    return engine_of(env).cfg.robot_radius


class CollisionProbability(_CollisionProbabilityFeatures, PerceptionFeatureWrapper, gym.utils.RecordConstructorArgs):
    """Top-K collision-probability features for a single DynamicObstacleNav env."""

    def __init__(self, env, mode: str = "laser", k: int = 3, risk_penalty: float = 0.0,
                 params: dict | None = None, perception_kwargs: dict | None = None):
        gym.utils.RecordConstructorArgs.__init__(self, mode=mode, k=k, risk_penalty=risk_penalty, params=params,
                                                 perception_kwargs=perception_kwargs)
        self._configure(k, risk_penalty, params, _robot_radius(env))
        PerceptionFeatureWrapper.__init__(self, env, mode, perception_kwargs)


class CollisionProbabilityVector(_CollisionProbabilityFeatures, PerceptionFeatureVectorWrapper):
    """Batched ``CollisionProbability`` for the native vector env."""

    def __init__(self, env, mode: str = "oracle", k: int = 3, risk_penalty: float = 0.0,
                 params: dict | None = None, perception_kwargs: dict | None = None):
        self._configure(k, risk_penalty, params, _robot_radius(env))
        PerceptionFeatureVectorWrapper.__init__(self, env, mode, perception_kwargs)


CollisionProbability.vector_class = CollisionProbabilityVector
