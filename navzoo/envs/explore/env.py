"""ExploreRooms-v0: explore a seeded indoor layout with two depth wedges (issue 57, paper 003)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from navzoo.core.config import build_config, check_render_mode
from navzoo.core.geometry import point_segment_distance
from navzoo.envs.explore.config import ExploreConfig
from navzoo.envs.explore.layouts import Layout, generate_layout
from navzoo.envs.explore.sensors import SeenRaster, beam_angles, cast_wedges, seen_polygons
from navzoo.envs.guards import check_action_array, check_options, env_name, not_ready_error

__all__ = ["ExploreRoomsEnv", "MILESTONES", "ODOMETRY_BOUND"]

#: |x|, |y| bound of the odometry space (m); a drifting estimate is clipped to it
ODOMETRY_BOUND = 1000.0

#: coverage fractions whose first time and path length the last step's info reports
MILESTONES = (0.5, 0.9, 0.95)


def _no_check(value) -> None:  # reset options are checked when the layout is built
    return None


def _arc(x, y, theta, v, w, dt):
    """One exact arc step of a constant twist (``navzoo.core.motion.integrate_unicycle``, scalar form)."""
    half = 0.5 * w * dt
    chord = v * dt * (math.sin(half) / half if half != 0.0 else 1.0)
    mid = theta + half
    return x + chord * math.cos(mid), y + chord * math.sin(mid), math.remainder(theta + w * dt, 2.0 * math.pi)


class ExploreRoomsEnv(gym.Env):
    """
    ## Description
    A differential-drive robot (the paper's Kobuki: 0.7 m/s, 180 deg/s, radius 0.18 m) explores
    an indoor layout with two planar depth sensors, as in paper 003 ("autonomous exploration
    with dual RGB-D sensors and a POMDP planner", ``docs/papers/exploration.md``). Each reset
    draws a layout (``navzoo.envs.explore.layouts``: ``rooms``, ``office`` or ``open``) from the
    env's generator, so a seed fixes the map; ``reset(options={"walls": ..., "start": ...})``
    loads a user map. The env keeps the ground truth (the free raster, the explorable area
    reachable from the start, the seen cells); mapping and planning belong to the agent
    (``navzoo.wrappers.ExplorationMap`` builds an occupancy grid from the observation).

    ## Action Space
    ``Box(-1, 1, (2,), float32)``: v = (a0 + 1) / 2 v_max in [0, v_max], w = a1 w_max. Actions
    outside the box are clipped; NaN or inf and a wrong shape raise ``ValueError``. The change
    of (v, w) per step is bounded by ``a_max dt`` and ``alpha_max dt``; the twist is held over
    ``dt`` (an exact arc).

    ## Observation Space
    ``Dict``:

    * ``ranges``: ``Box(0, max_range, (n_sensors n_beams,), float32)``, the depth per beam (m),
      sensor by sensor; 0 when blind (< ``min_range``), ``max_range`` without a return;
    * ``valid``: ``MultiBinary(n_sensors n_beams)``, 1 where the beam returned a depth in
      [min_range, max_range);
    * ``odometry``: ``Box((-1000, -1000, -pi), (1000, 1000, pi), (3,), float32)``, (x, y, theta)
      integrated from the measured twist, starting at the true start pose;
    * ``velocity``: ``Box((0, -w_max), (v_max, w_max), (2,), float32)``, the executed (v, w).

    ``sensor="rgbd"`` (the ``sim`` extra: pybullet) adds ``depth``: ``Box(0, max_range, (n_sensors,
    height, width), float32)``, planar depth images of both Kinects (``navzoo.envs.explore.rgbd``:
    the layout's walls extruded to 2.5 m, a table and a low box per room, cameras at
    ``mount_heights`` 0.45 / 0.35 m and ``mount_pitches`` 0 / 10 deg, ``image_size`` 160 x 120,
    intrinsics from ``core.pinhole``), 0 where there is no data (nearer than ``min_range`` or
    beyond ``max_range``). The furniture's boxes and table legs block the robot (it passes under
    table tops, at 0.72 m above its ``robot_height`` 0.5 m), the wedges and the ground truth.

    Beams of a sensor mounted at yaw psi point at psi + fov ((k + 0.5) / n - 1/2) in the robot
    frame (``navzoo.envs.explore.sensors``). Defaults: yaws 0 and -90 deg (the OCR is ambiguous
    about the second Kinect), 57 deg, 64 beams, 0.5-5 m. ``odometry_noise`` = (sv, sw) perturbs
    the measured twist: v (1 + sv e1), w + sw e2 with standard normal e.

    ## Rewards
    ``area_reward`` (1 per m^2) times the newly seen explorable area, minus ``time_cost``
    (0.01) per step, minus ``collision_penalty`` (10) on touching a wall (weights ours).

    ## Starting State
    The layout's start pose (clear of every wall by the robot radius + 0.1 m, uniform heading),
    at rest; the first observation is the scan from there, and its cells count as seen.

    ## Episode End
    ``terminated`` when the seen part of the explorable area reaches ``coverage_goal`` (0.95,
    ``is_success``) or the robot disc touches a wall (``collision``: point-segment distance of
    the centre below the radius); ``truncated`` after ``max_steps`` steps (``timeout``).

    ``info`` at every step: ``is_success``, ``collision``, ``timeout``, ``time`` (s),
    ``coverage`` (seen explorable / explorable), ``explored_area`` and ``explorable_area``
    (m^2), ``path_length`` (m), ``robot_pose`` (the true pose, for metrics; it is not in the
    observation). On the last step also ``time_to`` and ``path_to``: dicts ``{"50", "90", "95"}``
    of the first time (s) and path length (m) at 50 / 90 / 95 % coverage (None if never), and
    ``coverage_curve``: ``{"time", "path", "coverage"}`` lists sampled every ``curve_interval``
    (2 s) of simulated time plus the last step. ``env.unwrapped.ground_truth()`` gives the
    rasters (free, explorable, seen) and the layout.

    ## Arguments
    ```python
    import gymnasium as gym
    import navzoo
    env = gym.make("ExploreRooms-v0", layout="office", size=(20, 10), max_steps=6000)
    obs, info = env.reset(seed=3)
    obs, info = env.reset(options={"walls": [[0, 0, 6, 0], [6, 0, 6, 4], [6, 4, 0, 4], [0, 4, 0, 0]],
                                   "start": (1.0, 1.0, 0.0), "size": (6, 4)})
    ```
    Every field of ``ExploreConfig`` is a keyword (``navzoo.core.config.describe(ExploreConfig)``);
    unknown keys and out-of-range values raise ``ValueError``. Reset options: ``layout`` (a
    ``Layout``), or ``walls`` (S, 4) with ``start`` (x, y[, theta]) and optional ``size``
    (default: the config's); bad values raise ``ValueError`` naming them.

    ## Version History
    * v0: initial release.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        check_render_mode(render_mode, self.metadata)
        self.config: ExploreConfig = build_config(ExploreConfig, kwargs)
        cfg = self.config
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / cfg.dt))}
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        shape = (cfg.n_sensors * cfg.n_beams,)
        bound = np.float32(ODOMETRY_BOUND)
        self.observation_space = spaces.Dict({
            "ranges": spaces.Box(0.0, cfg.max_range, shape, np.float32),
            "valid": spaces.MultiBinary(shape[0]),
            "odometry": spaces.Box(np.array([-bound, -bound, -np.pi], np.float32),
                                   np.array([bound, bound, np.pi], np.float32), (3,), np.float32),
            "velocity": spaces.Box(np.array([0.0, -cfg.w_max], np.float32),
                                   np.array([cfg.v_max, cfg.w_max], np.float32), (2,), np.float32),
        })
        self.angles = beam_angles(cfg.mount_yaws, cfg.fov, cfg.n_beams)
        self._rig = self.furniture = self.mounts = None
        if cfg.sensor == "rgbd":
            from navzoo.envs.explore.rgbd import kinect_mounts

            self.mounts = kinect_mounts(cfg.mount_yaws, cfg.mount_heights, cfg.mount_pitches)
            w, h = cfg.image_size
            self.observation_space = spaces.Dict({
                **self.observation_space.spaces,
                "depth": spaces.Box(0.0, cfg.max_range, (cfg.n_sensors, h, w), np.float32)})
        self._closed = False
        self._ready = False
        self.layout: Layout | None = None

    # ground truth --------------------------------------------------------------------------
    def ground_truth(self) -> dict:
        """Copies of the ground truth: ``free``, ``explorable`` and ``seen`` rasters, the ``layout``,
        ``resolution`` and ``pose`` (for metrics and plots; agents must not read it)."""
        if self.layout is None:
            raise not_ready_error(self, "ground_truth", self._closed)
        return {"free": self._free.copy(), "explorable": self._explorable.copy(), "seen": self._seen.seen.copy(),
                "layout": self.layout, "resolution": self.config.resolution, "pose": self._pose()}

    def _pose(self) -> np.ndarray:
        return np.array([self._x, self._y, self._theta])

    # gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._closed:
            raise not_ready_error(self, "reset", True)
        options = check_options(self, options, {"layout": _no_check, "walls": _no_check, "start": _no_check,
                                                "size": _no_check})
        super().reset(seed=seed)
        cfg = self.config
        self.layout = self._layout(options)
        res = cfg.resolution
        truth = self._furnish() if cfg.sensor == "rgbd" else self.layout
        self._walls = truth.walls
        self._free = truth.raster(res)
        self._explorable = truth.explorable(res)
        if self.furniture is not None:
            self._free &= ~self._solid_cells(res)
            self._explorable &= self._free
        self._n_explorable = int(np.count_nonzero(self._explorable))
        self._segments = np.ascontiguousarray(self._walls[None], dtype=np.float64)
        self._seen = SeenRaster(self._free.shape, res)
        self._n_seen = 0
        self._x, self._y, self._theta = (float(v) for v in self.layout.start)
        self._v = self._w = 0.0
        self._odom = np.array(self.layout.start, dtype=np.float64)
        self._steps, self._path = 0, 0.0
        self._time_to: dict[str, float | None] = {f"{round(100 * m)}": None for m in MILESTONES}
        self._path_to: dict[str, float | None] = dict(self._time_to)
        self._curve: dict[str, list] = {"time": [], "path": [], "coverage": []}
        self._next_sample = 0.0
        self._observe()
        self._record()
        self._ready = True
        return self._observation(), self._info(False, False, False)

    def _layout(self, options: dict) -> Layout:
        cfg = self.config
        if "layout" in options:
            if set(options) != {"layout"}:
                raise ValueError(f"{env_name(self)}: reset option 'layout' excludes 'walls', 'start' and 'size'")
            if not isinstance(options["layout"], Layout):
                raise ValueError(f"{env_name(self)}: reset option 'layout' must be a Layout, "
                                 f"got {type(options['layout']).__name__}")
            layout = options["layout"]
        elif "walls" in options or "start" in options:
            if not {"walls", "start"} <= set(options):
                raise ValueError(f"{env_name(self)}: reset options 'walls' and 'start' go together; got "
                                 f"{sorted(options)}")
            start = tuple(np.asarray(options["start"], dtype=float).ravel())
            if len(start) == 2:
                start = (*start, float(self.np_random.uniform(-math.pi, math.pi)))
            try:
                layout = Layout.from_walls(options["walls"], options.get("size", cfg.size), start,
                                           robot_radius=cfg.robot_radius)
            except (ValueError, TypeError) as err:
                raise ValueError(f"{env_name(self)}: reset options: {err}") from None
        elif "size" in options:
            raise ValueError(f"{env_name(self)}: reset option 'size' needs 'walls' and 'start'")
        else:
            return generate_layout(cfg.layout, cfg.size, self.np_random, robot_radius=cfg.robot_radius)
        if abs(layout.robot_radius - cfg.robot_radius) > 1e-12:
            layout = Layout(layout.walls, layout.size, layout.start, layout.rooms, layout.kind, cfg.robot_radius)
        return layout

    def _furnish(self) -> Layout:
        """rgbd: furniture in the layout, the depth rig, and the layout with the furniture's collision edges."""
        from navzoo.envs.explore.rgbd import DepthRig, furnish

        cfg = self.config
        self.furniture = furnish(self.layout, self.np_random)
        if self._rig is not None:
            self._rig.close()
        w, h = cfg.image_size
        self._rig = DepthRig(self.layout, self.furniture, self.mounts, w, h, fov_deg=cfg.fov, far=cfg.max_range)
        walls = np.vstack([self.layout.walls, self.furniture.collision_segments(cfg.robot_height)])
        return Layout(walls, self.layout.size, self.layout.start, self.layout.rooms, self.layout.kind,
                      cfg.robot_radius)

    def _solid_cells(self, res: float) -> np.ndarray:
        """Cells whose centres lie inside a box or a table leg (not floor the robot can be on)."""
        ny, nx = self._free.shape
        xc, yc = (np.arange(nx) + 0.5) * res, (np.arange(ny) + 0.5) * res
        solid = np.zeros((ny, nx), dtype=bool)
        for x0, y0, x1, y1 in np.vstack([self.furniture.boxes.reshape(-1, 4), self.furniture.legs().reshape(-1, 4)]):
            solid[np.ix_((yc >= y0) & (yc <= y1), (xc >= x0) & (xc <= x1))] = True
        return solid

    def step(self, action):
        if not self._ready:
            raise not_ready_error(self, "step", self._closed)
        cfg = self.config
        a = check_action_array(self, action, (2,))
        v_cmd, w_cmd = 0.5 * (a[0] + 1.0) * cfg.v_max, a[1] * cfg.w_max
        dv, dw = cfg.a_max * cfg.dt, cfg.alpha_max * cfg.dt
        self._v = min(max(v_cmd, self._v - dv, 0.0), self._v + dv, cfg.v_max)
        self._w = min(max(w_cmd, self._w - dw, -cfg.w_max), self._w + dw, cfg.w_max)
        x, y, theta = _arc(self._x, self._y, self._theta, self._v, self._w, cfg.dt)
        self._path += math.hypot(x - self._x, y - self._y)
        self._x, self._y, self._theta = x, y, theta
        self._odometry()
        self._steps += 1
        collision = bool(point_segment_distance(np.array([x, y]), self._walls).min() < cfg.robot_radius)
        new = self._observe()
        success = self._n_seen >= cfg.coverage_goal * self._n_explorable
        self._record()
        reward = cfg.area_reward * new * cfg.resolution**2 - cfg.time_cost - (cfg.collision_penalty if collision else 0)
        terminated = success or collision
        timeout = not terminated and self._steps >= cfg.max_steps
        if terminated or timeout:
            self._sample(force=True)
        return self._observation(), float(reward), terminated, timeout, self._info(success, collision, timeout,
                                                                               last=terminated or timeout)

    def _odometry(self) -> None:
        cfg = self.config
        v, w = self._v, self._w
        sv, sw = cfg.odometry_noise
        if sv > 0.0 or sw > 0.0:
            e = self.np_random.standard_normal(2)
            v, w = v * (1.0 + sv * e[0]), w + sw * e[1]
        o = self._odom
        o[0], o[1], o[2] = _arc(o[0], o[1], o[2], v, w, cfg.dt)

    def _observe(self) -> int:
        """Cast the wedges from the true pose, mark what they see; returns the newly seen explorable cells."""
        cfg = self.config
        pose = (self._x, self._y, self._theta)
        true, self._ranges, self._valid = cast_wedges(pose, self.angles, self._segments, cfg.min_range, cfg.max_range,
                                                      cfg.range_noise, self.np_random)
        self._true = true
        new = self._seen.add(seen_polygons(pose, self.angles, true, cfg.min_range), self._explorable)
        self._n_seen += new
        return new

    def _coverage(self) -> float:
        return self._n_seen / self._n_explorable if self._n_explorable else 1.0

    def _record(self) -> None:
        """Milestones and the coverage curve after a step (or the reset)."""
        t, cov = self._steps * self.config.dt, self._coverage()
        for m in MILESTONES:
            key = f"{round(100 * m)}"
            if self._time_to[key] is None and cov >= m - 1e-12:
                self._time_to[key], self._path_to[key] = t, self._path
        self._sample()

    def _sample(self, force: bool = False) -> None:
        t = self._steps * self.config.dt
        if force or t >= self._next_sample - 1e-9:
            if self._curve["time"] and abs(self._curve["time"][-1] - t) < 1e-9:
                return
            self._curve["time"].append(round(t, 6))
            self._curve["path"].append(round(self._path, 6))
            self._curve["coverage"].append(round(self._coverage(), 6))
            if not force:
                self._next_sample += self.config.curve_interval

    def _observation(self) -> dict:
        cfg = self.config
        odom = self._odom.astype(np.float32)
        np.clip(odom[:2], -ODOMETRY_BOUND, ODOMETRY_BOUND, out=odom[:2])
        odom[2] = min(max(odom[2], -np.pi), np.pi)
        obs = {"ranges": self._ranges.ravel().astype(np.float32), "valid": self._valid.ravel().astype(np.int8),
               "odometry": odom, "velocity": np.array([self._v, self._w], dtype=np.float32)}
        if self._rig is not None:
            depth = self._rig.render(self._pose())
            depth[(depth < cfg.min_range) | (depth > cfg.max_range)] = 0.0  # the Kinect's blind zone and range
            obs["depth"] = depth.astype(np.float32)
        return obs

    def _info(self, success: bool, collision: bool, timeout: bool, last: bool = False) -> dict:
        area = self.config.resolution**2
        info = {"is_success": bool(success), "collision": bool(collision), "timeout": bool(timeout),
                "time": self._steps * self.config.dt, "coverage": self._coverage(),
                "explored_area": self._n_seen * area, "explorable_area": self._n_explorable * area,
                "path_length": self._path, "robot_pose": self._pose()}
        if last:
            info["time_to"], info["path_to"] = dict(self._time_to), dict(self._path_to)
            info["coverage_curve"] = {k: list(v) for k, v in self._curve.items()}
        return info

    def render(self):
        if self._closed:
            raise not_ready_error(self, "render", True)
        if self.render_mode == "rgb_array":
            if self.layout is None:
                raise not_ready_error(self, "render", False)
            from navzoo.envs.explore.render import render_world

            return render_world(self)
        return None

    def close(self) -> None:
        """Mark the env closed: ``step``, ``reset`` and ``render`` raise from now on; a second close is fine."""
        self._closed = True
        self._ready = False
        if self._rig is not None:
            self._rig.close()
            self._rig = None
        super().close()
