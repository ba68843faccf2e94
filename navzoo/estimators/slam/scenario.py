"""The landmark world of paper 002 (SRCKF-PHD-SLAM) as a stand-alone, seeded simulator.

This module is the ground-truth generator of the SLAM benchmark. It is independent of the
filter's models (``navzoo.estimators.slam.models``, ``navzoo.estimators.filters``) by
design: an oracle should not share code with what it tests, so it samples its own
range-bearing scans and odometry noise here. It shares only the motion model
(``navzoo.core.motion.integrate_pose``, exact arc integration) and ``wrap_angle``, which
define the robot rather than the estimator. No gymnasium and no ``navzoo.envs`` (nav2d's
arena tops out at 100 m).

World (the seed's: 120 m x 120 m of point landmarks, P_D 0.95; every other default is ours)
    ``num_landmarks`` landmarks uniform in the square [-W/2, W/2]^2, W = ``world_size``.

Trajectory (ours)
    A rounded-square closed loop centred on the origin, driven counter-clockwise at
    ``speed`` v for ``laps`` laps, one step every ``dt``. The true twist is piecewise
    constant: (v, 0) on the straights and (v, v / r) on the corners, and whole steps make
    up every segment, so ``integrate_pose`` follows the loop exactly and the pose after a
    lap equals the start. With the step length s = v dt, a corner is
    n_c = round(pi r0 / (2 s)) steps (r0 = ``corner_radius``), each turning by
    (pi / 2) / n_c, so its radius is r = 2 n_c s / pi; a straight is
    n_s = round((L0 - 2 r) / s) steps (L0 = ``loop_side``), so the loop's outer side
    n_s s + 2 r lies within one step of L0. The defaults (L0 = 80 m, r0 = 10.5 m, s = 0.5 m)
    give n_c = 33, r = 10.504 m, n_s = 118 and an outer side of 80.008 m: 604 steps
    (302 s) per lap. The run starts at the beginning of the bottom straight heading +x.

Odometry (ours: sigma_v 0.1 m/s, sigma_w 2 deg/s)
    u_k = (v_k + e_v, w_k + e_w), e_v ~ N(0, sigma_v^2), e_w ~ N(0, sigma_w^2), i.i.d.

Scans (ours: 30 m, 180 deg, sigma 0.3 m / 1 deg; the seed's P_D 0.95; clutter rate ours)
    ``scans[k]`` is taken at ``poses[k + 1]``, after the move by ``twists[k]``. A landmark
    at range r <= ``max_range`` and bearing |b| <= fov / 2 is detected with probability
    ``p_d`` as z = (r + e_r, wrap(b + e_b)), e_r ~ N(0, sigma_r^2), e_b ~ N(0, sigma_b^2).
    The sensor reports only inside its window [0, max_range] x [-fov/2, fov/2]: a noisy
    detection that falls outside it is dropped (so P_D falls off within a few sigma of
    the window's edges, which the filter's range buffer allows for). Clutter: a
    Poisson(``clutter_rate``) number of returns per scan, uniform in (range, bearing) over
    the window. Each scan's rows are shuffled; ``sources[k]`` gives each row's landmark
    index, -1 for clutter.

Randomness: one seed, one ``np.random.SeedSequence``, and from it four independent streams
(landmarks, odometry noise, detections, clutter). ``Scenario(config, seed).run()`` returns
the same ``ScenarioRun`` every time, so two filters are fed the identical run; and
because the streams are separate, changing ``clutter_rate`` or ``p_d`` leaves the world,
the odometry and the measurement noise of a seed unchanged (common random numbers across
the benchmark's cells; a landmark detected at a lower P_D is also detected at a higher
one). The arrays of a run are read-only, so one filter cannot alter what the other sees.

Example::

    run = Scenario(ScenarioConfig(clutter_rate=10.0), seed=0).run()
    for k in range(run.num_steps):
        estimate = slam.step(run.odometry[k], run.dt, run.scans[k])
        truth = run.landmarks[run.seen[k]]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.config import bounded, validate_fields
from navzoo.core.motion import integrate_pose

__all__ = ["Scenario", "ScenarioConfig", "ScenarioRun"]


@dataclass(frozen=True)
class ScenarioConfig:
    """World, trajectory, odometry and sensor of one scenario (validated; ``ValueError`` names a bad key).

    Every default is ours except ``world_size`` (120 m) and ``p_d`` (0.95), the seed's.
    """

    num_landmarks: int = bounded(60, 0, 100_000, "point landmarks, uniform in the world square")
    world_size: float = bounded(120.0, 1.0, 100_000.0, "side of the square world centred on the origin (m)")
    loop_side: float = bounded(80.0, 1.0, 100_000.0, "outer side of the rounded-square loop (m)")
    corner_radius: float = bounded(10.5, 0.01, 50_000.0, "requested corner radius (m); whole steps round it")
    laps: int = bounded(1, 1, 1000, "laps of the loop driven in one run")
    speed: float = bounded(1.0, 0.01, 100.0, "forward speed along the loop (m/s)")
    dt: float = bounded(0.5, 0.001, 100.0, "time between odometry readings and scans (s)")
    sigma_v: float = bounded(0.1, 0.0, 100.0, "odometry speed noise sigma (m/s)")
    sigma_w_deg: float = bounded(2.0, 0.0, 360.0, "odometry turn-rate noise sigma (deg/s)")
    max_range: float = bounded(30.0, 0.01, 100_000.0, "sensor range limit (m)")
    fov_deg: float = bounded(180.0, 0.01, 360.0, "sensor field of view, centred on the heading (deg)")
    p_d: float = bounded(0.95, 0.0, 1.0, "detection probability of a landmark inside the field of view")
    sigma_range: float = bounded(0.3, 0.0, 1000.0, "range noise sigma (m)")
    sigma_bearing_deg: float = bounded(1.0, 0.0, 180.0, "bearing noise sigma (deg)")
    clutter_rate: float = bounded(5.0, 0.0, 10_000.0, "mean clutter returns per scan (Poisson)")

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.loop_side > self.world_size:
            raise ValueError(f"loop_side={self.loop_side!r} must not exceed world_size={self.world_size!r}")
        if 2.0 * self.corner_radius > self.loop_side:
            raise ValueError(f"corner_radius={self.corner_radius!r} must be at most loop_side / 2 "
                             f"= {self.loop_side / 2!r}")

    @property
    def sigma_w(self) -> float:
        """Odometry turn-rate noise sigma in rad/s."""
        return math.radians(self.sigma_w_deg)

    @property
    def fov(self) -> float:
        """Field of view in radians."""
        return math.radians(self.fov_deg)

    @property
    def sigma_bearing(self) -> float:
        """Bearing noise sigma in radians."""
        return math.radians(self.sigma_bearing_deg)


@dataclass(frozen=True, eq=False)
class ScenarioRun:
    """One simulated run (all arrays read-only); ``T = num_steps``, ``N`` landmarks.

    - ``poses`` (T + 1, 3): true (x, y, theta), ``poses[0]`` the start;
    - ``twists`` (T, 2): the true (v, w) of each step; ``odometry`` (T, 2): its noisy reading;
    - ``scans``: T arrays (M_k, 2) of (range, bearing), ``scans[k]`` taken at ``poses[k + 1]``;
    - ``sources``: T arrays (M_k,) of the landmark index of each scan row, -1 for clutter;
    - ``landmarks`` (N, 2); ``in_view`` (T, N): inside range and field of view at scan k;
      ``seen`` (T, N): detected in at least one of ``scans[:k + 1]`` (the map to score
      against after step k);
    - ``dt`` (s), the ``config`` and ``seed`` that made it.
    """

    poses: np.ndarray
    twists: np.ndarray
    odometry: np.ndarray
    scans: tuple[np.ndarray, ...]
    sources: tuple[np.ndarray, ...]
    landmarks: np.ndarray
    in_view: np.ndarray
    seen: np.ndarray
    dt: float
    config: ScenarioConfig
    seed: int

    @property
    def num_steps(self) -> int:
        return len(self.twists)

    def seen_landmarks(self, k: int) -> np.ndarray:
        """Positions (n, 2) of the landmarks detected up to and including scan ``k``."""
        return self.landmarks[self.seen[k]]


class Scenario:
    """The seeded simulator: ``Scenario(config, seed).run()`` -> ``ScenarioRun`` (see the module docstring).

    The loop's effective geometry, from whole steps: ``corner_steps`` and ``straight_steps``
    per corner and per straight, ``corner_radius`` and ``loop_side`` (m; within one step of
    the config's requested values), ``steps_per_lap``.
    """

    def __init__(self, config: ScenarioConfig | None = None, seed: int = 0) -> None:
        if config is None:
            config = ScenarioConfig()
        if not isinstance(config, ScenarioConfig):
            raise ValueError(f"config must be a ScenarioConfig, got {type(config).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed={seed!r} must be an integer >= 0")
        self.config = config
        self.seed = int(seed)
        step = config.speed * config.dt
        self.corner_steps = max(1, round(math.pi * config.corner_radius / (2.0 * step)))
        self.corner_radius = 2.0 * self.corner_steps * step / math.pi
        self.straight_steps = max(0, round((config.loop_side - 2.0 * self.corner_radius) / step))
        self.loop_side = self.straight_steps * step + 2.0 * self.corner_radius

    @property
    def steps_per_lap(self) -> int:
        return 4 * (self.straight_steps + self.corner_steps)

    def true_twists(self) -> np.ndarray:
        """The piecewise-constant true twist (v, w) of every step, (T, 2)."""
        cfg = self.config
        w_corner = (0.5 * math.pi) / (self.corner_steps * cfg.dt)
        edge = [(cfg.speed, 0.0)] * self.straight_steps + [(cfg.speed, w_corner)] * self.corner_steps
        return np.array(edge * (4 * cfg.laps), dtype=float).reshape(-1, 2)

    def start_pose(self) -> np.ndarray:
        """Beginning of the bottom straight, heading +x, the loop centred on the origin."""
        half_straight = 0.5 * self.straight_steps * self.config.speed * self.config.dt
        return np.array([-half_straight, -(half_straight + self.corner_radius), 0.0])

    def true_poses(self, twists: np.ndarray) -> np.ndarray:
        """Poses (T + 1, 3) from ``start_pose`` by ``integrate_pose`` of each twist in turn."""
        poses = np.empty((len(twists) + 1, 3))
        poses[0] = self.start_pose()
        for k, (v, w) in enumerate(twists):
            poses[k + 1] = integrate_pose(poses[k], v, w, self.config.dt)
        return poses

    def run(self) -> ScenarioRun:
        """Simulate the run of this seed; the same ``ScenarioRun`` on every call."""
        cfg = self.config
        world_rng, odo_rng, det_rng, clutter_rng = (
            np.random.default_rng(s) for s in np.random.SeedSequence(self.seed).spawn(4)
        )
        half = 0.5 * cfg.world_size
        landmarks = world_rng.uniform(-half, half, size=(cfg.num_landmarks, 2))
        twists = self.true_twists()
        poses = self.true_poses(twists)
        T, N = len(twists), cfg.num_landmarks
        odometry = twists + odo_rng.standard_normal((T, 2)) * np.array([cfg.sigma_v, cfg.sigma_w])

        # the true (range, bearing) of every landmark from every scan pose, (T, N)
        d = landmarks[None, :, :] - poses[1:, None, :2]
        rng_true = np.hypot(d[..., 0], d[..., 1])
        brg_true = wrap_angle(np.arctan2(d[..., 1], d[..., 0]) - poses[1:, None, 2])
        half_fov = 0.5 * cfg.fov
        in_view = (rng_true <= cfg.max_range) & (np.abs(brg_true) <= half_fov)
        # draws for every (scan, landmark) pair, in or out of view: P_D then changes which
        # detections survive, never the noise they carry (and clutter has its own stream)
        detected_u = det_rng.uniform(size=(T, N))
        noise = det_rng.standard_normal((T, N, 2)) * np.array([cfg.sigma_range, cfg.sigma_bearing])
        z_r = rng_true + noise[..., 0]
        z_b = wrap_angle(brg_true + noise[..., 1])
        in_window = (z_r >= 0.0) & (z_r <= cfg.max_range)
        if cfg.fov_deg < 360.0:
            in_window &= np.abs(z_b) <= half_fov
        reported = in_view & (detected_u < cfg.p_d) & in_window

        # clutter, then every scan's rows in a random order (one sort over all scans)
        n_clutter = clutter_rng.poisson(cfg.clutter_rate, size=T)
        low_b, high_b = (-half_fov, half_fov) if cfg.fov_deg < 360.0 else (-math.pi, math.pi)
        clutter = np.column_stack([clutter_rng.uniform(0.0, cfg.max_range, n_clutter.sum()),
                                   clutter_rng.uniform(low_b, high_b, n_clutter.sum())])
        step, landmark = np.nonzero(reported)  # row-major: grouped by scan
        rows = np.concatenate([np.column_stack([z_r[step, landmark], z_b[step, landmark]]), clutter])
        source = np.concatenate([landmark, np.full(len(clutter), -1, dtype=landmark.dtype)])
        scan_of_row = np.concatenate([step, np.repeat(np.arange(T), n_clutter)])
        order = np.lexsort((clutter_rng.random(len(rows)), scan_of_row))
        splits = np.cumsum(np.bincount(scan_of_row, minlength=T))[:-1]
        scans = tuple(_frozen(z) for z in np.split(rows[order], splits))
        sources = tuple(_frozen(i) for i in np.split(source[order], splits))
        return ScenarioRun(
            poses=_frozen(poses),
            twists=_frozen(twists),
            odometry=_frozen(odometry),
            scans=scans,
            sources=sources,
            landmarks=_frozen(landmarks),
            in_view=_frozen(in_view),
            seen=_frozen(np.logical_or.accumulate(reported, axis=0)),
            dt=float(cfg.dt),
            config=cfg,
            seed=self.seed,
        )


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr)
    arr.flags.writeable = False
    return arr
