"""Exploration planners on an occupancy grid (paper 003, issue 57): frontier search (explore_lite's
rules), the POMDP partial-map-simulation planner (``pomdp``) and the pure-pursuit follower the
planners share.

No gymnasium and no ``navzoo.envs``: the planners read a tri-state grid and a pose.
"""

from .follower import PurePursuit, Twist
from .frontier import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    Frontier,
    FrontierGoal,
    FrontierPlanner,
    clearance,
    frontier_clusters,
    frontier_mask,
    grid_distances,
    traversable,
)
from .pomdp import DepthWedges, PartialMapSimulation, PomdpDecision, Rollout

__all__ = ["FREE", "OCCUPIED", "UNKNOWN", "Frontier", "FrontierGoal", "FrontierPlanner", "PurePursuit", "Twist",
           "frontier_clusters", "frontier_mask", "grid_distances", "traversable", "clearance",
           "DepthWedges", "PartialMapSimulation", "PomdpDecision", "Rollout"]
