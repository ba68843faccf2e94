"""navzoo environments and their Gymnasium registration."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["register_envs", "NAVZOO_IDS", "LEGACY_IDS"]

_QUAD = "navzoo.envs.quad.env:QuadDepthAvoidEnv"

#: (id, entry point, vector entry point, keywords). The envs own their time limits (config
#: ``max_steps``) so that ``info["timeout"]`` is exact; no TimeLimit wrapper is added.
_ENVS = [
    (
        "DynamicObstacleNav-v0",
        "navzoo.envs.nav2d.env:DynamicObstacleNavEnv",
        "navzoo.envs.nav2d.vector_env:DynamicObstacleNavVectorEnv",
        {},
    ),
    ("QuadDepthAvoid-v1", _QUAD, None, {}),
    ("GravityFromImage-v0", "navzoo.envs.gravity.env:GravityFromImageEnv", None, {}),
    ("ExploreRooms-v0", "navzoo.envs.explore.env:ExploreRoomsEnv", None, {}),
]

#: Superseded versions, still registered because keywords of the current class reproduce them
#: exactly (the Version History of the env's docstring); Gymnasium warns that they are out of date.
_LEGACY_ENVS = [
    ("QuadDepthAvoid-v0", _QUAD, None, {"near": 0.05, "mover_order": "after_image"}),
]

NAVZOO_IDS = tuple(e[0] for e in _ENVS)
LEGACY_IDS = tuple(e[0] for e in _LEGACY_ENVS)


def register_envs() -> None:
    """Register every navzoo id with Gymnasium; calling it again changes nothing."""
    for env_id, entry, vector_entry, kwargs in (*_ENVS, *_LEGACY_ENVS):
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point=entry, vector_entry_point=vector_entry, kwargs=kwargs)
