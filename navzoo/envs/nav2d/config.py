"""Configuration of DynamicObstacleNav-v0 (defaults from ``docs/papers/nav_risk.md``).

Every keyword of ``gym.make("DynamicObstacleNav-v0", ...)`` is a field here; see
``navzoo.core.config`` for how values are validated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from navzoo.core.config import bounded, check_ordered, choice, flag, validate_fields

MOTION_MODELS = ("linear", "random_waypoint", "social_force", "static")


@dataclass(frozen=True)
class NavConfig:
    """Effective configuration of one DynamicObstacleNav world (``env.unwrapped.config``)."""

    # world
    arena_size: float = bounded(10.0, 2.0, 100.0, "side of the square walled arena (m)")
    num_obstacles: int = bounded(8, 0, 64, "number of moving disc obstacles")
    obstacle_speed: float = bounded(0.3, 0.0, 5.0, "nominal obstacle speed (m/s); paper cells 0.3 and 1.5")
    obstacle_speed_jitter: float = bounded(0.0, 0.0, 1.0, "per-obstacle speed drawn from speed*(1 +- jitter)")
    obstacle_radius: tuple = bounded((0.2, 0.35), 0.05, 2.0, "obstacle radius range (m), drawn uniformly")
    obstacle_motion: str = choice("linear", MOTION_MODELS, "obstacle motion model")
    heading_change_interval: float = bounded(3.0, 0.1, 1000.0, "mean time between heading re-draws (s)")
    social_force_strength: float = bounded(10.0, 0.0, 100.0, "social-force repulsion A (m/s^2)")
    social_force_range: float = bounded(0.2, 0.01, 5.0, "social-force repulsion length B (m)")
    relaxation_time: float = bounded(0.5, 0.05, 10.0, "social-force relaxation time tau (s)")
    num_static_boxes: int = bounded(0, 0, 32, "number of static axis-aligned boxes")
    box_size: tuple = bounded((0.4, 1.2), 0.05, 10.0, "box side length range (m)")
    num_poles: int = bounded(0, 0, 128, "number of static poles (landmarks for SLAM)")
    pole_radius: float = bounded(0.05, 0.01, 0.5, "pole radius (m)")
    spawn_clearance: float = bounded(1.0, 0.0, 10.0, "free gap between the robot start and any obstacle (m)")
    min_goal_distance: float = bounded(4.0, 0.0, 100.0, "minimum start-goal distance (m)")
    goal_tolerance: float = bounded(0.3, 0.01, 5.0, "goal reached when closer than this (m)")
    max_steps: int = bounded(500, 1, 1_000_000, "time limit in control steps; the env truncates with info['timeout']")
    # robot
    robot_radius: float = bounded(0.2, 0.05, 2.0, "robot disc radius (m)")
    v_max: float = bounded(0.5, 0.01, 10.0, "maximum linear speed (m/s)")
    v_min: float = bounded(0.0, -10.0, 0.0, "minimum linear speed (m/s); < 0 allows reversing")
    w_max: float = bounded(1.5, 0.01, 20.0, "maximum angular speed (rad/s)")
    a_max: float = bounded(2.0, 0.01, 100.0, "linear acceleration limit (m/s^2)")
    alpha_max: float = bounded(6.0, 0.01, 1000.0, "angular acceleration limit (rad/s^2)")
    dt: float = bounded(0.1, 0.01, 1.0, "control period (s)")
    # laser
    n_beams: int = bounded(180, 4, 2048, "laser beams over 360 deg")
    laser_range: float = bounded(3.5, 0.1, 100.0, "laser maximum range (m)")
    laser_noise: float = bounded(0.01, 0.0, 1.0, "laser range noise sigma (m)")
    backend: str = choice("numba", ("numba", "numpy"), "hot-kernel implementation (laser, robot-obstacle relations)")
    # observation
    observation_type: str = choice("flat", ("flat", "dict"), "flat Box or Dict observation")
    num_sectors: int = bounded(36, 1, 2048, "laser sectors (min-pooled) in the flat observation")
    oracle_info: bool = flag(False, "add true obstacle states, robot pose and goal to info")
    # reward (Eq. 6 of the paper)
    goal_reward: float = bounded(200.0, 0.0, 1e6, "R_goal on reaching the goal")
    collision_penalty: float = bounded(200.0, 0.0, 1e6, "R_collision = -collision_penalty")
    dtg_reward: float = bounded(1.0, 0.0, 1e3, "R_dtg when the distance to goal decreased (Eq. 7)")
    htg_reward: float = bounded(1.0, 0.0, 1e3, "R_htg when the heading error decreased or is in the cone")
    htg_cone: float = bounded(math.radians(10.0), 0.0, math.pi, "heading cone counted as aligned (rad)")
    action_penalty: float = bounded(1.0, 0.0, 1e3, "R_action = -action_penalty when spinning in place or reversing")
    spin_speed: float = bounded(0.05, 0.0, 10.0, "linear speed below which the robot counts as spinning (m/s)")
    smooth_penalty: float = bounded(0.5, 0.0, 1e3, "R_smooth = -smooth_penalty * |a_t - a_{t-1}|")
    time_cost: float = bounded(2.0, 0.0, 1e3, "per-step cost (the public reimplementation uses 2)")
    # rendering
    render_size: int = bounded(400, 64, 2048, "side of rendered frames (px)")

    def __post_init__(self) -> None:
        validate_fields(self)
        check_ordered(self, "obstacle_radius", "box_size")
        passage = max(0.6, 2.0 * self.obstacle_radius[1] + 0.1, 2.0 * self.robot_radius + 0.1)
        if self.num_static_boxes and self.box_size[1] + 2.0 * passage > self.arena_size:
            raise ValueError(
                f"box_size={self.box_size!r} is too large for arena_size={self.arena_size} "
                f"(needs box_size[1] + {2 * passage:.2f} <= arena_size)"
            )
        if self.v_min < -self.v_max:
            raise ValueError(f"v_min={self.v_min} must be >= -v_max={-self.v_max}")
        if self.n_beams % self.num_sectors:
            raise ValueError(
                f"num_sectors={self.num_sectors} must divide n_beams={self.n_beams}"
            )
        if self.min_goal_distance > self.arena_size:
            raise ValueError(
                f"min_goal_distance={self.min_goal_distance} must be <= arena_size={self.arena_size}"
            )
        # a crowded arena cannot be spawned: fail here rather than loop at reset
        free = (self.arena_size - 1.0) ** 2
        used = (
            self.num_obstacles * math.pi * (self.obstacle_radius[1] + 0.1) ** 2 * 2
            + self.num_static_boxes * (self.box_size[1] + 2 * self.obstacle_radius[1] + 0.2) ** 2
            + self.num_poles * math.pi * (self.pole_radius + 0.3) ** 2
        )
        if used > 0.6 * free:
            raise ValueError(
                f"num_obstacles={self.num_obstacles}, num_static_boxes={self.num_static_boxes} and "
                f"num_poles={self.num_poles} do not fit an arena_size={self.arena_size}; reduce them"
            )

    @property
    def obstacle_speed_max(self) -> float:
        """Highest speed any obstacle can reach (social force may exceed nominal by 30 %)."""
        return self.obstacle_speed * (1.0 + self.obstacle_speed_jitter) * 1.3
