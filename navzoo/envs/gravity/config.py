"""Configuration of GravityFromImage-v0 (defaults from ``docs/papers/attitude.md``).

Every keyword of ``gym.make("GravityFromImage-v0", ...)`` is a field here; values are
validated by ``navzoo.core.config`` (unknown keys and out-of-range values raise
``ValueError`` naming the key).

Scale of the flight route: the paper flies ~9 minutes at 15 m/s around a square in
AirSim's "Neighborhood". Ours defaults to a 96 m square street at 6 m/s for 120 s (about
1.9 laps), 2.5 m altitude; ``flight_duration``, ``route_side`` and ``cruise_speed`` scale
it up to the paper's figures.
"""

from __future__ import annotations

from dataclasses import dataclass

from navzoo.core.config import bounded, check_ordered, choice, flag, validate_fields

__all__ = ["GravityConfig"]


@dataclass(frozen=True)
class GravityConfig:
    """Effective configuration of one GravityFromImage world (``env.unwrapped.config``)."""

    mode: str = choice("static", ("static", "flight"), "static: labelled random poses; flight: sensor streams")
    max_steps: int = bounded(100, 1, 10_000_000, "static mode: poses per episode (one scene per episode)")
    # static poses (spec: roll, pitch ~ U(-30, 30) deg, yaw ~ U(-180, 180) deg, altitude 2-3 m)
    max_tilt_deg: float = bounded(30.0, 0.0, 80.0, "static roll and pitch are drawn from U(-max, max) (deg)")
    altitude_range: tuple = bounded((2.0, 3.0), 0.2, 50.0, "static altitude range (m)")
    # camera
    image_size: int = bounded(64, 16, 224, "square RGB image side (px)")
    fov: float = bounded(70.0, 10.0, 150.0, "camera field of view (deg, horizontal = vertical)")
    shadows: bool = flag(False, "render shadows (slower)")
    # scene (a grid town of blocks and streets)
    block_size: float = bounded(36.0, 10.0, 200.0, "side of a city block (m), streets between blocks")
    street_width: float = bounded(12.0, 4.0, 60.0, "width of the streets (m)")
    blocks: int = bounded(4, 2, 10, "blocks per side of the town")
    trees_per_block: int = bounded(2, 0, 50, "street trees per block")
    walls_per_block: float = bounded(1.0, 0.0, 20.0, "free-standing walls per block, at random yaw (mean)")
    # flight mode
    flight_duration: float = bounded(120.0, 1.0, 3600.0, "flight length (s); the episode truncates after it")
    route_blocks: int = bounded(2, 1, 8, "side of the square route in blocks (route side = n * block pitch)")
    cruise_speed: float = bounded(6.0, 0.5, 30.0, "cruise speed along the route (m/s)")
    flight_altitude: float = bounded(2.5, 0.5, 20.0, "flight altitude (m)")
    corner_radius: float = bounded(4.0, 0.5, 30.0, "radius of the rounded route corners (m)")
    weave_amplitude: float = bounded(1.0, 0.0, 20.0, "lateral slalom amplitude on the straights (m); 0 = straight")
    weave_wavelength: float = bounded(24.0, 2.0, 500.0, "slalom wavelength along the route (m)")
    drag: float = bounded(0.3, 0.0, 5.0, "linear drag per unit mass (1/s): tilts the thrust against the airspeed")
    gust_tilt_deg: float = bounded(2.0, 0.0, 20.0, "stationary std of the gust attitude disturbance (deg)")
    gust_time: float = bounded(1.0, 0.05, 60.0, "correlation time of the gust disturbance (s)")
    imu_rate: float = bounded(100.0, 10.0, 1000.0, "IMU sample rate (Hz): one env step per sample")
    camera_rate: float = bounded(10.0, 0.1, 100.0, "camera frame rate in flight (Hz); divides imu_rate")
    lidar_rate: float = bounded(5.0, 0.1, 100.0, "LiDAR sweep rate in flight (Hz); divides imu_rate")
    gyro_noise: float = bounded(0.1, 0.0, 10.0, "gyro white noise sigma per sample (rad/s)")
    accel_noise: float = bounded(0.1, 0.0, 50.0, "accelerometer white noise sigma per sample (m/s^2)")
    gyro_bias_walk: float = bounded(0.0, 0.0, 1.0, "gyro bias random walk (rad/s per sqrt(s)); 0 = no bias")
    # LiDAR (spec: 32 channels, +10 / -30 deg vertical field of view)
    lidar_channels: int = bounded(32, 1, 128, "LiDAR channels")
    lidar_vertical_fov: tuple = bounded((-30.0, 10.0), -90.0, 90.0, "lowest and highest channel elevation (deg)")
    lidar_azimuth_step: float = bounded(2.0, 0.1, 45.0, "horizontal angle between rays (deg)")
    lidar_range: float = bounded(40.0, 1.0, 300.0, "LiDAR maximum range (m)")
    lidar_noise: float = bounded(0.03, 0.0, 1.0, "LiDAR range noise sigma (m); 0.03 as a VLP-16 (+-3 cm)")
    success_deg: float = bounded(5.0, 0.0, 180.0, "info['is_success'] when the estimate is within this angle (deg)")
    render_size: int = bounded(256, 64, 1024, "side of the rgb_array frame (px)")
    reward: str = choice("angle_error", ("angle_error",), "reward: minus the angle (deg) between estimate and label")

    def __post_init__(self) -> None:
        validate_fields(self)
        check_ordered(self, "altitude_range", "lidar_vertical_fov")
        for key in ("camera_rate", "lidar_rate"):
            ratio = self.imu_rate / getattr(self, key)
            if abs(ratio - round(ratio)) > 1e-9:
                raise ValueError(f"{key}={getattr(self, key)!r} must divide imu_rate={self.imu_rate!r}")
        if self.route_blocks > self.blocks - 2:
            raise ValueError(f"route_blocks={self.route_blocks!r} must be at most blocks - 2 = {self.blocks - 2}")
        if 2 * self.corner_radius > self.street_width + self.block_size:
            raise ValueError(f"corner_radius={self.corner_radius!r} is too large for the block pitch")

    @property
    def block_pitch(self) -> float:
        """Distance between street centre lines (m)."""
        return self.block_size + self.street_width

    @property
    def camera_every(self) -> int:
        """IMU samples per camera frame."""
        return int(round(self.imu_rate / self.camera_rate))

    @property
    def lidar_every(self) -> int:
        """IMU samples per LiDAR sweep."""
        return int(round(self.imu_rate / self.lidar_rate))

    @property
    def lidar_rays(self) -> int:
        """Rays per LiDAR sweep (channels x azimuths)."""
        return self.lidar_channels * int(round(360.0 / self.lidar_azimuth_step))

    @property
    def flight_steps(self) -> int:
        """IMU samples per flight."""
        return int(round(self.flight_duration * self.imu_rate))
