"""Configuration of QuadDepthAvoid-v1 (defaults from ``spec/quad_gru_a3c.md``).

Every keyword of ``gym.make("QuadDepthAvoid-v1", ...)`` is a field here; see
``navzoo.core.config`` for how values are validated. The world of each curriculum level
comes from ``navzoo.envs.quad.levels``; ``level`` picks the one an episode starts in.
``QuadDepthAvoid-v0`` is the same class registered with ``near=0.05,
mover_order="after_image"`` (the env's Version History).

Scale: the paper commands forward speed in [0.05, 0.25] of AirSim's velocity units; we
multiply by ``speed_scale`` = 10, so the default forward speed range is [0.5, 2.5] m/s.
The yaw-rate range [-pi/4, pi/4] rad/s is the paper's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from navzoo.core.config import bounded, check_ordered, choice, flag, validate_fields
from navzoo.envs.quad.levels import LEVEL_SETS

__all__ = ["QuadConfig", "CEILING", "FLOOR"]

CEILING = 4.5  # m; above it the episode ends out of bounds
FLOOR = 0.1  # m; below it likewise


@dataclass(frozen=True)
class QuadConfig:
    """Effective configuration of one QuadDepthAvoid world (``env.unwrapped.config``)."""

    # curriculum
    level: int = bounded(1, 1, 4, "curriculum level of the episodes (1 easiest, 4 hardest); set_level(k) and "
                         "reset(options={'level': k}) change it for the next episodes")
    levels: str = choice("standard", tuple(LEVEL_SETS), "curriculum the level numbers refer to: "
                         "'early_movers' adds movers to levels 2-3 (ours); level 4 is the same in both")
    movers: bool = flag(True, "moving obstacles where the level has them (level 4; levels 2-3 of "
                        "'early_movers'); False flies the same courses with the movers removed")
    max_steps: int = bounded(200, 1, 100_000, "step budget; the env truncates with info['timeout'] (paper: 200)")
    # action
    speed_range: tuple = bounded((0.05, 0.25), 0.0, 10.0, "forward speed command range in paper units")
    speed_scale: float = bounded(10.0, 0.1, 100.0, "m/s per paper speed unit")
    yaw_rate_max: float = bounded(math.pi / 4, 0.01, 10.0, "yaw-rate command range +- (rad/s)")
    climb_action: bool = flag(False, "add a third action: climb rate in +- climb_rate_max")
    observe_time: bool = flag(False, "append the fraction of the step budget left to obs['state'] (Pardo et al. 2018)")
    observe_movers: int = bounded(0, 0, 8, "privileged: append the k nearest movers (present, relative position, "
                                  "velocity; body yaw frame) to obs['state']; not the paper's observation")
    info_movers: int = bounded(0, 0, 8, "training signal only: info['movers'] holds the first k movers along the "
                               "course as (k, 5) rows (in range, x, y, vx, vy; body yaw frame), zero rows "
                               "past the last; the observation is unchanged")
    info_mover_columns: int = bounded(0, 0, 84, "training signal only: with p > 0, info['mover_columns'] holds, "
                                      "per strip of p image columns, the fraction of its pixels showing a "
                                      "mover in the newest (noise-free) depth image; p must divide image_size")
    climb_rate_max: float = bounded(0.5, 0.01, 5.0, "climb-rate command range +- (m/s) with climb_action")
    # flight
    altitude: float = bounded(1.5, 0.3, 4.0, "flight altitude held by the controller (m), within its altitude "
                              f"band; episodes end out of bounds below {FLOOR} m and above {CEILING} m")
    control_period: float = bounded(0.1, 1.0 / 240.0, 1.0, "time between actions (s); physics runs at 240 Hz")
    controller_rate: float = bounded(120.0, 10.0, 240.0, "rate of the cascaded controller (Hz); divides 240")
    mass: float = bounded(1.0, 0.05, 20.0, "vehicle mass (kg)")
    inertia: tuple = bounded((0.0082, 0.0082, 0.0149), 1e-6, 10.0, "principal moments of inertia (kg m^2)")
    arm_length: float = bounded(0.15, 0.02, 2.0, "centre-to-motor distance (m)")
    thrust_to_weight: float = bounded(2.5, 1.1, 10.0, "total maximum thrust / weight")
    drag_torque_ratio: float = bounded(0.016, 0.0, 1.0, "motor drag torque / thrust (m)")
    motor_time_constant: float = bounded(0.02, 0.0, 1.0, "first-order lag of motor thrust (s); 0 = instantaneous")
    linear_drag: tuple = bounded((0.3, 0.3, 0.5), 0.0, 100.0, "linear drag coefficients, body x y z (N s / m)")
    max_tilt: float = bounded(math.radians(30.0), 0.05, 1.4, "tilt limit of the attitude controller (rad)")
    flip_tilt: float = bounded(math.radians(80.0), 0.1, math.pi, "tilt at which the vehicle counts as flipped (rad)")
    # camera
    image_size: int = bounded(84, 16, 512, "depth image side (px)")
    fov: float = bounded(90.0, 10.0, 170.0, "camera field of view (deg), square image")
    near: float = bounded(0.01, 0.001, 1.0, "camera near plane (m; v0: 0.05); the camera is 0.03 m ahead "
                          "of the collision box, so anything nearer than near + 0.03 m to its front is not seen")
    mover_order: str = choice("before_image", ("before_image", "after_image"), "when a step moves the movers "
                              "to where they stand during the next step: 'before_image' (v1), or 'after_image', "
                              "at the start of the next step (v0: images show them one control period late)")
    max_depth: float = bounded(10.0, 0.5, 100.0, "depth is clipped to this range (m) and normalised by it")
    depth_dtype: str = choice("uint8", ("uint8", "float32"), "uint8 grey levels 0-255 (paper) or float32 in [0, 1]")
    depth_frames: int = bounded(1, 1, 8, "depth images in the observation: the newest last, older ones before it")
    depth_noise: float = bounded(0.0, 0.0, 10.0, "Gaussian depth noise sigma (m)")
    depth_dropout: float = bounded(0.0, 0.0, 1.0, "probability a pixel reads no return (max depth)")
    camera_jitter: float = bounded(0.0, 0.0, 30.0, "camera pose jitter sigma per step (deg)")
    # reward (Eqs. 3-10)
    clearance_window: int = bounded(40, 1, 512, "side of the central depth window for d_min (px)")
    clearance_threshold: float = bounded(0.5, 0.0, 10.0, "r_c is 0 when d_min >= this (m); paper 50 cm")
    clearance_scale: float = bounded(20.0, 0.0, 1e4, "r_c = clearance_scale (d_min - threshold) below it (per m)")
    mover_clearance_scale: float = bounded(0.0, 0.0, 1e4, "ours, not the paper's: r_m = scale (d_cpa - "
                                           "mover_clearance_distance) below it (per m); 0 = off")
    mover_clearance_distance: float = bounded(0.5, 0.0, 10.0, "r_m is 0 when the predicted closest approach to "
                                              "a mover's edge, vehicle extent removed, is at least this (m)")
    mover_clearance_horizon: float = bounded(1.5, 0.0, 10.0, "look-ahead of the closest approach: the vehicle "
                                             "keeps its velocity, the movers their paths (s)")
    progress_scale: float = bounded(10.0, 0.0, 1e4, "r_d = progress_scale (d_{t-1} - d_t) (per m)")
    goal_reward: float = bounded(200.0, 0.0, 1e6, "r_g on reaching the goal")
    heading_scale: float = bounded(0.5, 0.0, 1e3, "r_h = heading_scale cos(angle between velocity and goal)")
    step_cost: float = bounded(1.0, 0.0, 1e3, "r_s = -step_cost every step")
    collision_penalty: float = bounded(200.0, 0.0, 1e6, "-collision_penalty on collision, out of bounds or flip")
    timeout_penalty: float = bounded(200.0, 0.0, 1e6, "-timeout_penalty when the step budget runs out")
    goal_radius: float = bounded(1.0, 0.1, 10.0, "goal reached within this horizontal distance (m)")
    # rendering
    render_width: int = bounded(320, 64, 2048, "chase-camera frame width (px)")
    render_height: int = bounded(240, 64, 2048, "chase-camera frame height (px)")

    def __post_init__(self) -> None:
        validate_fields(self)
        check_ordered(self, "speed_range")
        ticks = 240.0 / self.controller_rate
        if abs(ticks - round(ticks)) > 1e-9:
            raise ValueError(f"controller_rate={self.controller_rate!r} must divide 240 Hz (e.g. 240, 120, 80, 60)")
        steps = self.control_period * 240.0
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(f"control_period={self.control_period!r} must be a multiple of 1/240 s "
                             "in [1/240, 1] s (e.g. 0.05, 0.1)")
        if round(steps) % round(ticks):
            raise ValueError(
                f"control_period={self.control_period!r} must be a whole number of controller periods "
                f"(1/controller_rate = 1/{self.controller_rate!r} s)"
            )
        if self.clearance_window > self.image_size:
            raise ValueError(f"clearance_window={self.clearance_window!r} must lie in [1, image_size="
                             f"{self.image_size!r}]")
        if self.info_mover_columns and self.image_size % self.info_mover_columns:
            raise ValueError(f"info_mover_columns={self.info_mover_columns!r} must divide "
                             f"image_size={self.image_size!r}")
        if self.near >= self.max_depth:
            raise ValueError(f"near={self.near!r} must lie in [0.001, max_depth={self.max_depth!r})")
        if self.flip_tilt <= self.max_tilt:
            raise ValueError(f"flip_tilt={self.flip_tilt!r} must exceed max_tilt={self.max_tilt!r} (rad), or "
                             "every commanded tilt would count as a flip")
        shortest = min(lv.goal_distance for lv in LEVEL_SETS[self.levels].values())
        if self.goal_radius >= shortest:
            raise ValueError(f"goal_radius={self.goal_radius!r} must be below the shortest goal distance "
                             f"({shortest} m at level 1), or an episode could succeed at its first step")

    @property
    def physics_steps(self) -> int:
        """240 Hz physics steps per action."""
        return int(round(self.control_period * 240.0))

    @property
    def controller_every(self) -> int:
        """Physics steps per controller update."""
        return int(round(240.0 / self.controller_rate))

    @property
    def speed_limits(self) -> tuple[float, float]:
        """Forward speed command range (m/s)."""
        return self.speed_range[0] * self.speed_scale, self.speed_range[1] * self.speed_scale
