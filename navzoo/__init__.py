"""navzoo: robot-navigation and state-estimation environments and a baselines zoo.

Importing the package registers every navzoo environment with Gymnasium (idempotent), so
``gym.make("DynamicObstacleNav-v0")`` works after ``import navzoo`` and
``gym.make("navzoo:DynamicObstacleNav-v0")`` works without it.
"""

from navzoo.envs import NAVZOO_IDS, register_envs

__version__ = "0.2.0"
__all__ = ["__version__", "register_envs", "NAVZOO_IDS"]

register_envs()
