"""QuadDepthAvoid-v1: pybullet quadrotor, cascaded controller, curriculum courses, depth camera."""

from navzoo.envs.quad.config import QuadConfig
from navzoo.envs.quad.levels import LEVELS, course_difficulty, generate_course

__all__ = ["QuadConfig", "LEVELS", "generate_course", "course_difficulty"]
