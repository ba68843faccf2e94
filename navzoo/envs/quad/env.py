"""QuadDepthAvoid-v1: a pybullet quadrotor that avoids obstacles from a depth image."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as p
from gymnasium import spaces

from navzoo.core.angles import wrap_angle
from navzoo.core.config import build_config, check_render_mode
from navzoo.core.rotations import quat_to_euler, quat_to_matrix
from navzoo.envs.guards import check_action_array, check_options, not_ready_error
from navzoo.envs.quad.camera import DepthCamera, body_column_fractions
from navzoo.envs.quad.config import CEILING, FLOOR, QuadConfig
from navzoo.envs.quad.controller import CascadedController
from navzoo.envs.quad.levels import LEVELS, Course, generate_course, mover_closest_approach, nearest_obstacle
from navzoo.envs.quad.reward import reward_terms
from navzoo.envs.quad.vehicle import BODY_HALF_EXTENTS, PHYSICS_DT, Quadrotor
from navzoo.envs.quad.world import build_world, move_movers

__all__ = ["QuadDepthAvoidEnv", "state_layout"]

#: normalisers of the state vector
VELOCITY_SCALE = 3.0  # m/s
RATE_SCALE = 4.0  # rad/s
ACCEL_SCALE = 20.0  # m/s^2
DISTANCE_SCALE = 25.0  # m
MOVER_RANGE = 10.0  # m; observed mover positions are divided by it (the depth range)
MOVER_SPEED_SCALE = 1.0  # m/s
BOUNDS_MARGIN = 1.0  # m beyond the corridor edges


def state_layout(config: QuadConfig) -> list[str]:
    """Names of the entries of ``obs["state"]``, in order."""
    names = ["vx_body", "vy_body", "vz_body", "p", "q", "r", "ax_body", "ay_body", "az_body",
             "qx", "qy", "qz", "qw", "prev_speed_action", "prev_yaw_rate_action"]
    if config.climb_action:
        names.append("prev_climb_action")
    names += ["goal_distance", "goal_bearing"]
    if config.observe_time:
        names.append("time_left")
    for k in range(config.observe_movers):
        names += [f"mover{k}_{field}" for field in ("present", "x", "y", "vx", "vy")]
    return names


def _check_level(level) -> None:
    """A curriculum level: an integer in ``LEVELS`` (1-4), not a bool or a float."""
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or level not in LEVELS:
        raise ValueError(f"level={level!r} is not one of {sorted(LEVELS)} (an integer)")


def _check_course(course) -> None:
    if not isinstance(course, Course):
        raise ValueError(f"must be a navzoo.envs.quad.levels.Course, got {type(course).__name__}")


#: the reset options and their checks (``navzoo.envs.guards.check_options``)
_RESET_OPTIONS = {"level": _check_level, "course": _check_course}


class QuadDepthAvoidEnv(gym.Env):
    """
    ## Description
    A quadrotor flies at a held altitude through a procedurally generated obstacle course
    (trees, boxes, walls with a gap, and at level 4 obstacles crossing the corridor) to a
    goal ahead, seeing an 84 x 84 forward depth image and its own state; the world of the
    GRU-A3C + curriculum paper (``spec/quad_gru_a3c.md``), rebuilt in pybullet (DIRECT
    mode, TinyRenderer, 240 Hz physics). A cascaded controller (velocity -> attitude ->
    rates -> motors, ``navzoo.envs.quad.controller``) tracks the commanded forward speed
    and yaw rate and holds altitude.

    ## Action Space
    ``Box(-1, 1, (2,), float32)`` (``(3,)`` with ``climb_action=True``), mapped affinely:

    | index | action | range |
    |---|---|---|
    | 0 | forward speed | ``speed_range * speed_scale`` = [0.5, 2.5] m/s (paper [0.05, 0.25] x 10) |
    | 1 | yaw rate | [-pi/4, pi/4] rad/s (positive turns left) |
    | 2 | climb rate (optional) | [-0.5, 0.5] m/s |

    Actions outside the box are clipped; NaN or inf raises ``ValueError``. The action must
    have the action space's shape exactly, ``(2,)`` (``(3,)``; a list or tuple is fine):
    ``(1, 2)``, ``(2, 1)``, a scalar or another length raise ``ValueError`` naming the
    shape, in every navzoo env.

    ## Observation Space
    ``Dict``:

    - ``depth``: ``Box(0, 255, (1, 84, 84), uint8)``, metric planar depth clipped to
      ``max_depth`` = 10 m and scaled to grey levels (the paper's format, ready for SB3's
      CNN); ``depth_dtype="float32"`` gives ``Box(0, 1, ..., float32)`` instead. Row 0 is
      the top of the image. Optional Gaussian noise, pixel dropout (reads max depth) and
      camera-pose jitter. ``depth_frames=k`` stacks the last k images on the channel
      axis, ``(k, 84, 84)``, oldest first (a reset repeats the first image), so that a
      convolutional encoder sees obstacle motion directly. The movers are kinematic: they
      stand still during a control period and are moved at its end, before the image is
      taken, to where they stand during the next one, so an image shows them where the
      next action will meet them (v0, ``mover_order="after_image"``: at the start of the
      next period, after the image).
    - ``state``: ``Box(-1, 1, (17,), float32)`` (18 with the climb action), clipped:

      | index | entry | scale |
      |---|---|---|
      | 0-2 | body-frame velocity | / 3 m/s |
      | 3-5 | body angular velocity (p, q, r) | / 4 rad/s |
      | 6-8 | body-frame acceleration (finite difference over the step) | / 20 m/s^2 |
      | 9-12 | orientation quaternion (x, y, z, w) | - |
      | 13-14 (15) | previous action | - |
      | -2 | horizontal goal distance | / 25 m |
      | -1 | goal bearing in the body yaw frame (left positive) | / pi |
      | (last) | with ``observe_time=True``: fraction of ``max_steps`` left, 1 at reset | - |

      The time-out ends the episode with a -200 penalty, so without ``time_left`` that
      penalty depends on a step count the agent cannot see; ``observe_time`` makes the
      state Markov again (Pardo et al. 2018, "Time limits in reinforcement learning").

      With ``observe_movers=k`` (privileged, not the paper's observation: an upper bound
      on what knowing the movers is worth), 5 entries per mover for the k nearest, nearest
      first: present (1, or 0 with the rest 0 when there are fewer movers), position
      relative to the vehicle in its yaw frame / 10 m, world velocity in that frame / 1 m/s,
      where the movers stand during the next control period.

      ``state_layout(config)`` lists the names.

    ## Rewards
    ``R = r_c + r_d + r_g + r_h + r_s`` (Eqs. 3-10, ``navzoo.envs.quad.reward``): clearance
    from the minimum depth of the central 40 x 40 window (0 above 0.5 m, linear below,
    -200 on a crash), progress 10 per metre of goal distance gained, +200 at the goal,
    heading 0.5 cos(velocity-to-goal angle), -1 per step and -200 on time-out. With
    ``mover_clearance_scale`` > 0 (ours, off by default, a training signal read from the
    simulator) a sixth term r_m costs a predicted close approach to a mover. ``info``
    has the terms under ``reward_terms``.

    ## Starting State
    The vehicle hovers at ``altitude`` (1.5 m) at the origin with a heading within
    +-0.3 rad of the corridor axis; the course is drawn from the current level
    (``navzoo.envs.quad.levels``); the goal is ``goal_distance`` ahead with a random
    lateral offset.

    ## Episode End
    ``terminated`` on reaching the goal (horizontal distance < ``goal_radius`` = 1 m,
    ``is_success``), on a collision (any pybullet contact of the vehicle: obstacle or
    ground, ``collision``), on leaving the corridor or the altitude band
    (``out_of_bounds``), or when the tilt exceeds ``flip_tilt`` (``flipped``); the last
    three get the crash penalty. ``truncated`` after ``max_steps`` (200) with
    ``info["timeout"]``; the env owns its time limit.

    ``info`` every step: ``is_success``, ``collision``, ``out_of_bounds``, ``flipped``,
    ``timeout``, ``hit`` (on a collision: ``"ground"`` or the kind of the nearest obstacle,
    ``"tree"`` / ``"box"`` / ``"wall"`` / ``"mover"``; else ``""``), ``time`` (s), ``level``,
    ``goal_distance`` (m), ``path_length``
    (horizontal, m), ``min_depth`` (d_min of the central window, m), ``position``
    (world, m), ``reward_terms``. Training signals read from the simulator (the observation
    is unchanged): with ``info_movers=k``, ``movers`` (k, 5); with ``info_mover_columns=p``,
    ``mover_columns`` (image_size / p,), per strip of p image columns the fraction of its
    pixels that show a mover in the newest noise-free depth image (pybullet's segmentation
    buffer), left strip first.

    ## Privileged interface
    Read-only attributes of ``env.unwrapped`` for oracle agents (the course planner,
    ``navzoo.agents.classical.CoursePlanner``) and analysis; they are no part of the
    observation, and agents read them without importing this package:

    - ``course``: the current ``navzoo.envs.quad.levels.Course`` (None before the first
      reset): ``goal`` (2,), ``width``, ``trees``, ``boxes``, ``movers`` (K, 5),
      ``mover_positions(t)`` (the movers' centres t s after the reset) and
      ``occupancy(xs, ys, movers_at=None)`` (the static obstacles rasterised on a grid);
    - ``state_layout``: the names of the ``state`` entries (``state_layout(config)``);
    - ``distance_scale``: metres per unit of the ``goal_distance`` entry (25);
    - ``config``: the ``QuadConfig`` (``control_period``, ``speed_limits``, ...).

    ## Arguments
    ```python
    import gymnasium as gym
    import navzoo
    env = gym.make("QuadDepthAvoid-v1", level=3, depth_noise=0.05, render_mode="rgb_array")
    env.unwrapped.set_level(4)            # from the next reset on
    env.reset(options={"level": 2})       # or at this reset
    env.reset(options={"course": course}) # a hand-made navzoo.envs.quad.levels.Course
    ```
    Every field of ``QuadConfig`` is a keyword; unknown keys and out-of-range values
    raise ``ValueError`` naming the key.

    ``reset`` options: ``level`` (an integer 1-4) and ``course`` (a ``Course``); ``None`` and
    ``{}`` are fine. Options that are not a dict, other keys, and values of the wrong type
    or range raise ``ValueError`` naming the option and the value, before the env changes.
    Misuse raises (``navzoo.envs.guards``, the same in every navzoo env): ``step`` before
    the first ``reset`` raises ``gymnasium.error.ResetNeeded``, also on the raw class;
    ``step``, ``reset`` or ``render`` after ``close`` raise
    ``gymnasium.error.ClosedEnvironmentError`` (closing twice is fine).

    ## Version History
    * v1: the movers are moved before the depth image is taken, so an image shows them where
      the next action meets them (v0 drew them one control period late), and the camera's
      near plane is 0.01 m (v0: 0.05 m, so obstacles 2-7 cm ahead of the camera read as open
      space). The clearance reward and ``info["min_depth"]`` follow the image; dynamics and
      collisions are unchanged.
    * v0: initial release. Still registered as this class with ``near=0.05,
      mover_order="after_image"``, which reproduces its observations exactly.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    distance_scale: float = DISTANCE_SCALE  # the goal-distance normaliser (privileged interface)

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        check_render_mode(render_mode, self.metadata)
        self.config: QuadConfig = build_config(QuadConfig, kwargs)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.config.control_period))}
        cfg = self.config
        n_act = 3 if cfg.climb_action else 2
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), np.float32)
        size = cfg.image_size
        frames = cfg.depth_frames
        if cfg.depth_dtype == "uint8":
            depth_space = spaces.Box(0, 255, (frames, size, size), np.uint8)
        else:
            depth_space = spaces.Box(0.0, 1.0, (frames, size, size), np.float32)
        self.state_layout = state_layout(cfg)
        self.observation_space = spaces.Dict({
            "depth": depth_space,
            "state": spaces.Box(-1.0, 1.0, (len(self.state_layout),), np.float32),
        })
        self.level = cfg.level
        self._client = -1
        self._closed = False
        self._ready = False  # reset() done and close() not: the first test step() makes
        self._connect()
        self.course: Course | None = None

    # ------------------------------------------------------------------ setup
    def _connect(self) -> None:
        self._client = p.connect(p.DIRECT)
        cfg = self.config
        self.vehicle = Quadrotor(self._client, cfg)
        self.camera = DepthCamera(self._client, cfg)
        self.controller = CascadedController(
            cfg.mass, cfg.inertia, cfg.arm_length, cfg.drag_torque_ratio, self.vehicle.max_motor_thrust,
            cfg.max_tilt, cfg.linear_drag,
        )

    def _build(self) -> None:
        c = self._client
        p.resetSimulation(physicsClientId=c)
        p.setTimeStep(PHYSICS_DT, physicsClientId=c)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        self._movers = build_world(c, self.course)
        self.vehicle.spawn((0.0, 0.0, self.config.altitude), self._yaw0)

    def set_level(self, level: int) -> None:
        """Use curriculum level ``level`` (1-4) from the next reset on; ``config.level`` follows."""
        _check_level(level)
        self.level = int(level)
        if self.config.level != self.level:
            self.config = dataclasses.replace(self.config, level=self.level)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if self._closed:
            raise not_ready_error(self, "reset", True)
        options = check_options(self, options, _RESET_OPTIONS)  # before anything changes
        super().reset(seed=seed)
        if "level" in options:
            self.set_level(options["level"])
        rng = self.np_random
        self._ready = False
        if "course" in options:
            self.course = options["course"]
        else:
            self.course = generate_course(rng, self.level, self.config.levels)
            if not self.config.movers:  # removed after drawing, so the rest of the course is unchanged
                self.course = dataclasses.replace(self.course, movers=np.zeros((0, 5)))
        yaw0 = float(rng.uniform(-0.3, 0.3))  # drawn always, so a course option leaves the stream unchanged
        self._yaw0 = yaw0 if self.course.start_yaw is None else float(self.course.start_yaw)
        self._build()
        self.controller.reset(self.config.altitude, self._yaw0)
        self._steps = 0
        self._path_length = 0.0
        self._prev_action = np.zeros(self.action_space.shape, dtype=np.float64)
        self._velocity = (0.0, 0.0, 0.0)
        self._accel = np.zeros(3)
        self._state = self.vehicle.state()
        self._goal_distance = self._distance_to_goal(self._state[0])
        obs, d_min = self._observe()
        self._ready = True
        return obs, self._info(d_min, dict.fromkeys(("collision", "out_of_bounds", "flipped", "timeout"), False),
                               False, None)

    def step(self, action):
        if not self._ready:
            raise not_ready_error(self, "step", self._closed)
        a = check_action_array(self, action, self.action_space.shape)
        cfg = self.config
        lo, hi = cfg.speed_limits
        speed = lo + (a[0] + 1.0) / 2.0 * (hi - lo)
        yaw_rate = a[1] * cfg.yaw_rate_max
        climb = a[2] * cfg.climb_rate_max if cfg.climb_action else 0.0
        start = self._state[0]
        collision = self._fly(float(speed), float(yaw_rate), float(climb))
        self._steps += 1
        self._prev_action = a
        if self._movers and cfg.mover_order == "before_image":  # to where they stand during the next step,
            move_movers(self._client, self.course, self._movers, self._steps * cfg.control_period)  # then the image

        pos, orn, vel, _ = self._state
        self._path_length += math.hypot(pos[0] - start[0], pos[1] - start[1])
        self._accel = (np.asarray(vel) - np.asarray(self._velocity)) / cfg.control_period
        self._velocity = vel
        half = self.course.width / 2.0 + BOUNDS_MARGIN
        out = (abs(pos[1]) > half or pos[0] < -3.0 or pos[0] > self.course.goal[0] + 5.0
               or pos[2] > CEILING or pos[2] < FLOOR)
        flipped = self.vehicle.tilt(orn) > cfg.flip_tilt
        crash = collision or out or flipped
        before, self._goal_distance = self._goal_distance, self._distance_to_goal(pos)
        success = not crash and self._goal_distance < cfg.goal_radius
        terminated = crash or success
        timeout = not terminated and self._steps >= cfg.max_steps
        obs, d_min = self._observe()
        terms = reward_terms(cfg, d_min=d_min, goal_distance_before=before, goal_distance=self._goal_distance,
                             heading_error=self._heading_error(pos, orn, vel), success=success, crash=crash,
                             timeout=timeout, mover_approach=self._mover_approach(pos, vel))
        flags = {"collision": collision, "out_of_bounds": bool(out), "flipped": bool(flipped), "timeout": timeout}
        hit = self._hit(pos) if collision else ""
        return obs, float(sum(terms.values())), terminated, timeout, self._info(d_min, flags, success, terms, hit)

    def _hit(self, pos) -> str:
        """What a collision at ``pos`` hit: the ground, or the kind of the nearest obstacle."""
        if pos[2] < FLOOR + BODY_HALF_EXTENTS[2] + 0.05:
            return "ground"
        # the movers stood during this step where they stand at its start (either mover_order)
        return nearest_obstacle(self.course, pos[:2], (self._steps - 1) * self.config.control_period)[0]

    def render(self):
        if self._closed:
            raise not_ready_error(self, "render", True)
        if self.render_mode != "rgb_array":
            return None
        from navzoo.envs.quad.render import render_frame

        return render_frame(self)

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

    # ------------------------------------------------------------------ dynamics
    def _fly(self, speed: float, yaw_rate: float, climb: float) -> bool:
        """One control period of physics; True on a contact of the vehicle."""
        cfg = self.config
        c = self._client
        body = self.vehicle.body
        if self._movers and cfg.mover_order == "after_image":  # v0: moved only now, after the last image
            move_movers(c, self.course, self._movers, self._steps * cfg.control_period)
        every = cfg.controller_every
        dt_c = every * PHYSICS_DT
        pos, orn, vel, omega = self._state
        commands = None
        collided = False
        for k in range(cfg.physics_steps):
            if k % every == 0:
                commands = self.controller.update(dt_c, pos, orn, vel, omega, speed, yaw_rate, climb,
                                                  (FLOOR + 0.2, CEILING - 0.5))
            self.vehicle.apply(commands, pos, orn, vel)
            p.stepSimulation(physicsClientId=c)
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
            vel, omega = p.getBaseVelocity(body, physicsClientId=c)
            if (k + 1) % every == 0 and p.getContactPoints(bodyA=body, physicsClientId=c):
                collided = True
                break
        self._state = (pos, orn, vel, omega)
        return collided

    # ------------------------------------------------------------------ observation
    def _distance_to_goal(self, pos) -> float:
        return math.hypot(self.course.goal[0] - pos[0], self.course.goal[1] - pos[1])

    def _goal_bearing(self, pos, orn) -> float:
        yaw = quat_to_euler(orn)[2]
        return float(wrap_angle(math.atan2(self.course.goal[1] - pos[1], self.course.goal[0] - pos[0]) - yaw))

    def _heading_error(self, pos, orn, vel) -> float:
        to_goal = math.atan2(self.course.goal[1] - pos[1], self.course.goal[0] - pos[0])
        if math.hypot(vel[0], vel[1]) > 0.1:
            direction = math.atan2(vel[1], vel[0])
        else:
            direction = quat_to_euler(orn)[2]
        return float(wrap_angle(to_goal - direction))

    def _mover_approach(self, pos, vel) -> float:
        """d_cpa of the ``mover_clearance`` term (m; inf when the term is off or there are no movers)."""
        cfg = self.config
        if not cfg.mover_clearance_scale or not len(self.course.movers):
            return float("inf")
        edge = mover_closest_approach(self.course, pos[:2], vel[:2], self._steps * cfg.control_period,
                                      cfg.mover_clearance_horizon)
        return edge - max(BODY_HALF_EXTENTS[:2])

    def _mover_rows(self, pos, orn) -> np.ndarray:
        """(K, 5) rows per mover of the course, sorted along x: (in range, x, y, vx, vy) in the
        yaw frame, positions / ``MOVER_RANGE`` and velocities / ``MOVER_SPEED_SCALE`` (not
        clipped); "in range" is 1 when the mover's centre is within ``MOVER_RANGE``."""
        movers = self.course.movers
        if not len(movers):
            return np.zeros((0, 5))
        t, dt = self._steps * self.config.control_period, 1e-3
        now = self.course.mover_positions(t)
        velocity = (self.course.mover_positions(t + dt) - now) / dt  # the triangle wave's slope
        yaw = quat_to_euler(orn)[2]
        c, s = math.cos(yaw), math.sin(yaw)
        to_yaw = np.array([[c, s], [-s, c]])  # world -> yaw frame
        rel = (now - np.asarray(pos[:2])) @ to_yaw.T
        rows = np.empty((len(movers), 5))
        rows[:, 0] = np.hypot(rel[:, 0], rel[:, 1]) <= MOVER_RANGE
        rows[:, 1:3] = rel / MOVER_RANGE
        rows[:, 3:5] = velocity @ to_yaw.T / MOVER_SPEED_SCALE
        return rows[np.argsort(movers[:, 0], kind="stable")]

    def _mover_state(self, pos, orn) -> np.ndarray:
        """``observe_movers`` entries: per nearest mover (present, x, y, vx, vy) in the yaw frame."""
        k = self.config.observe_movers
        out = np.zeros((k, 5))
        rows = self._mover_rows(pos, orn)
        if len(rows):
            order = np.argsort(np.hypot(rows[:, 1], rows[:, 2]))[:k]
            out[:len(order)] = rows[order]
            out[:len(order), 0] = 1.0  # present, in range or not
        return out.ravel()

    def _mover_info(self) -> np.ndarray:
        """``info["movers"]``: the first ``info_movers`` rows of :meth:`_mover_rows`, clipped to
        +-1 and zero-padded."""
        k = self.config.info_movers
        out = np.zeros((k, 5))
        rows = self._mover_rows(self._state[0], self._state[1])[:k]
        out[:len(rows)] = np.clip(rows, -1.0, 1.0)
        return out

    def _observe(self) -> tuple[dict, float]:
        cfg = self.config
        pos, orn, vel, omega = self._state
        eye, forward, up = self.camera.pose(pos, orn, self.np_random)
        if cfg.info_mover_columns:
            clean, seen = self.camera.depth_and_segmentation(eye, forward, up)
            self._mover_columns = body_column_fractions(seen, self._movers, cfg.info_mover_columns)
        else:
            clean = self.camera.depth(eye, forward, up)
        self._last_depth = clean
        lo = (cfg.image_size - cfg.clearance_window) // 2
        d_min = float(clean[lo:lo + cfg.clearance_window, lo:lo + cfg.clearance_window].min())
        measured = self.camera.corrupt(clean, self.np_random) if cfg.depth_noise or cfg.depth_dropout else clean
        to_body = np.array(quat_to_matrix(orn)).reshape(3, 3).T  # one rotation for the three body vectors
        state = np.concatenate([
            to_body @ np.asarray(vel, dtype=np.float64) / VELOCITY_SCALE,
            to_body @ np.asarray(omega, dtype=np.float64) / RATE_SCALE,
            to_body @ np.asarray(self._accel, dtype=np.float64) / ACCEL_SCALE,
            orn,
            self._prev_action,
            [self._goal_distance / DISTANCE_SCALE, self._goal_bearing(pos, orn) / math.pi],
            [1.0 - self._steps / cfg.max_steps] if cfg.observe_time else [],
            self._mover_state(pos, orn) if cfg.observe_movers else [],
        ])
        depth = self.camera.encode(measured)
        if cfg.depth_frames > 1:  # the last depth_frames images, oldest first; a reset repeats the first one
            if self._steps == 0:
                self._depth_stack = np.repeat(depth, cfg.depth_frames, axis=0)
            else:
                self._depth_stack = np.concatenate([self._depth_stack[1:], depth], axis=0)
            depth = self._depth_stack.copy()
        obs = {"depth": depth, "state": np.clip(state, -1.0, 1.0).astype(np.float32)}
        return obs, d_min

    def _info(self, d_min: float, flags: dict, success: bool, terms: dict | None, hit: str = "") -> dict:
        return {
            "is_success": bool(success),
            **{k: bool(v) for k, v in flags.items()},
            "hit": hit,
            "time": self._steps * self.config.control_period,
            "level": self.level,
            "goal_distance": self._goal_distance,
            "path_length": self._path_length,
            "min_depth": d_min,
            "position": np.asarray(self._state[0], dtype=np.float64),
            "reward_terms": terms or dict.fromkeys(("clearance", "progress", "goal", "heading", "step", "mover"), 0.0),
            **({"movers": self._mover_info()} if self.config.info_movers else {}),
            **({"mover_columns": self._mover_columns.copy()} if self.config.info_mover_columns else {}),
        }

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict:
        """Everything needed to rebuild the pybullet world and continue identically."""
        state = {k: v for k, v in self.__dict__.items() if k not in ("_client", "vehicle", "camera", "controller")}
        if self._closed:  # nothing to rebuild: the copy is closed as well
            return state
        if self.course is not None:
            state["_vehicle_state"] = self.vehicle.state()
            state["_thrusts"] = list(self.vehicle.thrusts)
        state["_controller_state"] = self.controller.get_state()
        return state

    def __setstate__(self, state: dict) -> None:
        if state.get("_closed"):
            self.__dict__.update(state)
            self._client = -1
            return
        vehicle_state = state.pop("_vehicle_state", None)
        thrusts = state.pop("_thrusts", None)
        controller_state = state.pop("_controller_state")
        self.__dict__.update(state)
        self._connect()
        self.controller.set_state(controller_state)
        if self.course is not None:
            self._build()
            if self._movers:  # where the last step (or reset) left them
                steps = self._steps if self.config.mover_order == "before_image" else max(self._steps - 1, 0)
                move_movers(self._client, self.course, self._movers, steps * self.config.control_period)
            self.vehicle.set_state(vehicle_state, thrusts)
