"""GravityFromImage-v0: camera frames with gravity labels, and flight sensor streams (docs/papers/attitude.md)."""

from navzoo.envs.gravity.config import GravityConfig
from navzoo.envs.gravity.env import GravityFromImageEnv

__all__ = ["GravityFromImageEnv", "GravityConfig"]
