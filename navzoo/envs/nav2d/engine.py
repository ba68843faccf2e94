"""The batched DynamicObstacleNav engine: B independent worlds stepped by array operations.

Both the single env (B = 1) and the native vector env (B = num_envs) drive this class, so
they share every line of physics; world i draws its randomness only from the generator
passed for it, which is why env i of a vector env seeded with s replays the single env
seeded with s + i exactly.

One control period (``step``):
1. clip/limit the commanded twist and integrate the robot's arc (``robot.py``);
2. move the obstacles (``obstacles.py``);
3. collisions: swept robot-obstacle contact over the period (closest approach of the
   relative motion), robot against walls, boxes and poles at the end of the period;
4. goal check, laser scan (``lidar.py``), reward (``reward.py``).
"""

from __future__ import annotations

import numpy as np

from navzoo.core.angles import wrap_angle
from navzoo.core.geometry import point_box_distance
from navzoo.core.raycast import box_segments
from navzoo.envs.nav2d.lidar import beam_offsets, noisy_scan, pool_sectors
from navzoo.envs.nav2d.obstacles import step_obstacles
from navzoo.envs.nav2d.relations import relations
from navzoo.envs.nav2d.reward import reward_terms
from navzoo.envs.nav2d.robot import action_to_twist, integrate_unicycle, limit_twist
from navzoo.envs.nav2d.spawn import spawn_world

__all__ = ["NavEngine"]

_BLOCK = 16  # steps of randomness drawn per generator call


class NavEngine:
    """State and dynamics of B worlds sharing one ``NavConfig``."""

    def __init__(self, cfg, num_worlds: int):
        self.cfg = cfg
        b, m, k, p, n = num_worlds, cfg.num_obstacles, cfg.num_static_boxes, cfg.num_poles, cfg.n_beams
        self.num_worlds = b
        self.offsets = beam_offsets(n)
        self.robot_pos = np.zeros((b, 2))
        self.robot_theta = np.zeros(b)
        self.v = np.zeros(b)
        self.w = np.zeros(b)
        self.cmd = np.zeros((b, 2))  # last commanded (v, w), physical units
        self.goal = np.zeros((b, 2))
        self.obstacle_pos = np.zeros((b, m, 2))
        self.obstacle_vel = np.zeros((b, m, 2))
        self.obstacle_speed = np.zeros((b, m))
        self.obstacle_radius = np.zeros((b, m))
        self.waypoint = np.zeros((b, m, 2))
        self.boxes = np.zeros((b, k, 4))
        self.poles = np.zeros((b, p, 2))
        size = cfg.arena_size
        walls = np.array([[0, 0, size, 0], [size, 0, size, size], [size, size, 0, size], [0, size, 0, 0]], float)
        self.segments = np.zeros((b, 4 + 4 * k, 4))
        self.segments[:, :4] = walls
        self.discs = np.zeros((b, m + p, 3))  # laser targets: obstacles then poles
        self.steps = np.zeros(b, dtype=np.int64)
        self.ranges = np.full((b, n), cfg.laser_range)
        self.dtg = np.zeros(b)
        self.heading_err = np.zeros(b)
        self.path_length = np.zeros(b)
        self.min_gap = np.full(b, np.inf)  # min_obstacle_dist, refreshed every step
        self.min_ttc = np.full(b, np.inf)
        self._world_idx = np.arange(b)
        self._noise_block = np.zeros((_BLOCK, b, n))  # time-major: one row per step
        self._uniform_block = np.zeros((_BLOCK, b, m, 3))
        self._cursor = np.full(b, _BLOCK, dtype=np.int64)

    # ------------------------------------------------------------------ reset
    def reset_world(self, i: int, rng: np.random.Generator) -> None:
        """Spawn world ``i`` afresh from ``rng`` and take its first scan."""
        w = spawn_world(rng, self.cfg)
        m = self.cfg.num_obstacles
        self.robot_pos[i] = w.robot_pos
        self.robot_theta[i] = w.robot_theta
        self.v[i] = self.w[i] = 0.0
        self.cmd[i] = 0.0
        self.goal[i] = w.goal
        self.obstacle_pos[i] = w.obstacle_pos
        self.obstacle_vel[i] = w.obstacle_vel
        self.obstacle_speed[i] = w.obstacle_speed
        self.obstacle_radius[i] = w.obstacle_radius
        self.waypoint[i] = w.waypoint
        self.boxes[i] = w.boxes
        self.segments[i, 4:] = box_segments(w.boxes[None])[0]
        self.poles[i] = w.poles
        self.discs[i, m:, :2] = w.poles
        self.discs[i, m:, 2] = self.cfg.pole_radius
        self.discs[i, :m, 2] = w.obstacle_radius
        self.steps[i] = 0
        self._cursor[i] = _BLOCK  # a fresh random block at the first step
        self.path_length[i] = 0.0
        sl = slice(i, i + 1)
        noise = rng.standard_normal((1, self.cfg.n_beams))
        self.ranges[sl] = self._scan(sl, noise)
        self.dtg[sl], self.heading_err[sl] = self._goal_geometry(sl)
        rel = self.obstacle_pos[sl] - self.robot_pos[sl, None]
        _, self.min_gap[sl], self.min_ttc[sl] = relations(
            rel, rel, self.obstacle_vel[sl], self.obstacle_radius[sl] + self.cfg.robot_radius, self.cfg.backend
        )

    # ------------------------------------------------------------------- step
    def step(self, actions: np.ndarray, rngs, active=None):
        """Advance every world one control period.

        ``actions`` (B, 2) must already lie in [-1, 1]. ``rngs[i]`` is world i's generator;
        worlds with ``active[i] == False`` draw nothing (their state is about to be reset).
        Returns ``(reward, success, collision, terms)`` arrays of shape (B,).
        """
        cfg = self.cfg
        b = self.num_worlds
        noise, u = self._draw(rngs, active)

        v_cmd, w_cmd = action_to_twist(actions, cfg.v_min, cfg.v_max, cfg.w_max)
        cmd = np.empty((b, 2))
        cmd[:, 0], cmd[:, 1] = v_cmd, w_cmd
        v, w = limit_twist(self.v, self.w, v_cmd, w_cmd, cfg.a_max, cfg.alpha_max, cfg.dt)
        old_pos = self.robot_pos
        new_pos, new_theta = integrate_unicycle(old_pos, self.robot_theta, v, w, cfg.dt)

        old_obs = self.obstacle_pos
        obs_pos, obs_vel, self.waypoint = step_obstacles(
            old_obs, self.obstacle_vel, self.obstacle_speed, self.obstacle_radius,
            self.waypoint, u, old_pos, self.boxes, self.poles, cfg,
        )
        speed_x, speed_y = v * np.cos(new_theta), v * np.sin(new_theta)
        rel_vel = obs_vel.copy()
        rel_vel[..., 0] -= speed_x[:, None]
        rel_vel[..., 1] -= speed_y[:, None]
        hit, self.min_gap, self.min_ttc = relations(
            old_obs - old_pos[:, None], obs_pos - new_pos[:, None], rel_vel,
            self.obstacle_radius + cfg.robot_radius, cfg.backend,
        )
        collision = hit | self._static_collision(new_pos)

        self.path_length = self.path_length + np.sqrt(((new_pos - old_pos) ** 2).sum(-1))
        self.robot_pos, self.robot_theta, self.v, self.w = new_pos, new_theta, v, w
        self.obstacle_pos, self.obstacle_vel = obs_pos, obs_vel
        self.steps = self.steps + 1
        prev_dtg, prev_err = self.dtg, self.heading_err
        self.dtg, self.heading_err = self._goal_geometry(slice(None))
        success = (self.dtg < cfg.goal_tolerance) & ~collision
        self.ranges = self._scan(slice(None), noise)
        terms = reward_terms(
            cfg, self.dtg, prev_dtg, self.heading_err, prev_err, v, cmd, self.cmd, success, collision
        )
        self.cmd = cmd
        reward = sum(terms.values())
        return reward, success, collision, terms

    # ---------------------------------------------------------------- helpers
    def _draw(self, rngs, active):
        """This step's laser noise (B, n) and obstacle uniforms (B, M, 3).

        Each world draws ``_BLOCK`` steps' worth of randomness from its own generator in one
        call and uses one row per step (two generator calls per world per step cost more
        than the rest of a 64-world step). The block is discarded at reset, so a world's
        stream depends only on its seed and actions.
        """
        cfg = self.cfg
        refill = self._cursor >= _BLOCK
        if active is not None:
            refill &= active
        if refill.any():
            for i in np.flatnonzero(refill):
                self._noise_block[:, i] = rngs[i].standard_normal((_BLOCK, cfg.n_beams))
                self._uniform_block[:, i] = rngs[i].random((_BLOCK, cfg.num_obstacles, 3))
                self._cursor[i] = 0
        if self.num_worlds == 1:
            row = min(int(self._cursor[0]), _BLOCK - 1)
            noise, u = self._noise_block[row], self._uniform_block[row]
        else:
            rows = np.minimum(self._cursor, _BLOCK - 1)
            noise, u = self._noise_block[rows, self._world_idx], self._uniform_block[rows, self._world_idx]
        self._cursor += 1 if active is None else active
        return noise, u

    def _scan(self, sl, noise):
        self.discs[sl, : self.cfg.num_obstacles, :2] = self.obstacle_pos[sl]
        return noisy_scan(
            self.robot_pos[sl], self.robot_theta[sl], self.offsets, self.discs[sl], self.segments[sl], noise, self.cfg
        )

    def _goal_geometry(self, sl):
        delta = self.goal[sl] - self.robot_pos[sl]
        dtg = np.sqrt((delta * delta).sum(-1))
        err = wrap_angle(np.arctan2(delta[:, 1], delta[:, 0]) - self.robot_theta[sl])
        return dtg, err

    def _static_collision(self, new_pos):
        """Robot disc overlapping a wall, a box or a pole at the end of the period."""
        cfg = self.cfg
        rr = cfg.robot_radius
        hit = ((new_pos < rr) | (new_pos > cfg.arena_size - rr)).any(-1)
        if cfg.num_static_boxes:
            hit |= (point_box_distance(new_pos, self.boxes)[0] < rr).any(-1)
        if cfg.num_poles:
            d = np.sqrt(((self.poles - new_pos[:, None]) ** 2).sum(-1))
            hit |= (d < rr + cfg.pole_radius).any(-1)
        return hit

    # ------------------------------------------------------------ read-outs
    def info(self, success, collision, timeout) -> dict:
        """The per-step info of every world as (B, ...) arrays (see the env docstring)."""
        info = {
            "is_success": success,
            "collision": collision,
            "timeout": timeout,
            "time": self.steps * self.cfg.dt,
            "min_obstacle_dist": self.min_gap.copy(),
            "min_ttc": self.min_ttc.copy(),
            "path_length": self.path_length.copy(),
        }
        if self.cfg.oracle_info:
            info.update(self.oracle())
        return info

    def observation(self, kind: str):
        """Normalised observations of all worlds: (B, D) float32 or a dict of arrays."""
        cfg = self.cfg
        s = cfg.num_sectors if kind == "flat" else cfg.n_beams
        out = np.empty((self.num_worlds, s + 5), dtype=np.float32)
        scan = self.ranges / cfg.laser_range
        out[:, :s] = pool_sectors(scan, s) if kind == "flat" else scan
        out[:, s] = np.minimum(self.dtg / (np.sqrt(2.0) * cfg.arena_size), 1.0)
        out[:, s + 1] = np.sin(self.heading_err)
        out[:, s + 2] = np.cos(self.heading_err)
        out[:, s + 3] = self.v / cfg.v_max
        out[:, s + 4] = self.w / cfg.w_max
        if kind == "dict":
            return {"scan": out[:, :s], "goal": out[:, s : s + 3], "velocity": out[:, s + 3 :]}
        return out

    def oracle(self) -> dict:
        """True state of every world (world frame) for oracle perception and evaluation."""
        return {
            "obstacle_states": np.concatenate(
                [self.obstacle_pos, self.obstacle_vel, self.obstacle_radius[..., None]], -1
            ),
            "robot_pose": np.concatenate([self.robot_pos, self.robot_theta[:, None]], -1),
            "robot_velocity": np.stack([self.v, self.w], -1),
            "goal_position": self.goal.copy(),
            "poles": self.poles.copy(),
            "boxes": self.boxes.copy(),
        }
