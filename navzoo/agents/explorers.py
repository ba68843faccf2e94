"""Exploration agents for ExploreRooms under ``ExplorationMap`` (issue 57): frontier, POMDP, random walk.

Each has SB3's ``predict(obs, state, episode_start, deterministic)`` and reads only the
observation (``map`` log-odds, ``odometry``, ``ranges`` / ``valid``) plus the static frame and
limits of the wrapper's ``map_spec`` (grid origin and resolution, sensor geometry, robot
radius, v / w limits, dt), given once at construction (``from_env``). Internal state (goal,
blacklist, clock) is reset when ``episode_start`` is true. A twist (v, w) becomes the env's
action ``(2 v / v_max - 1, w / w_max)``.

``FrontierExplorer`` (explore_lite's behaviour on ``estimators.exploration.FrontierPlanner``):
a 360 deg spin on the spot at the start; replanning every ``replan_period`` = 1 s of simulated
time (explore_lite's ``planner_frequency`` 1 Hz) with hysteresis: the current goal is kept
while its frontier is still a frontier and the new best costs no less than the current goal's
remaining cost minus ``hysteresis`` (1 m; ours), and a kept goal's path is planned again on
the current map (a goal kept on a path planned on an older map runs into walls seen since;
move_base replans the path to its goal too); a goal is blacklisted after
``progress_timeout`` = 30 s without the distance to it shrinking by 0.1 m (explore_lite's
``progress_timeout``), on a planning failure (no path to it, also for a kept goal), or on an
arrival that does not clear it (the robot turns to face the frontier, and if the next plan
still picks it, it is blacklisted). Paths cross unknown cells (navfn's ``allow_unknown``, on by default in ROS) and
keep ``robot_radius`` + ``safety_margin`` (0.1 m, ours) from occupied cells and carry the
planner's inflation cost (weight ``INFLATION_WEIGHT`` = 4, navfn's ratio), so they pass doors
near their middle. A shared ``PurePursuit`` follows them. When no reachable frontier is left
the explorer stops (``done``) and holds still.

``PomdpExplorer`` (the paper's planner, ``estimators.exploration.PartialMapSimulation``): the
same start spin; then a partial-map-simulation decision on the current map gives the best
control sequence and its end pose (the goal); the robot follows the sequence's simulated
trajectory with pure pursuit and turns to the goal heading, then decides again. It falls back
to the frontier explorer for one frontier goal when the best reward is below the planner's
``min_reward`` (30 unknown cells' worth) or the goal is not reached within ``goal_timeout``
= 10 s; it stops when the frontier planner finds no reachable frontier.

``RandomWalkExplorer``: drives straight at v_max until the front wedge reads a wall within
``turn_distance`` (0.8 m, ours) in the robot's corridor or a blind beam (nearer than the
sensor's minimum range), then turns on the spot by a uniform random angle in [90, 270] deg,
and on. Its generator is seeded per episode from ``seed`` and the start pose, so an episode
does not depend on which episodes ran before it in the same process.
"""

from __future__ import annotations

import math
import time
import zlib
from abc import ABC, abstractmethod

import numpy as np

from navzoo.core.angles import wrap_angle_float
from navzoo.core.motion import integrate_pose
from navzoo.estimators.exploration import FrontierPlanner, PurePursuit, frontier_mask

__all__ = ["FrontierExplorer", "PomdpExplorer", "RandomWalkExplorer", "EXPLORER_KINDS", "map_spec_of"]

EXPLORER_KINDS = ("frontier", "pomdp", "random_walk")

#: clearance (m) beyond the robot radius that planned paths and rollouts keep from occupied cells (ours)
SAFETY_MARGIN = 0.1

#: weight of the inflation cost on planned paths (FrontierPlanner's module docstring: navfn's ratio)
INFLATION_WEIGHT = 4.0

#: the probabilities ExplorationMap's grid clamps to: what one simulated observation leaves in a free /
#: occupied cell of the POMDP's rollouts (so a fully known map has no information left to gain)
CLAMPS = (0.12, 0.97)


def map_spec_of(env) -> dict:
    """The ``ExplorationMap`` wrapper's ``map_spec`` of ``env`` (ValueError when it has none)."""
    try:
        return dict(env.get_wrapper_attr("map_spec"))
    except AttributeError:
        raise ValueError("the exploration agents need an env wrapped in navzoo.wrappers.ExplorationMap "
                         "(its map_spec); wrap the env first") from None


def _tri(log_odds) -> np.ndarray:
    L = np.asarray(log_odds)
    return np.where(L > 0.0, 1, np.where(L < 0.0, 0, -1)).astype(np.int8)


def _pose(obs) -> np.ndarray:
    pose = np.asarray(obs["odometry"], dtype=np.float64)
    if pose.shape != (3,) or not np.isfinite(pose).all():
        raise ValueError(f"observation odometry {pose.tolist()} must be 3 finite numbers")
    return pose


def _starting(episode_start) -> bool:
    return episode_start is None or bool(np.asarray(episode_start).ravel()[0])


class _Explorer(ABC):
    """Shared parts: the frame, the twist-to-action map, the start spin, the clock."""

    def __init__(self, spec: dict, spin: bool = True):
        self.spec = dict(spec)
        self.v_max, self.w_max, self.dt = float(spec["v_max"]), float(spec["w_max"]), float(spec["dt"])
        self.spin = bool(spin)
        self.decision_times: list[float] = []
        self._res, self._origin = float(spec["resolution"]), np.asarray(spec["origin"], dtype=float)
        yaws = np.asarray(spec["mount_yaws"], dtype=float)[:, None]
        n = int(spec["n_beams"])
        self._beams = (yaws + float(spec["fov"]) * ((np.arange(n) + 0.5) / n - 0.5)[None]).ravel()
        self._suspect = np.zeros(tuple(spec["shape"]), dtype=bool)
        self._reset()

    @classmethod
    def from_env(cls, env, **kwargs):
        return cls(map_spec_of(env), **kwargs)


    def _reset(self) -> None:
        self.t = 0.0
        self.done = False
        self.decision_times = []
        if hasattr(self, "_suspect"):
            self._suspect[:] = False
        self._spun = 0.0 if self.spin else 2 * math.pi
        self._last_theta = None

    def action(self, v: float, w: float) -> np.ndarray:
        a = np.array([2.0 * v / self.v_max - 1.0, w / self.w_max], dtype=np.float32)
        return np.clip(a, -1.0, 1.0)

    def _spinning(self, pose) -> bool:
        """True while the start spin (one full turn, measured on the odometry) is under way."""
        if self._last_theta is not None:
            self._spun += abs(wrap_angle_float(pose[2] - self._last_theta))
        self._last_theta = pose[2]
        return self._spun < 2 * math.pi - 0.05

    def _mark_blind(self, observation, pose) -> bool:
        """Record the cells along blind beams (a wall nearer than the sensor's minimum range) as
        suspect; True when a blind beam looks ahead into the robot's corridor."""
        ranges = np.asarray(observation["ranges"], dtype=float)
        valid = np.asarray(observation["valid"]).astype(bool)
        blind = ~valid & (ranges < 1e-9)
        if not blind.any():
            return False
        ang = self._beams[blind] + pose[2]
        radius = float(self.spec["robot_radius"])
        depth = np.arange(radius, float(self.spec["min_range"]) + 1e-9, self._res)
        xs = pose[0] + depth[None, :] * np.cos(ang)[:, None]
        ys = pose[1] + depth[None, :] * np.sin(ang)[:, None]
        cols = np.floor((xs - self._origin[0]) / self._res).astype(int).ravel()
        rows = np.floor((ys - self._origin[1]) / self._res).astype(int).ravel()
        H, W = self._suspect.shape
        on = (rows >= 0) & (rows < H) & (cols >= 0) & (cols < W)
        self._suspect[rows[on], cols[on]] = True
        rel = np.abs(np.vectorize(wrap_angle_float)(self._beams[blind]))
        return bool((rel < math.radians(35.0)).any())

    def _would_touch(self, log_odds, pose, v: float, w: float, horizon: float = 0.5, gap: float = 0.03) -> bool:
        """True when the arc of (v, w) over ``horizon`` s brings the disc within ``gap`` of an occupied
        cell (a safety check on the local window of the map; the caller adds the time the robot needs
        to brake from its executed speed, ``v / a_max``, to the horizon)."""
        radius = float(self.spec["robot_radius"]) + gap
        reach = v * horizon + radius + self._res
        res, (x0, y0) = self._res, self._origin
        H, W = self._suspect.shape
        c0, c1 = max(int((pose[0] - reach - x0) / res), 0), min(int((pose[0] + reach - x0) / res) + 1, W)
        r0, r1 = max(int((pose[1] - reach - y0) / res), 0), min(int((pose[1] + reach - y0) / res) + 1, H)
        if c1 <= c0 or r1 <= r0:
            return False
        blocked = np.asarray(log_odds[r0:r1, c0:c1]) > 0.0
        rr, cc = np.nonzero(blocked)
        if not len(rr):
            return False
        cx, cy = x0 + (c0 + cc + 0.5) * res, y0 + (r0 + rr + 0.5) * res
        poses = [np.asarray(pose, dtype=float)]
        for _ in range(max(1, int(round(horizon / self.dt)))):
            poses.append(integrate_pose(poses[-1], v, w, self.dt))
        p = np.array(poses[1:])
        d2 = (cx[None] - p[:, :1]) ** 2 + (cy[None] - p[:, 1:2]) ** 2
        now = (cx - pose[0]) ** 2 + (cy - pose[1]) ** 2
        # only cells the motion brings closer than the gap count (the robot may leave a wall it is near)
        return bool(((d2 < radius**2) & (d2 < now[None] - 1e-12)).any())

    def planning_grid(self, observation) -> np.ndarray:
        """The map's tri-state view with suspect cells still unknown in the map counted as occupied."""
        tri = _tri(observation["map"])
        tri[self._suspect & (tri == -1)] = 1
        return tri

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        if _starting(episode_start):
            self._reset()
        pose = _pose(observation)
        self._front_blocked = self._mark_blind(observation, pose)
        if self._spinning(pose):
            v, w = 0.0, self.w_max
        elif self.done:
            v, w = 0.0, 0.0
        else:
            v, w = self._twist(observation, pose)
            coast = float(np.asarray(observation["velocity"], dtype=float)[0]) / float(self.spec.get("a_max", 1.0))
            if v > 0.0 and (self._front_blocked or self._would_touch(observation["map"], pose, v, w, 0.5 + coast)):
                # a wall nearer than the sensor sees, or a known wall on the next half second's arc: turn instead
                v = 0.0
                w = w if abs(w) > 0.1 * self.w_max else self.w_max
                self._blocked()
        self.t += self.dt
        return self.action(v, w), state

    @abstractmethod
    def _twist(self, observation, pose) -> tuple[float, float]:
        """The (v, w) of this step once the start spin is over and exploration is not done."""

    def _blocked(self) -> None:  # noqa: B027 - a hook: nothing to do unless the explorer plans
        """Called when a forward command was stopped by a blind beam ahead (replan at the next step)."""


class FrontierExplorer(_Explorer):
    """explore_lite-style frontier exploration (module docstring)."""

    def __init__(self, spec: dict, replan_period: float = 1.0, progress_timeout: float = 30.0,
                 hysteresis: float = 1.0, safety_margin: float = SAFETY_MARGIN, spin: bool = True,
                 potential_scale: float = 3.0, gain_scale: float = 1.0, min_frontier_size: float = 0.75,
                 inflation_weight: float = INFLATION_WEIGHT):
        for name, value in (("replan_period", replan_period), ("progress_timeout", progress_timeout),
                            ("hysteresis", hysteresis), ("safety_margin", safety_margin)):
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not (number and value >= 0 and math.isfinite(value)):
                raise ValueError(f"{name}={value!r} must be a finite number >= 0")
        self.planner = FrontierPlanner(resolution=spec["resolution"], origin=tuple(spec["origin"]),
                                       robot_radius=spec["robot_radius"] + safety_margin,
                                       potential_scale=potential_scale, gain_scale=gain_scale,
                                       min_frontier_size=min_frontier_size, allow_unknown=True,
                                       target="centroid", inflation_weight=inflation_weight)
        self.follower = PurePursuit(v_max=spec["v_max"], w_max=spec["w_max"])
        self.replan_period, self.progress_timeout, self.hysteresis = replan_period, progress_timeout, hysteresis
        super().__init__(spec, spin)

    def _reset(self) -> None:
        super()._reset()
        self.blacklist: list[np.ndarray] = []
        self.goal = None  # the FrontierGoal followed
        self._path_xy = None
        self._next_plan = 0.0
        self._best_dist, self._progress_t = math.inf, 0.0
        self._arrived = False
        self.plans = 0

    # frontier bookkeeping ------------------------------------------------------------------
    def _frontier_alive(self, tri) -> bool:
        cells = self.goal.frontier.cells
        return bool(frontier_mask(tri)[cells[:, 0], cells[:, 1]].any())

    def _blacklist_goal(self) -> None:
        if self.goal is not None:
            self.blacklist.append(np.asarray(self.goal.goal, dtype=float))
        self.goal, self._path_xy, self._arrived = None, None, False

    def _adopt(self, plan) -> None:
        self.goal = plan
        self._path_xy = self._world_path(plan.path) if len(plan.path) else np.asarray(plan.goal, dtype=float)[None]
        self._best_dist, self._progress_t = math.inf, self.t
        self._arrived = False

    def _world_path(self, cells) -> np.ndarray:
        return self.planner.world_of(np.asarray(cells).T).T

    def replan(self, tri, pose) -> None:
        """One planning round (1 Hz): choose, keep or blacklist the goal."""
        t0 = time.perf_counter()
        plan = self.planner.plan(tri, pose[:2], self.blacklist)
        self.decision_times.append(time.perf_counter() - t0)
        self.plans += 1
        if plan is None:
            self.goal, self._path_xy = None, None
            self.done = True
            return
        if self.goal is not None:
            same = float(np.hypot(*(plan.goal - self.goal.goal))) <= self.planner.blacklist_radius
            if self._arrived and same:  # arrived, faced it, and it is still the best: it cannot be cleared
                self._blacklist_goal()
                self.replan(tri, pose)
                return
            if not self._arrived and self._frontier_alive(tri) and not same:
                # the current goal's path and cost on the current map (the map has grown since),
                # read off the search this round's plan ran from the robot
                route = plan.route(self.goal.cell)
                if route is None:
                    self._blacklist_goal()  # no longer reachable: a planning failure
                else:
                    p = self.planner
                    remaining = p.potential_scale * route[1] - p.gain_scale * self.goal.frontier.size
                    if plan.cost >= remaining - self.hysteresis:  # hysteresis: keep the current goal
                        self._path_xy = self._world_path(route[0])
                        return
        self._adopt(plan)

    def _blocked(self) -> None:
        self._next_plan = self.t + self.dt

    def _twist(self, observation, pose) -> tuple[float, float]:
        tri = self.planning_grid(observation)
        if self.t >= self._next_plan - 1e-9 or self.goal is None:
            self._next_plan = self.t + self.replan_period
            self.replan(tri, pose)
            if self.done or self.goal is None:
                return 0.0, 0.0
        return self._follow(pose)

    def _follow(self, pose) -> tuple[float, float]:
        dist = float(np.hypot(*(self.goal.goal - pose[:2])))
        if dist < self._best_dist - 0.1:
            self._best_dist, self._progress_t = dist, self.t
        elif self.t - self._progress_t > self.progress_timeout:
            self._blacklist_goal()
            self._next_plan = self.t  # plan again at the next step
            return 0.0, 0.0
        if self._arrived:  # face the frontier so the front wedge looks at it
            centre = self.goal.frontier.cells.mean(axis=0)
            target = self.planner.world_of(centre)
            alpha = wrap_angle_float(math.atan2(target[1] - pose[1], target[0] - pose[0]) - pose[2])
            return (0.0, max(-self.w_max, min(self.w_max, 2.0 * alpha))) if abs(alpha) > 0.2 else (0.0, 0.0)
        cmd = self.follower.command(pose, self._path_xy)
        if cmd.done:
            self._arrived = True
            return 0.0, 0.0
        return cmd.v, cmd.w


class PomdpExplorer(_Explorer):
    """Partial-map-simulation exploration with a frontier fallback (module docstring)."""

    def __init__(self, spec: dict, goal_timeout: float = 10.0, seed: int = 0, spin: bool = True,
                 planner_kwargs: dict | None = None, frontier_kwargs: dict | None = None):
        from navzoo.estimators.exploration import DepthWedges, PartialMapSimulation

        if isinstance(goal_timeout, bool) or not isinstance(goal_timeout, (int, float)) or not goal_timeout > 0:
            raise ValueError(f"goal_timeout={goal_timeout!r} must be a number > 0")
        sensor = DepthWedges(mount_yaws=tuple(spec["mount_yaws"]), fov=spec["fov"], n_beams=spec["n_beams"],
                             min_range=spec["min_range"], max_range=spec["max_range"])
        self.pms = PartialMapSimulation(resolution=spec["resolution"], origin=tuple(spec["origin"]), sensor=sensor,
                                        robot_radius=spec["robot_radius"] + SAFETY_MARGIN,
                                        **{"observed_p": CLAMPS, **(planner_kwargs or {})})
        self.fallback = FrontierExplorer(spec, spin=False, **(frontier_kwargs or {}))
        self.follower = PurePursuit(v_max=spec["v_max"], w_max=spec["w_max"])
        self.goal_timeout, self.seed = float(goal_timeout), int(seed)
        super().__init__(spec, spin)

    def _reset(self) -> None:
        super()._reset()
        self.mode = "pomdp"
        self.decision = None
        self._traj = None
        self._goal_t = 0.0
        self._rng = None
        self.fallbacks = 0
        if hasattr(self, "fallback"):
            self.fallback._reset()

    def _decide(self, log_odds, pose) -> None:
        prob = 1.0 / (1.0 + np.exp(-np.asarray(log_odds, dtype=np.float64)))
        t0 = time.perf_counter()
        self.decision = self.pms.plan(prob, pose, self._rng)
        self.decision_times.append(time.perf_counter() - t0)
        self._goal_t = self.t
        if self.decision.fallback:
            self._start_fallback()
            return
        # the simulated trajectory of the best sequence, sampled every 0.1 s
        steps = int(round(self.pms.epoch / self.pms.sim_dt))
        poses = [pose]
        for v, w in np.asarray(self.decision.controls, dtype=float):
            for _ in range(steps):
                poses.append(integrate_pose(poses[-1], v, w, self.pms.sim_dt))
        goal = np.asarray(self.decision.goal, dtype=float)
        traj = np.array(poses)
        end = int(np.argmin(np.hypot(traj[:, 0] - goal[0], traj[:, 1] - goal[1])))
        self._traj = traj[: end + 1, :2]

    def _start_fallback(self) -> None:
        self.mode = "frontier"
        self.fallbacks += 1
        fb = self.fallback
        fb.done, fb.goal, fb._path_xy, fb._arrived = False, None, None, False
        fb.t, fb._next_plan = self.t, self.t
        self._fallback_goal = None

    def _twist(self, observation, pose) -> tuple[float, float]:
        if self._rng is None:
            self._rng = np.random.default_rng([self.seed, zlib.crc32(np.asarray(observation["odometry"]).tobytes())])
        if self.mode == "frontier":
            return self._frontier_step(observation, pose)
        if self.decision is None:
            self._decide(observation["map"], pose)
            if self.mode == "frontier":
                return self._frontier_step(observation, pose)
        if self.t - self._goal_t > self.goal_timeout:
            self.decision = None
            self._start_fallback()
            return self._frontier_step(observation, pose)
        cmd = self.follower.command(pose, self._traj)
        if not cmd.done:
            return cmd.v, cmd.w
        alpha = wrap_angle_float(float(self.decision.goal[2]) - pose[2])
        if abs(alpha) > 0.15:
            return 0.0, max(-self.w_max, min(self.w_max, 2.0 * alpha))
        self.decision = None  # reached: decide again at the next step
        return 0.0, 0.0

    def _frontier_step(self, observation, pose) -> tuple[float, float]:
        """Follow one frontier goal with the frontier explorer, then hand back to the POMDP planner."""
        fb = self.fallback
        fb.t = self.t
        fb._suspect = self._suspect
        tri = self.planning_grid(observation)
        if fb.goal is None:
            fb.replan(tri, pose)
            self.decision_times.append(fb.decision_times[-1])
            if fb.done:
                self.done = True
                return 0.0, 0.0
            if fb.goal is None:
                return 0.0, 0.0
            self._fallback_goal = fb.goal
        v, w = fb._follow(pose)
        if fb.goal is None or fb._arrived or not fb._frontier_alive(tri):
            self.mode, self.decision = "pomdp", None  # goal reached, cleared or blacklisted
        return v, w


class RandomWalkExplorer(_Explorer):
    """Straight runs and random turns (module docstring)."""

    def __init__(self, spec: dict, turn_distance: float = 0.8, seed: int = 0, spin: bool = False):
        if isinstance(turn_distance, bool) or not isinstance(turn_distance, (int, float)) or not turn_distance > 0:
            raise ValueError(f"turn_distance={turn_distance!r} must be a number > 0")
        self.turn_distance, self.seed = float(turn_distance), int(seed)
        yaws = np.asarray(spec["mount_yaws"], dtype=float)
        front = int(np.argmin(np.abs(np.vectorize(wrap_angle_float)(yaws))))
        n, fov = int(spec["n_beams"]), float(spec["fov"])
        angles = yaws[front] + fov * ((np.arange(n) + 0.5) / n - 0.5)
        self._front = slice(front * n, (front + 1) * n)
        self._lateral = np.abs(np.sin(angles))
        self._ahead = np.cos(angles)
        self._radius = float(spec["robot_radius"])
        super().__init__(spec, spin)

    def _reset(self) -> None:
        super()._reset()
        self._rng = None
        self._turn_left = 0.0

    def _twist(self, observation, pose) -> tuple[float, float]:
        if self._rng is None:
            self._rng = np.random.default_rng([self.seed, zlib.crc32(np.asarray(observation["odometry"]).tobytes())])
        if self._turn_left > 0.0:
            step = min(self._turn_left, self.w_max * self.dt)
            self._turn_left -= step
            return 0.0, self.w_max
        r = np.asarray(observation["ranges"], dtype=float)[self._front]
        ok = np.asarray(observation["valid"])[self._front].astype(bool)
        blind = ~ok & (r < 1e-9)
        in_corridor = r * self._lateral <= self._radius + 0.1
        blocked = (ok & in_corridor & (r * self._ahead < self.turn_distance)).any() or blind.any()
        if blocked:
            self._turn_left = float(self._rng.uniform(0.5 * math.pi, 1.5 * math.pi))
            return 0.0, self.w_max
        return self.v_max, 0.0


def make_explorer(kind: str, env, **kwargs):
    """The explorer of ``kind`` for an ``ExplorationMap``-wrapped env."""
    cls = {"frontier": FrontierExplorer, "pomdp": PomdpExplorer, "random_walk": RandomWalkExplorer}.get(kind)
    if cls is None:
        raise ValueError(f"unknown explorer kind {kind!r}; choose one of {list(EXPLORER_KINDS)}")
    return cls.from_env(env, **kwargs)


__all__.append("make_explorer")
