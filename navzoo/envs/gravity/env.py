"""GravityFromImage-v0: labelled camera frames and flight sensor streams for attitude estimation."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as p
from gymnasium import spaces

from navzoo.core.config import build_config, check_render_mode
from navzoo.core.rotations import euler_to_matrix, gravity_from_attitude
from navzoo.envs.gravity.camera import render_rgb
from navzoo.envs.gravity.config import GravityConfig
from navzoo.envs.gravity.lidar import lidar_directions, lidar_scan
from navzoo.envs.gravity.route import Flight, plan_flight
from navzoo.envs.gravity.scene import Town, build_town, generate_town, street_pose_sampler
from navzoo.envs.guards import check_action_array, check_options, not_ready_error

__all__ = ["GravityFromImageEnv", "angle_between_deg"]


def angle_between_deg(a, b) -> float:
    """Angle (deg) between two 3-vectors; 180 for a zero estimate (it points nowhere)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na == 0 or nb == 0 or not np.isfinite(na):
        return 180.0
    return float(np.degrees(np.arccos(np.clip(a @ b / (na * nb), -1.0, 1.0))))


def _finite_number(value) -> bool:
    """A finite real scalar (Python or numpy, 0-d arrays included), not a bool or a string."""
    if isinstance(value, (bool, np.bool_, str, bytes)) or np.ndim(value) != 0:
        return False
    try:
        return bool(np.isfinite(float(value)))
    except (TypeError, ValueError):
        return False


class GravityFromImageEnv(gym.Env):
    """
    ## Description
    Estimate the direction of gravity (roll and pitch) of a camera carried by a drone in a
    procedural town (docs/papers/attitude.md). ``mode="static"`` gives independent labelled frames
    from random poses, the dataset of the gravity CNN; ``mode="flight"`` flies a square
    route and streams IMU samples with camera frames and LiDAR sweeps at lower rates, the
    input of the attitude filters.

    Gravity label: the **down** unit vector in the body frame (x forward, y left, z up),
    ``(sin p, -sin r cos p, -cos r cos p)``; level is (0, 0, -1), see
    ``navzoo.core.rotations``. The camera looks along body x, rolls and pitches with the
    body (``navzoo.envs.gravity.camera`` gives the pinhole convention).

    ## Action Space
    ``Box(-1, 1, (3,), float32)``: the agent's gravity estimate for the observation it was
    given (any positive scale; it is normalised, not clipped). The action must have shape
    ``(3,)`` exactly (a list or tuple is fine): ``(1, 3)``, ``(3, 1)``, a scalar or another
    length raise ``ValueError`` naming the shape, in every navzoo env; NaN or inf raise
    ``ValueError``.

    ## Observation Space
    static: ``Box(0, 255, (S, S, 3), uint8)``, the RGB frame (S = ``image_size``, 64).
    flight: ``Dict`` of
    - ``imu``: ``Box((6,), float32)``: gyro (rad/s, body) then accelerometer specific force
      (m/s^2, body; reads +9.81 along body z when level at rest), noisy;
    - ``image`` ``(S, S, 3) uint8`` and ``image_new`` ``Discrete(2)``: the latest camera
      frame and whether it was taken at this sample (every ``imu_rate / camera_rate``);
    - ``lidar`` ``Box((R, 3), float32)`` and ``lidar_new``: the latest sweep's body-frame
      points, zero where no return (R = channels x azimuths = 5760 by default).

    ## Rewards
    Minus the angle (deg) between the action and the label of the previous observation.

    ## Starting State
    static: every reset draws a new town and a pose in it; every step a new pose in the
    same town (roll, pitch ~ U(-30, 30) deg, yaw ~ U(-180, 180) deg, altitude U(2, 3) m,
    on a street). ``reset(options={"pose": {"position": (x, y, z), "roll": r, "pitch": p,
    "yaw": y}})`` places the first frame at a given pose (rad, m; all four keys, finite
    numbers; static mode only). flight: a new town; the vehicle hovers at the route's first
    corner. ``pose`` is the only reset option; ``None`` and ``{}`` are fine. Options that
    are not a dict, other keys, ``pose`` in flight mode and pose values of the wrong type
    raise ``ValueError`` naming the option and the value, before the env changes.

    ## Episode End
    Never terminates. Truncates after ``max_steps`` poses (static) or ``flight_duration``
    seconds (flight).

    ## Info
    ``gravity`` (3,), ``roll``, ``pitch``, ``yaw`` (rad) and ``position`` of the returned
    observation; ``time`` (s); after a step also ``angle_error`` (deg, of the action) and
    ``is_success`` (error <= ``success_deg``); ``collision`` is always False. Flight adds
    ``omega`` and ``specific_force`` (noise-free truth).

    ## Arguments
    ```python
    env = gym.make("GravityFromImage-v0")                      # static, 64 x 64
    env = gym.make("GravityFromImage-v0", image_size=128)      # up to 224
    env = gym.make("GravityFromImage-v0", mode="flight", flight_duration=60.0)
    ```
    Every field of ``GravityConfig`` is a keyword; unknown keys and out-of-range values
    raise ``ValueError`` naming the key.

    Misuse raises (``navzoo.envs.guards``, the same in every navzoo env): ``step`` before
    the first ``reset`` raises ``gymnasium.error.ResetNeeded``, also on the raw class;
    ``step``, ``reset`` or ``render`` after ``close`` raise
    ``gymnasium.error.ClosedEnvironmentError`` (closing twice is fine). ``render`` before
    the first reset gives a black frame.

    ## Version History
    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        check_render_mode(render_mode, self.metadata)
        self.config: GravityConfig = build_config(GravityConfig, kwargs)
        self.render_mode = render_mode
        cfg = self.config
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
        image = spaces.Box(0, 255, (cfg.image_size, cfg.image_size, 3), np.uint8)
        if cfg.mode == "static":
            self.observation_space = image
        else:
            self.metadata = {**self.metadata, "render_fps": int(round(cfg.camera_rate))}
            limit = np.float32(np.finfo(np.float32).max)
            self.observation_space = spaces.Dict({
                "imu": spaces.Box(-limit, limit, (6,), np.float32),
                "image": image,
                "image_new": spaces.Discrete(2),
                "lidar": spaces.Box(-cfg.lidar_range - 1.0, cfg.lidar_range + 1.0, (cfg.lidar_rays, 3), np.float32),
                "lidar_new": spaces.Discrete(2),
            })
            self._directions = lidar_directions(cfg)
        self._closed = False
        self._ready = False  # reset() done and close() not: the first test step() makes
        self._client = p.connect(p.DIRECT)
        self.town: Town | None = None
        self.flight: Flight | None = None

    # ------------------------------------------------------------------ episodes
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._closed:
            raise not_ready_error(self, "reset", True)
        options = check_options(self, options, {"pose": self._check_pose})  # before anything changes
        super().reset(seed=seed)
        self._ready = False
        self.town = generate_town(self.np_random, self.config)
        self._build()
        self._k = 0
        if self.config.mode == "static":
            self._draw_pose()
            if "pose" in options:
                self._set_pose(**options["pose"])
            obs = self._image()
        else:
            self._start_flight()
            obs = self._flight_obs()
        self._ready = True
        return obs, self._info()

    def step(self, action):
        if not self._ready:
            raise not_ready_error(self, "step", self._closed)
        action = check_action_array(self, action, self.action_space.shape, clip=False)
        error = angle_between_deg(action, self._gravity)
        self._k += 1
        if self.config.mode == "static":
            self._draw_pose()
            obs = self._image()
            truncated = self._k >= self.config.max_steps
        else:
            truncated = self._k >= len(self.flight) - 1
            obs = self._flight_obs()
        info = self._info()
        info["angle_error"] = error
        info["is_success"] = bool(error <= self.config.success_deg)
        return obs, -float(error), False, truncated, info

    # ------------------------------------------------------------------ static
    def _draw_pose(self) -> None:
        cfg, rng = self.config, self.np_random
        tilt = np.radians(cfg.max_tilt_deg)
        self._roll, self._pitch = rng.uniform(-tilt, tilt, 2)
        self._yaw = rng.uniform(-np.pi, np.pi)
        xy = street_pose_sampler(self.town, rng)
        self._position = np.array([xy[0], xy[1], rng.uniform(*cfg.altitude_range)])
        self._rotation = euler_to_matrix(self._roll, self._pitch, self._yaw)
        self._gravity = gravity_from_attitude(self._roll, self._pitch)

    def _check_pose(self, pose) -> None:
        """``options["pose"]``: a dict of ``position`` (x, y, z) and ``roll``, ``pitch``, ``yaw``, all finite."""
        if self.config.mode != "static":
            raise ValueError(f"applies to mode='static' only; this env has mode={self.config.mode!r}")
        keys = ("position", "roll", "pitch", "yaw")
        if not isinstance(pose, Mapping) or set(pose) != set(keys):
            got = sorted(pose) if isinstance(pose, Mapping) else type(pose).__name__
            raise ValueError(f"must be a dict with exactly the keys {list(keys)}, got {got}")
        for key in keys[1:]:
            if not _finite_number(pose[key]):
                raise ValueError(f"{key}={pose[key]!r} must be a finite number (rad)")
        try:
            position = np.asarray(pose["position"], dtype=float)
        except (TypeError, ValueError):
            position = None
        if position is None or position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError(f"position={pose['position']!r} must be a finite (x, y, z)")

    def _set_pose(self, position, roll: float, pitch: float, yaw: float) -> None:
        position = np.asarray(position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError(f"pose position={position!r} must be a finite (x, y, z)")
        self._roll, self._pitch, self._yaw, self._position = float(roll), float(pitch), float(yaw), position
        self._rotation = euler_to_matrix(self._roll, self._pitch, self._yaw)
        self._gravity = gravity_from_attitude(self._roll, self._pitch)

    # ------------------------------------------------------------------ flight
    def _start_flight(self) -> None:
        cfg, rng = self.config, self.np_random
        self.flight = plan_flight(cfg, rng, origin=cfg.block_pitch)
        n, dt = len(self.flight), self.flight.dt
        bias = np.zeros((n, 3))
        if cfg.gyro_bias_walk > 0:
            bias = np.cumsum(rng.normal(0.0, cfg.gyro_bias_walk * np.sqrt(dt), (n, 3)), axis=0)
        self._gyro = self.flight.omega + bias + rng.normal(0.0, cfg.gyro_noise, (n, 3))
        self._accel = self.flight.specific_force + rng.normal(0.0, cfg.accel_noise, (n, 3))
        self._frame = np.zeros((cfg.image_size, cfg.image_size, 3), np.uint8)
        self._points = np.zeros((cfg.lidar_rays, 3), np.float32)

    def _flight_obs(self) -> dict:
        cfg, fl, k = self.config, self.flight, self._k
        self._position, self._rotation = fl.position[k], fl.rotation[k]
        self._roll, self._pitch, self._gravity = fl.roll[k], fl.pitch[k], fl.gravity[k]
        heading = self._rotation[:, 0]
        self._yaw = float(np.arctan2(heading[1], heading[0]))
        image_new, lidar_new = k % cfg.camera_every == 0, k % cfg.lidar_every == 0
        if image_new:
            self._frame = self._image()
        if lidar_new:
            self._points, _ = lidar_scan(self._client, self._position, self._rotation, self._directions,
                                         cfg.lidar_range, cfg.lidar_noise, self.np_random)
        return {
            "imu": np.r_[self._gyro[k], self._accel[k]].astype(np.float32),
            "image": self._frame.copy(),
            "image_new": int(image_new),
            "lidar": self._points.copy(),
            "lidar_new": int(lidar_new),
        }

    # ------------------------------------------------------------------ shared
    def _build(self) -> None:
        p.resetSimulation(physicsClientId=self._client)
        build_town(self._client, self.town)

    def _image(self, size: int | None = None) -> np.ndarray:
        cfg, town = self.config, self.town
        return render_rgb(self._client, self._position, self._rotation, size or cfg.image_size, cfg.fov, town.sky,
                          town.light_direction, town.light, cfg.shadows)

    def _info(self) -> dict:
        info = {
            "gravity": self._gravity.copy(),
            "roll": float(self._roll),
            "pitch": float(self._pitch),
            "yaw": float(self._yaw),
            "position": self._position.copy(),
            "time": self._k / self.config.imu_rate if self.config.mode == "flight" else 0.0,
            "is_success": False,
            "collision": False,
        }
        if self.config.mode == "flight":
            info["omega"] = self.flight.omega[self._k].copy()
            info["specific_force"] = self.flight.specific_force[self._k].copy()
        return info

    def render(self):
        """The current camera view at ``render_size`` with the true horizon drawn in (rgb_array)."""
        if self._closed:
            raise not_ready_error(self, "render", True)
        if self.town is None:
            return np.zeros((self.config.render_size, self.config.render_size, 3), np.uint8)
        from navzoo.envs.gravity.render import draw_horizon

        frame = self._image(self.config.render_size)
        return draw_horizon(frame, self._gravity, self.config.fov)

    def close(self) -> None:
        """Disconnect pybullet; ``step``, ``reset`` and ``render`` raise from now on; a second close is fine."""
        self._closed = True
        self._ready = False
        if getattr(self, "_client", -1) >= 0:
            try:
                p.disconnect(physicsClientId=self._client)
            except p.error:
                pass
            self._client = -1

    def __del__(self):
        self.close()

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict:
        """Everything but the physics client; the town is rebuilt from its record."""
        return {k: v for k, v in self.__dict__.items() if k != "_client"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if self._closed:  # a copy of a closed env is closed as well
            self._client = -1
            return
        self._client = p.connect(p.DIRECT)
        if self.town is not None:
            self._build()
