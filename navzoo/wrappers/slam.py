"""``SlamPose``: DynamicObstacleNav-v0 driven from a PHD-SLAM pose estimate (paper 002, SRCKF-PHD-SLAM).

The paper ("SLAM with a square-root cubature Kalman filter and the PHD filter", Robot journal,
Beijing Jiaotong University; ``spec/phd_slam.md``) benchmarks SRCKF-PHD-SLAM against
RB-PHD-SLAM (Mullane et al. 2011) on a landmark world. This wrapper plugs the same filter
(``navzoo.estimators.slam.PHDSLAM``) into the nav env, with the env's static poles
(``num_poles > 0``) as the point landmarks, so a navigation policy can drive on the estimated
pose instead of the true one (issue 56, item 8).

Each step, per world:

1. Odometry: the twist the robot executed during the step (the engine's ``v``, ``w`` after
   acceleration limits) plus Gaussian noise ``N(0, diag(sigma_v^2, sigma_w^2))``.
2. Detections, a scan of (range, bearing) rows from the true pose after the step:

   - ``detections="oracle"``: the poles *visible* to the sensor (centre within
     ``sensor.max_range``, bearing within ``sensor.fov / 2``, and the ray from the robot to
     the pole centre not blocked by another obstacle, pole, box or wall before it reaches the
     pole's surface; ``visible_poles``, which uses the env's ray caster
     ``navzoo.core.raycast.cast_rays``), each detected with probability ``sensor.p_d``, with
     range / bearing noise ``sensor.sigma_r`` / ``sensor.sigma_b``, plus
     Poisson(``sensor.clutter_rate``) clutter uniform in ``[0, max_range] x [-fov/2, fov/2]``
     (the clutter model of ``RangeBearingSensor.measure``; ``oracle_scan``).
   - ``detections="laser"``: the env's own noisy laser scan cut into blobs (``laser_blobs``):
     neighbouring beams (cyclically, the laser covers 360 deg) that both return and differ in
     range by at most ``BLOB_JUMP`` (0.15 m) form a cluster; a cluster whose points span at
     most ``2 pole_radius + BLOB_SLACK`` (0.1 m) and that stands in front of both neighbouring
     beams (they return nothing or read farther: not a slice of a wall seen at a grazing
     angle, nor of something partly hidden) is a round blob, reported at the circular
     mean bearing of its beams and at its nearest range plus ``pole_radius`` (the centre lies
     one radius behind the nearest surface point). Moving obstacles seen as small blobs and
     corners of walls or boxes become clutter for the filter; no extra noise or clutter is
     added (the scan's own noise is the noise).
3. ``PHDSLAM.step(odometry, dt, scan)``; the filter is ``reset(pose0)`` at every env reset with
   the true start pose (anchored to the start, as is standard, so its map is in the world frame).
4. Dead reckoning: the same noisy odometry integrated by ``navzoo.core.motion.integrate_pose``.

``pose_source`` picks the pose the observation is computed from: ``"slam"`` (the filter's
estimate), ``"odometry"`` (dead reckoning alone) or ``"true"`` (the env's pose; the noise,
detections and filter still run, so ``info`` stays comparable, and the observation is
returned untouched). Only the goal slots change: the goal distance and the sin / cos of the
heading error (``observation_layout``'s ``goal_distance`` and ``heading``, or ``obs["goal"]``
for ``observation_type="dict"``), recomputed from the chosen pose by the engine's own formula.
The observation space is unchanged, so shipped checkpoints run as they are.

``info`` at every step and at reset (names fixed; the SLAM evaluation callback reads them):
``slam_pose`` (3,) the pose used; ``slam_position_error`` (m) and ``slam_heading_error``
(rad, wrapped, absolute) of that pose against the true one; ``slam_ospa``: OSPA (c = 5 m,
p = 1; ``navzoo.estimators.slam.metrics.ospa``) of the filter's extracted map against the
poles seen so far (0 when both are empty, 5 when exactly one is); ``slam_count``: the
filter's expected landmark count. "Seen so far": with oracle detections, the poles detected
at least once this episode (the definition of the stand-alone ``Scenario``); with laser
detections, the poles visible at least once (``visible_poles``), as no detection is labelled.

Numbers (all ours; the paper's world is not the nav arena): ``sigma_v`` 0.05 m/s (10 % of the
default ``v_max``) and ``sigma_w`` 0.1 rad/s (~5.7 deg/s); the default sensor has the laser's
range and its 360 deg field of view, ``sigma_r`` 0.05 m, ``sigma_b`` 1 deg, ``p_d`` 0.95 (the
seed's), 1 clutter detection per scan and a range buffer of 10 % of the range; 20 particles.

Randomness: each world has one ``np.random.Generator`` (noise, detections, and the seed of a
fresh ``PHDSLAM`` at every reset); it starts from ``seed`` and is re-seeded from
``(seed, s)`` when the env is reset with ``seed=s``, so the same seeds give the same run. The
vector twin seeds world i with ``seed + i`` (and ``s + i``), as the native vector env does, so
it equals ``num_envs`` single wrappers made with ``seed + i`` and reset with ``s + i``.

    env = SlamPose(gym.make("DynamicObstacleNav-v0", num_poles=12), pose_source="slam", seed=0)
    venv = SlamPoseVector(gym.make_vec("DynamicObstacleNav-v0", num_envs=8, num_poles=12), seed=0)

"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorWrapper

from navzoo.core.angles import wrap_angle
from navzoo.core.motion import integrate_pose
from navzoo.core.raycast import cast_rays
from navzoo.envs.nav2d.spaces import observation_layout
from navzoo.estimators.filters import range_bearing
from navzoo.estimators.slam import PHDSLAM, OdometryModel, RangeBearingSensor
from navzoo.estimators.slam.metrics import ospa
from navzoo.wrappers.perception import engine_of

__all__ = ["SlamPose", "SlamPoseVector", "POSE_SOURCES", "DETECTIONS", "visible_poles", "oracle_scan",
           "laser_blobs", "goal_slots", "default_sensor"]

POSE_SOURCES = ("slam", "odometry", "true")
DETECTIONS = ("oracle", "laser")
OSPA_C, OSPA_P = 5.0, 1.0
BLOB_JUMP = 0.15  # m, largest range step between neighbouring beams of one blob (ours)
BLOB_SLACK = 0.1  # m, a blob spans at most 2 pole_radius + this (ours)
_OCCLUSION_TOL = 1e-6  # m
INFO_KEYS = ("slam_pose", "slam_position_error", "slam_heading_error", "slam_ospa", "slam_count")


# --------------------------------------------------------------------------- pure helpers
def default_sensor(cfg) -> RangeBearingSensor:
    """The sensor sized to a ``NavConfig``: the laser's range and 360 deg FoV; noise, clutter and
    buffer ours (module docstring)."""
    return RangeBearingSensor(max_range=cfg.laser_range, fov=2.0 * math.pi, sigma_r=0.05,
                              sigma_b=math.radians(1.0), p_d=0.95, clutter_rate=1.0,
                              range_buffer=0.1 * cfg.laser_range)


def visible_poles(poses, poles, pole_radius: float, discs, segments, max_range: float, fov: float,
                  backend: str = "numpy") -> np.ndarray:
    """Which poles (B, P) each robot sees: centre range <= ``max_range``, ``|bearing| <= fov / 2``
    and the ray from the robot to the pole centre reaching the pole's surface (distance minus
    ``pole_radius``) before any occluder: the discs (B, D, 3) = (x, y, r) and segments
    (B, S, 4) of the env's laser model. The discs may include the poles themselves (a pole
    never occludes itself). ``poses`` (B, 3), ``poles`` (B, P, 2)."""
    poses = np.asarray(poses, dtype=np.float64)
    poles = np.asarray(poles, dtype=np.float64)
    discs = np.asarray(discs, dtype=np.float64)
    segments = np.asarray(segments, dtype=np.float64)
    b, p = poles.shape[:2]
    if p == 0:
        return np.zeros((b, 0), dtype=bool)
    rb = range_bearing(poses[:, None, :], poles)  # (B, P, 2)
    dist = rb[..., 0]
    seen = (dist <= max_range) & (np.abs(rb[..., 1]) <= 0.5 * fov)
    if not seen.any():
        return seen
    # one single-beam ray per (world, pole), cast against that world's occluders
    delta = poles - poses[:, None, :2]
    angle = np.arctan2(delta[..., 1], delta[..., 0]).reshape(-1)
    origins = np.repeat(poses[:, :2], p, axis=0)
    hits = cast_rays(origins, angle, np.zeros(1), np.repeat(discs, p, axis=0), np.repeat(segments, p, axis=0),
                     float(max_range) + pole_radius + 1.0, backend)[:, 0].reshape(b, p)
    return seen & (hits >= dist - pole_radius - _OCCLUSION_TOL)


def oracle_scan(pose, poles, visible, sensor: RangeBearingSensor, rng: np.random.Generator):
    """A scan (M, 2) from ``pose`` (3,) of the ``visible`` (P,) poles (P, 2), and the mask (P,) of
    the poles detected: each visible pole with probability ``p_d``, Gaussian range / bearing
    noise (a negative range reflected, the bearing wrapped), then Poisson clutter uniform in
    ``[0, max_range] x [-fov/2, fov/2]``; rows shuffled (``RangeBearingSensor.measure``'s model)."""
    return sensor.measure_visible(pose, poles, visible, rng)


def laser_blobs(ranges, offsets, laser_range: float, pole_radius: float, jump: float = BLOB_JUMP,
                slack: float = BLOB_SLACK) -> np.ndarray:
    """Round blobs of one 360 deg laser scan as (range, bearing) rows (K, 2) (module docstring).

    ``ranges`` (n,) with ``laser_range`` meaning no return; ``offsets`` (n,) the beam angles in
    the robot frame, in cyclic order. A cluster is a run of returning beams whose neighbours
    differ by at most ``jump``; it is a blob when its points span at most
    ``2 pole_radius + slack`` and both beams beside it read farther or nothing, reported at
    its circular mean bearing and nearest range + ``pole_radius``.
    """
    r = np.asarray(ranges, dtype=np.float64)
    offsets = np.asarray(offsets, dtype=np.float64)
    n = len(r)
    valid = r < laser_range
    link = valid & np.roll(valid, -1) & (np.abs(np.roll(r, -1) - r) <= jump)  # beam k joins beam k + 1
    if not valid.any() or link.all():
        return np.zeros((0, 2))
    start = (int(np.flatnonzero(~link)[0]) + 1) % n  # a cluster starts here
    order = np.roll(np.arange(n), -start)
    new = np.ones(n, dtype=bool)
    new[1:] = ~link[order[:-1]]
    ids = np.cumsum(new) - 1
    keep = valid[order]
    beams, ids = order[keep], ids[keep]
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    rr, bb = r[beams], offsets[beams]
    x, y = rr * np.cos(bb), rr * np.sin(bb)
    span = np.hypot(np.maximum.reduceat(x, starts) - np.minimum.reduceat(x, starts),
                    np.maximum.reduceat(y, starts) - np.minimum.reduceat(y, starts))
    bearing = np.arctan2(np.add.reduceat(np.sin(bb), starts), np.add.reduceat(np.cos(bb), starts))
    rng_c = np.minimum.reduceat(rr, starts) + pole_radius
    # in front of both neighbours (no return, or farther): not a slice of a grazing wall or
    # of something partly hidden behind a nearer object
    ends = np.r_[starts[1:], len(beams)] - 1
    before, after = (beams[starts] - 1) % n, (beams[ends] + 1) % n
    front = (~valid[before] | (r[before] > r[beams[starts]])) & (~valid[after] | (r[after] > r[beams[ends]]))
    blob = (span <= 2.0 * pole_radius + slack) & front
    return np.column_stack([rng_c[blob], bearing[blob]])


def goal_slots(poses, goals, arena_size: float) -> np.ndarray:
    """The observation's goal slots (B, 3) float32 = (distance / (sqrt 2 arena), sin, cos of the
    heading error) for poses (B, 3) and goals (B, 2): the engine's formula, so the true pose
    gives the env's own values bit for bit."""
    poses = np.asarray(poses, dtype=np.float64)
    delta = np.asarray(goals, dtype=np.float64) - poses[:, :2]
    dtg = np.sqrt((delta * delta).sum(-1))
    err = wrap_angle(np.arctan2(delta[:, 1], delta[:, 0]) - poses[:, 2])
    out = np.empty((len(poses), 3), dtype=np.float32)
    out[:, 0] = np.minimum(dtg / (np.sqrt(2.0) * arena_size), 1.0)
    out[:, 1] = np.sin(err)
    out[:, 2] = np.cos(err)
    return out


def _check_seed(seed, name="seed"):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"{name}={seed!r} must be a non-negative integer or None")
    return int(seed)


def _check_sigma(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name}={value!r} must be a finite number >= 0")
    return float(value)


# --------------------------------------------------------------------------- shared core
class _SlamWorlds:
    """Per-world filters and state of B worlds of one engine (both wrappers use it)."""

    def _configure(self, engine, observation_space, pose_source, detections, num_particles, transform,
                   pose_spread, sigma_v, sigma_w, sensor, seed, num_worlds, weighting="scan"):
        if pose_source not in POSE_SOURCES:
            raise ValueError(f"pose_source={pose_source!r} is not one of {list(POSE_SOURCES)}")
        if detections not in DETECTIONS:
            raise ValueError(f"detections={detections!r} is not one of {list(DETECTIONS)}")
        if isinstance(num_particles, bool) or not isinstance(num_particles, (int, np.integer)) or num_particles < 1:
            raise ValueError(f"num_particles={num_particles!r} must be an integer >= 1")
        if sensor is not None and not isinstance(sensor, RangeBearingSensor):
            raise ValueError(f"sensor={sensor!r} must be a navzoo.estimators.slam.RangeBearingSensor or None")
        cfg = engine.cfg
        self.engine, self.cfg = engine, cfg
        self.pose_source, self.detections = pose_source, detections
        self.num_particles, self.transform, self.pose_spread = int(num_particles), transform, pose_spread
        self.weighting = weighting
        self.sigma_v, self.sigma_w = _check_sigma(sigma_v, "sigma_v"), _check_sigma(sigma_w, "sigma_w")
        self.sensor = sensor if sensor is not None else default_sensor(cfg)
        self.odometry = OdometryModel(self.sigma_v, self.sigma_w)
        self.seed = _check_seed(seed)
        # build one filter now so bad transform / pose_spread values raise at construction
        PHDSLAM(self.num_particles, self.sensor, self.odometry, transform, pose_spread, seed=0, weighting=weighting)
        self._check_space(observation_space, cfg)
        layout = observation_layout(cfg)
        self._goal_slice = slice(layout["goal_distance"].start, layout["heading"].stop)
        b, p = num_worlds, cfg.num_poles
        self.num_worlds = b
        base = [None if self.seed is None else self.seed + i for i in range(b)]
        self._base_seeds = base
        self._rngs = [np.random.default_rng(s) for s in base]
        self.filters: list[PHDSLAM | None] = [None] * b
        self.odom_pose = np.zeros((b, 3))
        self.slam_pose = np.zeros((b, 3))
        self.pose = np.zeros((b, 3))  # the pose used
        self.seen = np.zeros((b, p), dtype=bool)
        self.ospa = np.zeros(b)
        self.count = np.zeros(b)
        self.maps = [np.zeros((0, 2)) for _ in range(b)]
        self.last_scans = [np.zeros((0, 2)) for _ in range(b)]

    @staticmethod
    def _check_space(space, cfg):
        if cfg.observation_type == "dict":
            if not isinstance(space, spaces.Dict) or "goal" not in space.spaces:
                raise ValueError(f"SlamPose needs the env's Dict observation with a 'goal' entry; got {space}")
            return
        if not isinstance(space, spaces.Box) or len(space.shape) != 1 or space.shape[0] < cfg.num_sectors + 5:
            raise ValueError(f"SlamPose needs the env's flat Box observation (>= {cfg.num_sectors + 5} values); "
                             f"got {space}")

    # -- state ------------------------------------------------------------------------
    def _true_poses(self) -> np.ndarray:
        e = self.engine
        return np.concatenate([e.robot_pos, e.robot_theta[:, None]], -1)

    def _reset_worlds(self, worlds, seeds=None) -> None:
        true = self._true_poses()
        for j, i in enumerate(worlds):
            i = int(i)
            s = None if seeds is None else seeds[j]
            if s is not None:
                base = self._base_seeds[i]
                self._rngs[i] = np.random.default_rng(s if base is None else [base, s])
            rng = self._rngs[i]
            f = PHDSLAM(self.num_particles, self.sensor, self.odometry, self.transform, self.pose_spread,
                        weighting=self.weighting,
                        seed=int(rng.integers(2**63)))
            f.reset(true[i])
            self.filters[i] = f
            self.odom_pose[i] = self.slam_pose[i] = self.pose[i] = true[i]
            self.seen[i] = False
            self.ospa[i] = 0.0
            self.count[i] = 0.0
            self.maps[i] = np.zeros((0, 2))
            self.last_scans[i] = np.zeros((0, 2))

    def _step_worlds(self, worlds) -> None:
        worlds = np.asarray(worlds, dtype=np.int64)
        if not len(worlds):
            return
        e, cfg, sensor = self.engine, self.cfg, self.sensor
        true = self._true_poses()
        if cfg.num_poles:
            visible = visible_poles(true[worlds], e.poles[worlds], cfg.pole_radius, e.discs[worlds],
                                    e.segments[worlds], sensor.max_range, sensor.fov, cfg.backend)
        else:
            visible = np.zeros((len(worlds), 0), dtype=bool)
        sigma = np.array([self.sigma_v, self.sigma_w])
        for j, i in enumerate(worlds):
            rng = self._rngs[i]
            u = np.array([e.v[i], e.w[i]]) + sigma * rng.standard_normal(2)
            if self.detections == "oracle":
                scan, detected = oracle_scan(true[i], e.poles[i], visible[j], sensor, rng)
                self.seen[i] |= detected
            else:
                scan = laser_blobs(e.ranges[i], e.offsets, cfg.laser_range, cfg.pole_radius)
                scan = scan[(scan[:, 0] <= sensor.max_range) & (np.abs(scan[:, 1]) <= 0.5 * sensor.fov)]
                self.seen[i] |= visible[j]
            est = self.filters[i].step(u, cfg.dt, scan)
            self.slam_pose[i] = est.pose
            self.count[i] = est.count
            self.maps[i] = est.map
            self.last_scans[i] = scan
            self.odom_pose[i] = integrate_pose(self.odom_pose[i], u[0], u[1], cfg.dt)
            self.ospa[i] = ospa(est.map.reshape(-1, 2), e.poles[i][self.seen[i]], OSPA_C, OSPA_P).total
        if self.pose_source == "slam":
            self.pose[worlds] = self.slam_pose[worlds]
        elif self.pose_source == "odometry":
            self.pose[worlds] = self.odom_pose[worlds]
        else:
            self.pose[worlds] = true[worlds]

    # -- outputs ----------------------------------------------------------------------
    def _observation(self, obs):
        """``obs`` (batched over worlds) with the goal slots recomputed from ``self.pose``."""
        if self.pose_source == "true":
            return obs
        slots = goal_slots(self.pose, self.engine.goal, self.cfg.arena_size)
        if isinstance(obs, dict):
            return {**obs, "goal": slots.reshape(np.shape(obs["goal"]))}
        out = np.array(obs, dtype=np.float32, copy=True)
        out[..., self._goal_slice] = slots.reshape(out[..., self._goal_slice].shape)
        return out

    def _infos(self) -> dict:
        true = self._true_poses()
        return {
            "slam_pose": self.pose.copy(),
            "slam_position_error": np.sqrt(((self.pose[:, :2] - true[:, :2]) ** 2).sum(-1)),
            "slam_heading_error": np.abs(wrap_angle(self.pose[:, 2] - true[:, 2])),
            "slam_ospa": self.ospa.copy(),
            "slam_count": self.count.copy(),
        }


class SlamPose(_SlamWorlds, gym.Wrapper, gym.utils.RecordConstructorArgs):
    """The goal slots of a DynamicObstacleNav env from a PHD-SLAM pose (module docstring).

    Args: ``pose_source``: ``"slam"``, ``"odometry"`` or ``"true"``; ``detections``: ``"oracle"``
    or ``"laser"``; ``num_particles``, ``transform`` (``"srckf"`` / ``"ekf"``) and ``pose_spread``
    (``"predictive"`` / ``"none"``) go to ``PHDSLAM`` (SRCKF-PHD-SLAM = srckf + predictive,
    RB-PHD-SLAM = ekf + none), and ``weighting`` (default ``"scan"``, the whole scan's PHD
    likelihood; ``"single_feature"`` is Mullane's, which carries one landmark's information
    per scan: see the weighting block of ``navzoo slam-benchmark``); ``sigma_v`` (m/s),
    ``sigma_w`` (rad/s): odometry noise, also the filter's odometry model (0 allowed; defaults
    ours); ``sensor``: a ``RangeBearingSensor``
    (default ``default_sensor(env.unwrapped.config)``); ``seed``: the wrapper's generator. Bad
    values raise ``ValueError`` naming them. ``filter`` is the episode's ``PHDSLAM``;
    ``last_scans[0]`` the scan it was given last.
    """

    def __init__(self, env, *, pose_source: str = "slam", detections: str = "oracle", num_particles: int = 20,
                 transform: str = "srckf", pose_spread: str = "predictive", sigma_v: float = 0.05,
                 sigma_w: float = 0.1, sensor: RangeBearingSensor | None = None, seed: int | None = None,
                 weighting: str = "scan"):
        gym.utils.RecordConstructorArgs.__init__(self, pose_source=pose_source, detections=detections,
                                                 num_particles=num_particles, transform=transform,
                                                 pose_spread=pose_spread, sigma_v=sigma_v, sigma_w=sigma_w,
                                                 sensor=sensor, seed=seed, weighting=weighting)
        gym.Wrapper.__init__(self, env)
        engine = engine_of(env)
        if engine.num_worlds != 1:
            raise ValueError(f"SlamPose wraps a single env; use SlamPoseVector for {env}")
        self._configure(engine, env.observation_space, pose_source, detections, num_particles, transform,
                        pose_spread, sigma_v, sigma_w, sensor, seed, 1, weighting)

    @property
    def filter(self) -> PHDSLAM | None:
        """This episode's ``PHDSLAM``."""
        return self.filters[0]

    def _single(self, obs, info):
        if isinstance(obs, dict):
            obs = self._observation({k: np.asarray(v)[None] for k, v in obs.items()})
            obs = {k: v[0] for k, v in obs.items()}
        else:
            obs = self._observation(np.asarray(obs)[None])[0]
        extra = self._infos()
        info = {**info, **{k: (v[0].copy() if k == "slam_pose" else float(v[0])) for k, v in extra.items()}}
        return obs, info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._reset_worlds([0], [_check_seed(seed)])
        return self._single(obs, info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._step_worlds([0])
        obs, info = self._single(obs, info)
        return obs, reward, terminated, truncated, info


class SlamPoseVector(_SlamWorlds, VectorWrapper):
    """Batched ``SlamPose`` for the native DynamicObstacleNav vector env (NextStep autoreset).

    The arguments of ``SlamPose``. One ``PHDSLAM`` per world (``filters[i]``), world i seeded
    with ``seed + i``; ``reset(options={"reset_mask": m})`` restarts only the masked worlds'
    filters, and a world the env resets within a step (NextStep's reset step, its action
    ignored) restarts its filter from its new start pose. ``SameStepAutoreset`` on top gives
    same-step semantics. Info values are (num_envs, ...) arrays with their ``_key`` masks.
    """

    def __init__(self, env, *, pose_source: str = "slam", detections: str = "oracle", num_particles: int = 20,
                 transform: str = "srckf", pose_spread: str = "predictive", sigma_v: float = 0.05,
                 sigma_w: float = 0.1, sensor: RangeBearingSensor | None = None, seed: int | None = None,
                 weighting: str = "scan"):
        VectorWrapper.__init__(self, env)
        if env.metadata.get("autoreset_mode") != AutoresetMode.NEXT_STEP:
            raise ValueError(f"SlamPoseVector needs the env's NextStep autoreset mode, got "
                             f"{env.metadata.get('autoreset_mode')!r}")
        engine = engine_of(env)
        self._configure(engine, env.single_observation_space, pose_source, detections, num_particles, transform,
                        pose_spread, sigma_v, sigma_w, sensor, seed, engine.num_worlds, weighting)

    def _with_infos(self, infos):
        out = dict(infos)
        for k, v in self._infos().items():
            out[k], out[f"_{k}"] = v, np.ones(self.num_envs, dtype=bool)
        return out

    def reset(self, *, seed=None, options=None):
        obs, infos = self.env.reset(seed=seed, options=options)
        mask = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"], dtype=bool)
        worlds = np.flatnonzero(mask)
        if seed is None:
            seeds = None
        elif isinstance(seed, (int, np.integer)):
            seeds = [_check_seed(seed + int(i)) for i in worlds]
        else:
            seeds = [_check_seed(seed[int(i)]) for i in worlds]
        self._reset_worlds(worlds, seeds)
        return self._observation(obs), self._with_infos(infos)

    def step(self, actions):
        obs, reward, terminated, truncated, infos = self.env.step(actions)
        restarted = self.engine.steps == 0
        self._reset_worlds(np.flatnonzero(restarted))
        self._step_worlds(np.flatnonzero(~restarted))
        return self._observation(obs), reward, terminated, truncated, self._with_infos(infos)


SlamPose.vector_class = SlamPoseVector
