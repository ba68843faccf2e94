"""Non-learning baselines with the SB3 ``predict(obs, state, episode_start, deterministic)`` call."""

from navzoo.agents.classical.course_planner import CoursePlanner
from navzoo.agents.classical.depth_reactive import DepthReactiveController
from navzoo.agents.classical.dwa import DynamicWindowApproach, RobotLimits
from navzoo.agents.classical.go_to_goal import GapFollowingGoToGoal

__all__ = ["CoursePlanner", "DepthReactiveController", "DynamicWindowApproach", "GapFollowingGoToGoal", "RobotLimits"]
