"""DynamicObstacleNav: a batched 2D engine for a laser-equipped diff-drive robot among moving obstacles."""

from navzoo.envs.nav2d.config import NavConfig
from navzoo.envs.nav2d.env import DynamicObstacleNavEnv
from navzoo.envs.nav2d.vector_env import DynamicObstacleNavVectorEnv

__all__ = ["NavConfig", "DynamicObstacleNavEnv", "DynamicObstacleNavVectorEnv"]
