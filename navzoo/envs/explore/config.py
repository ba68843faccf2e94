"""Configuration of ExploreRooms-v0 (issue 57; paper 003, ``docs/papers/exploration.md``).

Every keyword of ``gym.make("ExploreRooms-v0", ...)`` is a field here (``navzoo.core.config``
validates them). The robot limits are the paper's Kobuki platform (0.7 m/s, 180 deg/s,
radius 0.18 m); the depth wedges are its two Kinects (57 deg field of view, 0.5-5 m). Values
the paper does not give are marked "ours" in the field's text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from navzoo.core.config import bounded, choice, validate_fields
from navzoo.envs.explore.layouts import KINDS, MAX_SIZE, MIN_SIZE

__all__ = ["ExploreConfig", "SENSORS"]

SENSORS = ("ranges", "rgbd")


@dataclass(frozen=True)
class ExploreConfig:
    """Effective configuration of one ExploreRooms world (``env.unwrapped.config``)."""

    # world
    layout: str = choice("rooms", KINDS, "layout generator (navzoo.envs.explore.layouts)")
    size: tuple = bounded((10.0, 10.0), MIN_SIZE, MAX_SIZE, "(width, height) of the layout box (m)")
    resolution: float = bounded(0.05, 0.01, 0.5, "cell side of the ground-truth rasters (m)")
    max_steps: int = bounded(3000, 1, 10_000_000, "time limit in control steps (ours: 300 s at dt 0.1)")
    coverage_goal: float = bounded(0.95, 0.05, 1.0, "coverage of the explorable area that ends the episode")
    # robot (the paper's Kobuki)
    robot_radius: float = bounded(0.18, 0.05, 0.35, "robot disc radius (m)")
    v_max: float = bounded(0.7, 0.01, 5.0, "maximum linear speed (m/s)")
    w_max: float = bounded(math.pi, 0.01, 10.0, "maximum angular speed (rad/s)")
    a_max: float = bounded(1.0, 0.01, 100.0, "linear acceleration limit (m/s^2, ours)")
    alpha_max: float = bounded(2 * math.pi, 0.01, 1000.0, "angular acceleration limit (rad/s^2, ours)")
    dt: float = bounded(0.1, 0.01, 1.0, "control period (s)")
    odometry_noise: tuple = bounded((0.0, 0.0), 0.0, 1.0,
                                    "odometry noise: (sigma of v as a fraction of v, sigma of w in rad/s) per step")
    # depth wedges (the paper's two Kinects)
    sensor: str = choice("ranges", SENSORS, "depth sensors: planar ranges per beam, or rgbd: pybullet depth images "
                                            "of the extruded layout with furniture (the sim extra)")
    mount_yaws: tuple = bounded((0.0, -90.0), -180.0, 180.0, "yaw of each depth sensor in the robot frame (deg)",
                               lengths=(1, 8))
    fov: float = bounded(57.0, 1.0, 180.0, "horizontal field of view of each depth sensor (deg)")
    n_beams: int = bounded(64, 2, 2048, "beams per depth sensor")
    min_range: float = bounded(0.5, 0.0, 10.0, "nearest valid depth (m)")
    max_range: float = bounded(5.0, 0.1, 50.0, "farthest valid depth (m)")
    range_noise: float = bounded(0.0, 0.0, 1.0, "sigma of the range noise (m)")
    # rgbd rig (sensor="rgbd"; navzoo.envs.explore.rgbd)
    image_size: tuple = bounded((160, 120), 16, 1920, "(width, height) of each rgbd depth image (px); 640 x 480 the "
                                                     "Kinect's")
    mount_heights: tuple = bounded((0.45, 0.35), 0.05, 2.0, "rgbd camera heights (m, ours)", lengths=(1, 8))
    mount_pitches: tuple = bounded((0.0, 10.0), -60.0, 90.0, "rgbd camera pitches, positive down (deg, ours)",
                                   lengths=(1, 8))
    robot_height: float = bounded(0.5, 0.1, 2.0, "robot height (m, ours): rgbd furniture below it blocks the robot")
    # reward (ours: the issue names the terms, not their weights)
    area_reward: float = bounded(1.0, 0.0, 1e4, "reward per m^2 of newly seen explorable area")
    time_cost: float = bounded(0.01, 0.0, 1e3, "cost per control step")
    collision_penalty: float = bounded(10.0, 0.0, 1e6, "reward -collision_penalty on touching a wall")
    curve_interval: float = bounded(2.0, 0.1, 1000.0, "simulated seconds between points of the coverage curve")
    # rendering
    render_size: int = bounded(480, 64, 2048, "longest side of rendered frames (px)")

    def __post_init__(self) -> None:
        if not isinstance(self.size, tuple):  # a number means a square box
            object.__setattr__(self, "size", (self.size, self.size) if isinstance(self.size, (int, float))
                               and not isinstance(self.size, bool) else tuple(self.size))
        validate_fields(self)
        if len(self.size) != 2:
            raise ValueError(f"size={self.size!r} must be (width, height) in m")
        if len(self.odometry_noise) != 2:
            raise ValueError(f"odometry_noise={self.odometry_noise!r} must be (v fraction, w rad/s)")
        if self.sensor == "rgbd" and not len(self.mount_heights) == len(self.mount_pitches) == len(self.mount_yaws):
            raise ValueError(f"mount_heights={self.mount_heights!r} and mount_pitches={self.mount_pitches!r} need one "
                             f"value per sensor of mount_yaws={self.mount_yaws!r}")
        if self.min_range >= self.max_range:
            raise ValueError(f"min_range={self.min_range} must be < max_range={self.max_range}")
        if self.size[0] * self.size[1] / self.resolution**2 > 25_000_000:
            raise ValueError(f"resolution={self.resolution} is too fine for size={self.size} (> 25e6 cells)")

    @property
    def n_sensors(self) -> int:
        """Number of depth sensors (wedges)."""
        return len(self.mount_yaws)
