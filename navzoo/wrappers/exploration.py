"""``ExplorationMap``: an occupancy grid built from ExploreRooms' depth wedges and odometry (issue 57).

Each step the wrapper integrates the observation's depth beams into a log-odds
``navzoo.estimators.mapping.OccupancyGrid`` (OctoMap / RTAB-Map update: hit 0.7, miss 0.4,
clamp [0.12, 0.97]) from the odometry pose in the observation, and adds the grid to the
observation as ``map``: its log-odds as ``float32`` (rows, cols), 0 where unobserved (the
explorers read the tri-state view and the entropy from it; ``L > 0`` occupied, ``L < 0`` free).

Depth rows. A depth camera gives a dense row of pixels where the env casts ``n_beams`` (64)
beams per wedge; ``beams_per_sensor`` (640, the Kinect's row) beams are integrated, each
interpolated in angle between the two env beams beside it when both returned a depth and
the two depths differ by at most ``max(0.1 m, 10 %)`` (the same surface), and otherwise
given the nearer (in angle) env beam's reading. A beam without a return is cleared up to
``max_range`` (``clear_no_return``; RTAB-Map's ray tracing does the same), a blind beam
(nearer than ``min_range``) is skipped. A return's endpoint is moved ``resolution / 2`` beyond
the measured depth along its beam (ours): a surface has no thickness, so the depth's own cell
is as often the free cell in front of the wall as the wall's, and misses of grazing beams
would then erase the wall; half a cell deeper, the hit lands in the cell the ground truth calls
wall (its walls are thickened by half a cell).

The grid is the layout box plus ``margin`` (1 m) on every side, at the env's resolution, in
the world frame (the odometry starts at the true start pose, so a noise-free map is aligned
with the ground truth). Cells a beam reaches off the grid are dropped (counted in
``info["map_beams_off_grid"]``).

With ``sensor="rgbd"`` the observation's ``depth`` images go through the point-cloud pipeline
instead (``estimators.mapping.depths_to_cells``: points through the mounts, 0.05 m voxels,
k = 20 normals, ground / obstacle by the 45 deg normal angle and the height band, obstacles
between the minimum obstacle height and the robot height; every ``decimation`` = 2nd pixel):
obstacle cells get a hit, ground cells are cleared along the ray from the robot.

Reward: ``reward="env"`` (the env's, default), ``"entropy"`` (the drop in the grid's total
entropy, nats, times ``entropy_weight``) or ``"sum"`` (both).

Info (metrics against the env's ground truth, never in the observation):
``map_coverage`` every step, the fraction of the explorable area whose cells the map knows
(free or occupied); on the last step (and every ``accuracy_every`` steps when > 0)
``map_accuracy``: over the known cells of the map inside the layout box, the fraction whose
state (free / occupied) matches the ground truth within one cell (a cell counts as right when
some cell of the ground-truth raster in its 3 x 3 neighbourhood has the same state; the walls
of the ground truth are thickened by half a cell, ``Layout.raster``); the margin outside the box
counts as wall in the ground truth, so a known free cell there is wrong.

Bad input: a NaN / inf odometry pose raises ``ValueError``; NaN / inf ranges count as blind; a
scan with no usable beam (all blind, or all without a return and ``clear_no_return`` off) changes
nothing and is counted in ``info["map_scans_skipped"]``.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from scipy import ndimage

from navzoo.estimators.mapping import OccupancyGrid

__all__ = ["ExplorationMap", "interpolate_beams", "map_accuracy"]

_REWARDS = ("env", "entropy", "sum")


def interpolate_beams(ranges, valid, n_out: int, max_range: float):
    """Dense beams (S, n_out) from env beams (S, n): (ranges, valid) by the module docstring's rule.

    Beam k of n_out sits at the same relative angle ``(k + 0.5) / n_out`` of the wedge as env
    beam j at ``(j + 0.5) / n``.
    """
    r = np.asarray(ranges, dtype=np.float64)
    ok = np.asarray(valid, dtype=bool)
    S, n = r.shape
    pos = (np.arange(n_out) + 0.5) * n / n_out - 0.5  # fractional env-beam index
    lo = np.clip(np.floor(pos).astype(np.int64), 0, n - 1)
    hi = np.minimum(lo + 1, n - 1)
    frac = np.clip(pos - lo, 0.0, 1.0)
    nearest = np.where(frac < 0.5, lo, hi)
    r_lo, r_hi = r[:, lo], r[:, hi]
    same = ok[:, lo] & ok[:, hi] & (np.abs(r_lo - r_hi) <= np.maximum(0.1, 0.1 * np.minimum(r_lo, r_hi)))
    out = np.where(same, r_lo + frac * (r_hi - r_lo), r[:, nearest])
    out_ok = np.where(same, True, ok[:, nearest])
    return np.minimum(out, max_range), out_ok


def map_accuracy(tri_state, truth_free) -> float | None:
    """Fraction of known cells (tri-state 0 free / 1 occupied) matching ``truth_free`` within one cell.

    ``tri_state`` and ``truth_free`` have the same shape; cells outside the ground truth must be
    passed as not free. None when no cell is known.
    """
    t = np.asarray(tri_state)
    free = np.asarray(truth_free, dtype=bool)
    known = t >= 0
    n = int(np.count_nonzero(known))
    if n == 0:
        return None
    near_free = ndimage.binary_dilation(free, structure=np.ones((3, 3), bool))
    near_wall = ndimage.binary_dilation(~free, structure=np.ones((3, 3), bool))
    right = ((t == 0) & near_free) | ((t == 1) & near_wall)
    return float(np.count_nonzero(right)) / n


class ExplorationMap(gym.Wrapper):
    """Adds a log-odds occupancy grid (``map``) built from ExploreRooms' observation (module docstring)."""

    def __init__(self, env: gym.Env, beams_per_sensor: int = 640, margin: float = 1.0, clear_no_return: bool = True,
                 reward: str = "env", entropy_weight: float = 1.0, accuracy_every: int = 0, decimation: int = 2,
                 p_hit: float = 0.7, p_miss: float = 0.4, p_min: float = 0.12, p_max: float = 0.97):
        super().__init__(env)
        cfg = getattr(env.unwrapped, "config", None)
        if cfg is None or not hasattr(cfg, "mount_yaws"):
            raise ValueError(f"ExplorationMap needs an ExploreRooms env; got {env.unwrapped!r}")
        if isinstance(beams_per_sensor, bool) or not isinstance(beams_per_sensor, int) or beams_per_sensor < 2:
            raise ValueError(f"beams_per_sensor={beams_per_sensor!r} must be an integer >= 2")
        if not (isinstance(margin, (int, float)) and 0.0 <= margin <= 50.0):
            raise ValueError(f"margin={margin!r} must be a number in [0, 50] m")
        if reward not in _REWARDS:
            raise ValueError(f"reward={reward!r} is not one of {list(_REWARDS)}")
        if not (isinstance(entropy_weight, (int, float)) and math.isfinite(entropy_weight)):
            raise ValueError(f"entropy_weight={entropy_weight!r} must be a finite number")
        if isinstance(accuracy_every, bool) or not isinstance(accuracy_every, int) or accuracy_every < 0:
            raise ValueError(f"accuracy_every={accuracy_every!r} must be an integer >= 0")
        self.cfg = cfg
        res = cfg.resolution
        self.margin_cells = int(math.ceil(margin / res - 1e-9))
        nx = math.ceil(cfg.size[0] / res - 1e-9) + 2 * self.margin_cells
        ny = math.ceil(cfg.size[1] / res - 1e-9) + 2 * self.margin_cells
        self.map_origin = (-self.margin_cells * res, -self.margin_cells * res)
        self.grid = OccupancyGrid(res, self.map_origin, (ny, nx), p_hit=p_hit, p_miss=p_miss, p_min=p_min,
                                  p_max=p_max)
        self.beams_per_sensor = beams_per_sensor
        if isinstance(decimation, bool) or not isinstance(decimation, int) or not 1 <= decimation <= 16:
            raise ValueError(f"decimation={decimation!r} must be an integer in [1, 16]")
        self.decimation = decimation
        self.hit_depth = 0.5 * res
        self.clear_no_return, self.reward_mode = bool(clear_no_return), reward
        self.entropy_weight, self.accuracy_every = float(entropy_weight), accuracy_every
        yaws = np.radians(np.asarray(cfg.mount_yaws, dtype=np.float64))[:, None]
        fov = math.radians(cfg.fov)
        self.beam_angles = yaws + fov * ((np.arange(beams_per_sensor) + 0.5) / beams_per_sensor - 0.5)[None, :]
        lo, hi = self.grid.l_min, self.grid.l_max
        self.observation_space = spaces.Dict({**env.observation_space.spaces,
                                              "map": spaces.Box(np.float32(lo), np.float32(hi), (ny, nx), np.float32)})
        self._truth_free = self._explorable = None
        self._steps = 0

    @property
    def map_spec(self) -> dict:
        """What an explorer needs to read ``map`` and plan: frame, sensor and robot limits."""
        c = self.cfg
        return {"origin": self.map_origin, "resolution": c.resolution, "shape": self.grid.shape,
                "mount_yaws": tuple(math.radians(y) for y in c.mount_yaws), "fov": math.radians(c.fov),
                "n_beams": c.n_beams, "min_range": c.min_range, "max_range": c.max_range,
                "robot_radius": c.robot_radius, "v_max": c.v_max, "w_max": c.w_max, "a_max": c.a_max, "dt": c.dt}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.grid.log_odds = np.zeros(self.grid.shape)
        truth = self.env.unwrapped.ground_truth()
        size, box = truth["layout"].size, self.cfg.size
        if size[0] > box[0] + 1e-9 or size[1] > box[1] + 1e-9:
            raise ValueError(f"ExplorationMap: the layout's size {size} exceeds the env's size={box}, which fixes "
                             "the map; make the env with size= at least the layout's")
        m = self.margin_cells
        free = np.zeros(self.grid.shape, dtype=bool)
        expl = np.zeros(self.grid.shape, dtype=bool)
        h, w = truth["free"].shape
        h, w = min(h, free.shape[0] - m), min(w, free.shape[1] - m)
        free[m:m + h, m:m + w] = truth["free"][:h, :w]
        expl[m:m + h, m:m + w] = truth["explorable"][:h, :w]
        self._truth_free, self._explorable = free, expl
        self._n_explorable = max(1, int(np.count_nonzero(expl)))
        self._steps = 0
        self._off_grid = 0
        self._skipped = 0
        self._integrate(obs)
        return self._observation(obs), self._info(info, last=False)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        before = self._window_entropy(obs) if self.reward_mode != "env" else 0.0
        self._integrate(obs)
        if self.reward_mode != "env":
            drop = self.entropy_weight * (before - self._window_entropy(obs))
            reward = drop if self.reward_mode == "entropy" else reward + drop
        last = terminated or truncated
        return self._observation(obs), float(reward), terminated, truncated, self._info(info, last)

    def _pose(self, obs) -> np.ndarray:
        pose = np.asarray(obs["odometry"], dtype=np.float64)
        if not np.isfinite(pose).all():
            raise ValueError(f"ExplorationMap: odometry pose {pose.tolist()} holds NaN or inf")
        return pose

    def _integrate(self, obs) -> None:
        cfg = self.cfg
        pose = self._pose(obs)
        if "depth" in obs:
            self._integrate_depth(obs, pose)
            return
        S = cfg.n_sensors
        ranges = np.asarray(obs["ranges"], dtype=np.float64).reshape(S, cfg.n_beams)
        valid = np.asarray(obs["valid"]).reshape(S, cfg.n_beams).astype(bool)
        bad = ~np.isfinite(ranges)
        if bad.any():
            ranges, valid = np.where(bad, 0.0, ranges), valid & ~bad
        r, ok = interpolate_beams(ranges, valid, self.beams_per_sensor, cfg.max_range)
        no_return = ~ok & (r >= cfg.max_range - 1e-9)
        use = ok | (no_return & self.clear_no_return)
        if not use.any():
            self._skipped += 1
            return
        world = self.beam_angles + pose[2]
        r = np.where(ok, r + self.hit_depth, r)
        ends = np.stack([pose[0] + r * np.cos(world), pose[1] + r * np.sin(world)], -1)[use]
        update = self.grid.integrate_scan(pose[:2], ends, ok[use])
        self._off_grid += update.off_grid + update.hits_off_grid

    def _integrate_depth(self, obs, pose) -> None:
        """rgbd: the point-cloud pipeline (``estimators.mapping.depths_to_cells``) on both depth images;
        obstacle cells (between the minimum obstacle height and the robot height) are hits, ground cells
        are freed along the ray from the robot (their own cell included: the ray ends half a cell beyond)."""
        from navzoo.estimators.mapping import depths_to_cells

        cfg = self.cfg
        depth = np.asarray(obs["depth"], dtype=np.float64)
        if not np.isfinite(depth).all():
            depth = np.where(np.isfinite(depth), depth, 0.0)
        if not (depth > 0.0).any():
            self._skipped += 1
            return
        cc = depths_to_cells(depth, cfg.fov, self.env.unwrapped.mounts, pose, origin=self.map_origin,
                             resolution=cfg.resolution, shape=self.grid.shape, decimation=self.decimation,
                             min_range=cfg.min_range, max_range=cfg.max_range, robot_height=cfg.robot_height)
        obstacle = self.grid.cell_to_world(cc.cells.obstacle)
        ground = self.grid.cell_to_world(cc.cells.ground)
        d = ground - pose[:2]
        ground = ground + d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9) * cfg.resolution
        ends = np.concatenate([obstacle, ground])
        if not len(ends):
            self._skipped += 1
            return
        hits = np.r_[np.ones(len(obstacle), bool), np.zeros(len(ground), bool)]
        update = self.grid.integrate_scan(pose[:2], ends, hits)
        self._off_grid += cc.cells.off_grid + update.off_grid + update.hits_off_grid

    def _window_entropy(self, obs) -> float:
        """Total entropy of the cells within ``max_range`` of the pose (the only ones a scan changes)."""
        pose = self._pose(obs)
        res, (x0, y0) = self.cfg.resolution, self.map_origin
        reach = self.cfg.max_range + 2 * res
        c0, c1 = int((pose[0] - reach - x0) / res), int((pose[0] + reach - x0) / res) + 1
        r0, r1 = int((pose[1] - reach - y0) / res), int((pose[1] + reach - y0) / res) + 1
        H, W = self.grid.shape
        L = self.grid.log_odds[max(r0, 0):min(r1, H), max(c0, 0):min(c1, W)]
        return float((np.logaddexp(0.0, L) - L / (1.0 + np.exp(-L))).sum())

    def _observation(self, obs) -> dict:
        return {**obs, "map": self.grid.log_odds.astype(np.float32)}

    def _info(self, info: dict, last: bool) -> dict:
        L = self.grid.log_odds
        info = dict(info)
        info["map_coverage"] = float(np.count_nonzero((L != 0.0) & self._explorable)) / self._n_explorable
        info["map_beams_off_grid"] = self._off_grid
        info["map_scans_skipped"] = self._skipped
        if last or (self.accuracy_every and self._steps % self.accuracy_every == 0):
            tri = np.where(L > 0.0, 1, np.where(L < 0.0, 0, -1))
            info["map_accuracy"] = map_accuracy(tri, self._truth_free)
        return info
