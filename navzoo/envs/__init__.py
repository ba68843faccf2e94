"""navzoo environments and their Gymnasium registration."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["register_envs", "NAVZOO_IDS"]

#: (id, entry point, vector entry point). The envs own their time limits (config
#: ``max_steps``) so that ``info["timeout"]`` is exact; no TimeLimit wrapper is added.
_ENVS = [
    (
        "DynamicObstacleNav-v0",
        "navzoo.envs.nav2d.env:DynamicObstacleNavEnv",
        "navzoo.envs.nav2d.vector_env:DynamicObstacleNavVectorEnv",
    ),
    ("QuadDepthAvoid-v0", "navzoo.envs.quad.env:QuadDepthAvoidEnv", None),
    ("GravityFromImage-v0", "navzoo.envs.gravity.env:GravityFromImageEnv", None),
]

NAVZOO_IDS = tuple(e[0] for e in _ENVS)


def register_envs() -> None:
    """Register every navzoo id with Gymnasium; calling it again changes nothing."""
    for env_id, entry, vector_entry in _ENVS:
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point=entry, vector_entry_point=vector_entry)
