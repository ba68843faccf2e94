"""A privileged planner for QuadDepthAvoid-v1: it knows the course map and follows a shortest path.

Not a fair competitor of the depth-image agents: it reads the course of the env it flies
through the env's privileged interface (attributes of ``env.unwrapped``, listed in the
QuadDepthAvoid-v1 docstring: ``course`` with its goal, width, static-obstacle grid
``occupancy`` and the movers' ``mover_positions``; ``distance_scale``; ``config``), so it
imports no env. Each episode it solves proves that course solvable with the env's vehicle,
controller and step budget, so its success rate per level is a floor under what a policy
can reach there: it answers "can level 4 be flown in 200 steps at all?", which the
learning curves cannot.

Plan (once per episode): the static obstacles rasterised at ``resolution``
(``course.occupancy``); cells nearer than ``inflation`` to an obstacle or to the corridor
edge removed; each free cell costing ``1 + k_clear / clearance`` per metre (scipy's
Euclidean distance transform); the cost-to-go to the goal cell and its predecessors from
scipy's Dijkstra on the 8-connected grid.

Follow (every step):
- the vehicle position comes from the observation (goal distance and bearing, yaw from
  the quaternion) and the known goal;
- the yaw-rate action is ``k_yaw`` per rad of bearing to the path point ``lookahead``
  metres ahead;
- the speed action falls linearly with the sharpest bearing to the ``preview`` points
  (zero at ``turn_slow`` rad), because the yaw rate is limited, and with clearance below
  ``inflation + slow_clearance``;
- it is then lowered to the fastest of five speeds whose constant-speed run along the
  path over ``mover_horizon`` s keeps ``mover_clearance`` from the movers.

It has SB3's ``predict`` call and no recurrent state: the plan and the mover clock are
keyed by the course object, one ``predict`` per env step. Observation entries are read
through the env's ``state_layout``. Defaults were tuned on level-4 courses of seeds
2,000,000 onward (``navzoo.core.seeding.TUNING_SEED_BASE``), disjoint from the
``quad_levels`` evaluation seeds.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from navzoo.core.angles import wrap_angle
from navzoo.core.rotations import quat_to_euler

__all__ = ["CoursePlanner", "plan_course"]


class CoursePlan:
    """Cost-to-go and predecessors of a course's free grid cells toward its goal."""

    def __init__(self, course, resolution: float, inflation: float, k_clear: float):
        half = course.width / 2.0
        self.resolution = resolution
        self.xs = np.arange(-2.0, course.goal[0] + 2.0, resolution) + resolution / 2.0
        self.ys = np.arange(-half, half, resolution) + resolution / 2.0
        occ = course.occupancy(self.xs, self.ys, movers_at=None)
        clearance = ndimage.distance_transform_edt(~occ) * resolution
        edge = half - np.abs(self.ys)[None, :]
        clearance = np.minimum(clearance, np.broadcast_to(edge, occ.shape))
        free = clearance > inflation
        nx, ny = occ.shape
        index = np.arange(nx * ny).reshape(nx, ny)
        cost = 1.0 + k_clear / np.maximum(clearance, resolution)
        rows, cols, weights = [], [], []
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a = (slice(0, nx - dx), slice(max(0, -dy), ny - max(0, dy)))  # cells (i, j)
            b = (slice(dx, nx), slice(max(0, -dy) + dy, ny - max(0, dy) + dy))  # their neighbours (i+dx, j+dy)
            ok = free[a] & free[b]
            w = 0.5 * (cost[a] + cost[b]) * resolution * math.hypot(dx, dy)
            rows.append(index[a][ok])
            cols.append(index[b][ok])
            weights.append(w[ok])
        r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
        graph = coo_matrix((np.r_[w, w], (np.r_[r, c], np.r_[c, r])), shape=(nx * ny, nx * ny)).tocsr()
        self.free, self.clearance = free, clearance
        self.goal_cell = self._cell(course.goal)
        gx, gy = np.unravel_index(self.goal_cell, occ.shape)
        if not free[gx, gy]:  # the goal area is kept clear by the generator; be safe anyway
            fx, fy = np.nonzero(free)
            k = np.argmin((fx - gx) ** 2 + (fy - gy) ** 2)
            self.goal_cell = int(index[fx[k], fy[k]])
        self.cost_to_go, self.predecessors = dijkstra(graph, indices=self.goal_cell, return_predecessors=True)
        self.reachable = np.isfinite(self.cost_to_go).reshape(occ.shape)

    def _cell(self, xy) -> int:
        i = int(np.clip(round((xy[0] - self.xs[0]) / self.resolution), 0, len(self.xs) - 1))
        j = int(np.clip(round((xy[1] - self.ys[0]) / self.resolution), 0, len(self.ys) - 1))
        return i * len(self.ys) + j

    def centre(self, cell: int) -> np.ndarray:
        i, j = divmod(int(cell), len(self.ys))
        return np.array([self.xs[i], self.ys[j]])

    def path_length(self, start) -> float:
        """Length (m) of the planned path from ``start`` (x, y) to the goal; inf when cut off from it."""
        cell = self._cell(start)
        if not np.isfinite(self.cost_to_go[cell]):
            return math.inf
        length, here = 0.0, self.centre(cell)
        while cell != self.goal_cell:
            cell = int(self.predecessors[cell])
            there = self.centre(cell)
            length += float(np.hypot(*(there - here)))
            here = there
        return length

    def clearance_at(self, xy) -> float:
        """Distance (m) from ``xy`` to the nearest static obstacle or corridor edge (grid value)."""
        i, j = divmod(self._cell(xy), len(self.ys))
        return float(self.clearance[i, j])

    def nearest_reachable(self, xy) -> int | None:
        """The cell of ``xy`` if it connects to the goal, else the nearest that does (None: none)."""
        cell = self._cell(xy)
        if np.isfinite(self.cost_to_go[cell]):
            return cell
        ri, rj = np.nonzero(self.reachable)
        if not len(ri):
            return None
        i, j = divmod(cell, len(self.ys))
        k = np.argmin((ri - i) ** 2 + (rj - j) ** 2)
        return int(ri[k] * len(self.ys) + rj[k])

    def lookahead_points(self, xy, distances) -> np.ndarray:
        """(len(distances), 2) points that many metres along the path from the cell nearest ``xy``.

        ``distances`` ascending; points past the goal are the goal.
        """
        cell = self.nearest_reachable(xy)
        if cell is None:
            return np.repeat(self.centre(self.goal_cell)[None], len(distances), axis=0)
        points, travelled, here = [], 0.0, self.centre(cell)
        for distance in distances:
            while cell != self.goal_cell and travelled < distance:
                cell = int(self.predecessors[cell])
                there = self.centre(cell)
                travelled += float(np.hypot(*(there - here)))
                here = there
            points.append(here)
        return np.array(points)


def plan_course(course, resolution: float = 0.1, inflation: float = 0.5, k_clear: float = 0.5) -> CoursePlan:
    """The shortest-path plan of ``course`` (an env's ``course``: static obstacles, inflated by ``inflation`` m)."""
    if not 0.0 < resolution <= 0.5:
        raise ValueError(f"resolution={resolution!r} must be in (0, 0.5] m")
    if inflation < 0.0:
        raise ValueError(f"inflation={inflation!r} must be >= 0 m")
    return CoursePlan(course, float(resolution), float(inflation), float(k_clear))


class CoursePlanner:
    """Privileged path following on the known course, with the SB3 ``predict`` call."""

    def __init__(self, env, state_layout: list[str], resolution: float = 0.1, inflation: float = 0.5,
                 k_clear: float = 0.5, lookahead: float = 1.0, k_yaw: float = 2.0, max_speed: float = 1.0,
                 mover_horizon: float = 2.0, mover_clearance: float = 0.7, slow_clearance: float = 0.4,
                 preview: tuple[float, ...] = (2.0, 3.0), turn_slow: float = 0.7):
        for name in ("goal_distance", "goal_bearing", "qx", "qy", "qz", "qw"):
            if name not in state_layout:
                raise ValueError(f"state_layout has no {name!r} entry; got {state_layout}")
        if not -1.0 <= max_speed <= 1.0:
            raise ValueError(f"max_speed={max_speed!r} must be a speed action in [-1, 1]")
        if mover_horizon <= 0.0 or mover_clearance < 0.0:
            raise ValueError(f"need mover_horizon > 0 s and mover_clearance >= 0 m; got {mover_horizon}, "
                             f"{mover_clearance}")
        if lookahead <= 0.0:
            raise ValueError(f"lookahead={lookahead!r} must be > 0 m")
        self.env = env
        self.index = {n: state_layout.index(n) for n in ("goal_distance", "goal_bearing", "qx", "qy", "qz", "qw")}
        self.n_actions = 3 if "prev_climb_action" in state_layout else 2
        self.plan_kwargs = {"resolution": resolution, "inflation": inflation, "k_clear": k_clear}
        self.lookahead, self.k_yaw, self.max_speed = float(lookahead), float(k_yaw), float(max_speed)
        self.mover_horizon, self.mover_clearance = float(mover_horizon), float(mover_clearance)
        if slow_clearance <= 0.0:
            raise ValueError(f"slow_clearance={slow_clearance!r} must be > 0 m")
        self.slow_clearance = float(slow_clearance)
        if turn_slow <= 0.0:
            raise ValueError(f"turn_slow={turn_slow!r} must be > 0 rad")
        self.turn_slow = float(turn_slow)
        self.preview = tuple(sorted(float(d) for d in preview if d > lookahead))
        self._course = None
        self._plan: CoursePlan | None = None
        self._steps = 0

    @classmethod
    def from_env(cls, env, **kwargs) -> CoursePlanner:
        """The planner of ``env``, reading its privileged interface (``state_layout``, ``course``, ...)."""
        layout = getattr(env.unwrapped, "state_layout", None)
        if layout is None or not all(hasattr(env.unwrapped, name) for name in ("course", "distance_scale", "config")):
            raise ValueError(f"{env} has no state_layout / course / distance_scale / config; the course planner "
                             "needs QuadDepthAvoid-v1")
        return cls(env.unwrapped, layout, **kwargs)

    def pose(self, state: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, float]:
        """Vehicle (x, y) and yaw from one observation's state vector and the known goal."""
        ix = self.index
        yaw = quat_to_euler([float(state[ix[q]]) for q in ("qx", "qy", "qz", "qw")])[2]
        distance = float(state[ix["goal_distance"]]) * self.env.distance_scale
        direction = yaw + float(state[ix["goal_bearing"]]) * math.pi
        return goal - distance * np.array([math.cos(direction), math.sin(direction)]), yaw

    def _time_movers(self, course, xy: np.ndarray, speed_cap: float) -> float:
        """The fastest speed action <= ``speed_cap`` whose run along the path keeps clear of the movers.

        Candidates from -1 (slowest) to the cap are rolled out at constant speed over
        ``mover_horizon`` s against the movers' known motion; the first clear by
        ``mover_clearance`` m wins, else the one passing farthest from them.
        """
        if not len(course.movers):
            return float(speed_cap)
        cfg = self.env.config
        lo, hi = cfg.speed_limits
        t0 = self._steps * cfg.control_period  # one predict per env step since the reset
        times = np.arange(1, int(self.mover_horizon / cfg.control_period) + 1) * cfg.control_period
        movers = course.mover_positions(t0 + times[:, None])  # (T, K, 2)
        reach = course.movers[:, 2] + self.mover_clearance
        candidates = np.linspace(speed_cap, -1.0, 5)
        distances = np.outer(lo + (candidates + 1.0) / 2.0 * (hi - lo), times).ravel()
        order = np.argsort(distances, kind="stable")
        paths = np.empty((len(distances), 2))
        paths[order] = self._plan.lookahead_points(xy, distances[order])  # one walk along the path for all
        paths = paths.reshape(len(candidates), len(times), 2)
        gaps = (np.linalg.norm(movers[None] - paths[:, :, None, :], axis=-1) - reach).min(axis=(1, 2))
        clear = np.nonzero(gaps >= 0.0)[0]
        return float(candidates[clear[0]] if len(clear) else candidates[np.argmax(gaps)])

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """One action (n,) for one Dict observation of the env given at construction."""
        course = self.env.course
        if course is None:
            raise RuntimeError("the env has no course yet: reset it before predict")
        if course is not self._course:
            self._course, self._plan, self._steps = course, plan_course(course, **self.plan_kwargs), 0
        vec = np.asarray(observation["state"], dtype=np.float64).reshape(-1)
        xy, yaw = self.pose(vec, np.asarray(course.goal, dtype=np.float64))
        points = self._plan.lookahead_points(xy, [self.lookahead, *self.preview])
        errors = np.arctan2(points[:, 1] - xy[1], points[:, 0] - xy[0]) - yaw
        errors = wrap_angle(errors)
        error = float(errors[0])
        # slow down for the sharpest turn coming up (the yaw rate is limited) and near obstacles
        turn = max(0.0, 1.0 - float(np.abs(errors).max()) / self.turn_slow)
        room = np.clip((self._plan.clearance_at(xy) - self.plan_kwargs["inflation"]) / self.slow_clearance, 0.0, 1.0)
        speed = -1.0 + (self.max_speed + 1.0) * turn * room
        speed = self._time_movers(course, xy, speed)
        action = np.zeros(self.n_actions, dtype=np.float32)
        action[0], action[1] = speed, float(np.clip(self.k_yaw * error, -1.0, 1.0))
        self._steps += 1
        return action, state
