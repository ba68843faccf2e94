"""Curriculum levels and procedural obstacle courses of QuadDepthAvoid-v1.

A course is a corridor along +x: the quadrotor starts at the origin heading roughly
along x and must reach a goal ``goal_distance`` ahead. Obstacles (trees = vertical
cylinders, boxes, walls with one gap, and at the top level cylinders moving across the
corridor) fill the zone between start and goal. The four levels raise the density, the
obstacle size, the goal distance and the number of walls while narrowing the gaps
(paper: "Env_Level 1-4 of increasing difficulty"; the numbers are ours).

``LEVEL_SETS`` names alternative curricula over the same top level: ``"standard"``
(``LEVELS``, the default) and ``"early_movers"``, whose levels 2 and 3 also hold one and
two movers at the top level's speed so that dodging moving obstacles is practised before
the top level (ours, not the paper's). Level 4 is the same in every set, so success on it
stays comparable across curricula.

Courses are plain numpy records so they can be generated, measured and pickled without
a physics client; ``navzoo.envs.quad.world`` turns them into pybullet bodies.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["Level", "LEVELS", "LEVEL_SETS", "level_params", "Course", "generate_course", "course_occupancy",
           "course_difficulty", "nearest_obstacle", "mover_closest_approach", "OBSTACLE_KINDS"]

OBSTACLE_HEIGHT = 5.0  # every obstacle stands on the ground and is taller than the ceiling
WALL_THICKNESS = 0.3


@dataclass(frozen=True)
class Level:
    """Parameters of one curriculum level."""

    goal_distance: float  # m, start to goal along x
    corridor_width: float  # m; leaving |y| <= width / 2 (+ margin) ends the episode
    tree_density: float  # trees per m^2 of the obstacle zone
    tree_radius: tuple[float, float]  # m
    min_gap: float  # m, free space kept between any two static obstacles
    boxes: int  # number of box obstacles
    box_size: tuple[float, float]  # m, side lengths drawn from this range
    walls: int  # walls across the corridor, one gap each
    wall_gap: float  # m, width of the gap in a wall
    movers: int  # cylinders moving across the corridor
    mover_speed: float  # m/s
    mover_radius: float  # m


LEVELS: dict[int, Level] = {
    1: Level(8.0, 10.0, 0.06, (0.15, 0.30), 1.6, 0, (0.5, 1.0), 0, 3.0, 0, 0.0, 0.3),
    2: Level(12.0, 10.0, 0.08, (0.20, 0.45), 1.3, 3, (0.5, 1.2), 0, 3.0, 0, 0.0, 0.3),
    3: Level(16.0, 12.0, 0.075, (0.25, 0.50), 1.2, 3, (0.6, 1.4), 1, 4.0, 0, 0.0, 0.3),
    4: Level(18.0, 12.0, 0.09, (0.30, 0.60), 1.0, 4, (0.6, 1.6), 2, 3.5, 3, 0.5, 0.3),
}

LEVEL_SETS: dict[str, dict[int, Level]] = {
    "standard": LEVELS,
    "early_movers": {
        1: LEVELS[1],
        2: replace(LEVELS[2], movers=1, mover_speed=LEVELS[4].mover_speed),
        3: replace(LEVELS[3], movers=2, mover_speed=LEVELS[4].mover_speed),
        4: LEVELS[4],
    },
}


@dataclass
class Course:
    """One obstacle course, world frame (x forward, y left, z up; metres)."""

    level: int
    goal: np.ndarray  # (2,) goal x, y
    width: float
    trees: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # (N, 3) x, y, radius
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # (M, 4) x, y, half_x, half_y
    movers: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))  # (K, 5) x, y0, radius, vy, phase
    start_yaw: float | None = None  # heading at the start (rad); None draws it in +-0.3 rad
    levels: str = "standard"  # the LEVEL_SETS entry ``level`` refers to

    def mover_positions(self, t) -> np.ndarray:
        """(K, 2) mover centres at time t (s): each bounces between the corridor edges.

        With an array of times of shape (T, 1) the result is (T, K, 2), one row per time.
        """
        if not len(self.movers):
            return np.zeros((*np.shape(t)[:-1], 0, 2))
        x, y0, r, vy, _ = self.movers.T
        half = self.width / 2.0 - r
        span = 2.0 * half
        # triangle wave of period 2 span through y0
        s = np.mod(y0 + half + vy * t, 2.0 * span)
        y = np.where(s <= span, s, 2.0 * span - s) - half
        return np.stack([np.broadcast_to(x, y.shape), y], axis=-1)

    def occupancy(self, xs: np.ndarray, ys: np.ndarray, movers_at: float | None = None) -> np.ndarray:
        """``course_occupancy`` of this course: True where a cell centre (xs[i], ys[j]) lies in an obstacle."""
        return course_occupancy(self, xs, ys, movers_at=movers_at)


def _zone(level: Level) -> tuple[float, float]:
    return 2.5, level.goal_distance - 1.5


def level_params(level_id: int, levels: str = "standard") -> Level:
    """The ``Level`` numbered ``level_id`` (1-4) of the curriculum ``levels`` (a ``LEVEL_SETS`` key)."""
    if levels not in LEVEL_SETS:
        raise ValueError(f"levels={levels!r} is not one of {sorted(LEVEL_SETS)}")
    if level_id not in LEVEL_SETS[levels]:
        raise ValueError(f"level={level_id!r} is not one of {sorted(LEVEL_SETS[levels])}")
    return LEVEL_SETS[levels][level_id]


def generate_course(rng: np.random.Generator, level_id: int, levels: str = "standard") -> Course:
    """Draw a course of ``level_id`` (1-4) of curriculum ``levels`` with ``rng``; obstacles keep the level's gaps.

    The static obstacles are drawn before the movers, so a level that differs from another
    set's only in its movers gets the same trees, boxes and walls from the same seed.
    """
    lv = level_params(level_id, levels)
    half_w = lv.corridor_width / 2.0
    x0, x1 = _zone(lv)
    goal = np.array([lv.goal_distance, rng.uniform(-half_w / 3.0, half_w / 3.0)])
    keep_clear = [(np.zeros(2), 1.5), (goal, 1.5)]

    boxes: list[list[float]] = []
    # walls: evenly spaced across the zone, each made of two boxes around its gap
    wall_x = x0 + (x1 - x0) * (np.arange(lv.walls) + 1.0) / (lv.walls + 1.0)
    for wx in wall_x:
        lo, hi = -half_w + lv.wall_gap / 2.0 + 0.5, half_w - lv.wall_gap / 2.0 - 0.5
        gy = rng.uniform(lo, hi)
        left_lo, left_hi = gy + lv.wall_gap / 2.0, half_w + 1.0
        right_lo, right_hi = -half_w - 1.0, gy - lv.wall_gap / 2.0
        for a, b in ((left_lo, left_hi), (right_lo, right_hi)):
            boxes.append([wx, (a + b) / 2.0, WALL_THICKNESS / 2.0, (b - a) / 2.0])

    def wall_clearance(x: float, y: float, r: float) -> float:
        if not len(wall_x):
            return np.inf
        return float(np.min(np.abs(wall_x - x))) - WALL_THICKNESS / 2.0 - r

    placed: list[tuple[float, float, float]] = []  # footprint circles of static obstacles

    def free(x: float, y: float, r: float) -> bool:
        for c, rad in keep_clear:
            if np.hypot(x - c[0], y - c[1]) < rad + r:
                return False
        if wall_clearance(x, y, r) < lv.min_gap:
            return False
        return all(np.hypot(x - px, y - py) - r - pr >= lv.min_gap for px, py, pr in placed)

    for _ in range(lv.boxes):
        for _attempt in range(50):
            hx, hy = rng.uniform(*lv.box_size, size=2) / 2.0
            x, y = rng.uniform(x0, x1), rng.uniform(-half_w + hy, half_w - hy)
            if free(x, y, float(np.hypot(hx, hy))):
                boxes.append([x, y, hx, hy])
                placed.append((x, y, float(np.hypot(hx, hy))))
                break

    area = (x1 - x0) * lv.corridor_width
    trees: list[list[float]] = []
    for _ in range(int(round(lv.tree_density * area))):
        for _attempt in range(50):
            r = rng.uniform(*lv.tree_radius)
            x, y = rng.uniform(x0, x1), rng.uniform(-half_w, half_w)
            if free(x, y, r):
                trees.append([x, y, r])
                placed.append((x, y, r))
                break

    movers: list[list[float]] = []
    for _ in range(lv.movers):
        for _attempt in range(50):
            x = rng.uniform(x0 + 1.0, x1)
            if wall_clearance(x, 0.0, lv.mover_radius) >= lv.min_gap:
                vy = lv.mover_speed * rng.choice([-1.0, 1.0])
                movers.append([x, rng.uniform(-half_w / 2, half_w / 2), lv.mover_radius, vy, 0.0])
                break

    return Course(
        level=level_id,
        goal=goal,
        width=lv.corridor_width,
        trees=np.array(trees).reshape(-1, 3),
        boxes=np.array(boxes).reshape(-1, 4),
        movers=np.array(movers).reshape(-1, 5),
        levels=levels,
    )


OBSTACLE_KINDS = ("tree", "box", "wall", "mover")


def nearest_obstacle(course: Course, xy, t: float = 0.0) -> tuple[str, float]:
    """(kind, distance in m) of the obstacle whose footprint edge is nearest to point ``xy``.

    Kinds are ``OBSTACLE_KINDS``: trees and movers are circles (movers at time ``t``, s),
    boxes and walls rectangles (a wall is one of the two boxes of thickness
    ``WALL_THICKNESS`` around a gap). The distance is negative inside a footprint. With
    no obstacle at all the answer is ``("", inf)``. Used to name what a collision hit.
    """
    x, y = (float(v) for v in np.asarray(xy, dtype=float)[:2])
    best: tuple[str, float] = ("", np.inf)
    circles = [("tree", course.trees)]
    if len(course.movers):
        circles.append(("mover", np.c_[course.mover_positions(t), course.movers[:, 2]]))
    for kind, c in circles:
        if len(c):
            d = np.hypot(c[:, 0] - x, c[:, 1] - y) - c[:, 2]
            if d.min() < best[1]:
                best = (kind, float(d.min()))
    if len(course.boxes):
        b = course.boxes
        qx, qy = np.abs(x - b[:, 0]) - b[:, 2], np.abs(y - b[:, 1]) - b[:, 3]
        d = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0)
        i = int(np.argmin(d))
        if d[i] < best[1]:
            best = ("wall" if np.isclose(b[i, 2], WALL_THICKNESS / 2.0) else "box", float(d[i]))
    return best


def mover_closest_approach(course: Course, xy, velocity, t: float, horizon: float, samples: int = 16) -> float:
    """Smallest distance (m) from a point to a mover's edge over the next ``horizon`` seconds.

    The point starts at ``xy`` at time ``t`` and keeps the constant ``velocity`` (m/s);
    each mover follows its own trajectory (``Course.mover_positions``, bounces included).
    Both are sampled at ``samples`` times evenly spaced over ``[t, t + horizon]``,
    vectorised across samples and movers. ``inf`` without movers; negative inside one.
    Used by the env's ``mover_clearance`` reward term (ours, not the paper's).
    """
    if horizon < 0.0 or not np.isfinite(horizon):
        raise ValueError(f"horizon={horizon!r} must be a finite number >= 0 (s)")
    if int(samples) != samples or samples < 1:
        raise ValueError(f"samples={samples!r} must be an integer >= 1")
    if not len(course.movers):
        return float("inf")
    taus = np.linspace(0.0, horizon, int(samples))[:, None]  # (T, 1)
    point = np.asarray(xy, dtype=float)[:2] + taus * np.asarray(velocity, dtype=float)[:2]  # (T, 2)
    movers = course.mover_positions(t + taus)  # (T, K, 2)
    gap = np.hypot(*(movers - point[:, None, :]).transpose(2, 0, 1)) - course.movers[:, 2]
    return float(gap.min())


def course_occupancy(course: Course, xs: np.ndarray, ys: np.ndarray, movers_at: float | None = None) -> np.ndarray:
    """Boolean (len(xs), len(ys)) grid: True where a cell centre lies in an obstacle footprint.

    Trees and boxes always; the movers at time ``movers_at`` (s), or not at all with None.
    """
    gx, gy = np.meshgrid(np.asarray(xs, dtype=float), np.asarray(ys, dtype=float), indexing="ij")
    occ = np.zeros(gx.shape, dtype=bool)
    circles = [course.trees]
    if movers_at is not None and len(course.movers):
        circles.append(np.c_[course.mover_positions(movers_at), course.movers[:, 2]])
    for x, y, r in np.concatenate(circles).reshape(-1, 3):
        occ |= (gx - x) ** 2 + (gy - y) ** 2 <= r * r
    for x, y, hx, hy in course.boxes:
        occ |= (np.abs(gx - x) <= hx) & (np.abs(gy - y) <= hy)
    return occ


def course_difficulty(course: Course, resolution: float = 0.1) -> dict[str, float]:
    """Measured difficulty of a course.

    ``occupancy``: fraction of the obstacle zone covered by obstacle footprints (movers at
    t = 0 included). ``blocked_lines``: fraction of straight start-to-goal-parallel lines
    (lateral offsets across the middle half of the corridor) that hit an obstacle.
    ``obstacles``: number of obstacle bodies. ``goal_distance``: m.
    """
    x0, x1 = _zone(level_params(course.level, course.levels))
    half_w = course.width / 2.0
    xs = np.arange(x0, x1, resolution) + resolution / 2
    ys = np.arange(-half_w, half_w, resolution) + resolution / 2
    occ = course_occupancy(course, xs, ys, movers_at=0.0)
    middle = np.abs(ys) <= half_w / 2
    return {
        "occupancy": float(occ.mean()),
        "blocked_lines": float(occ[:, middle].any(axis=0).mean()),
        "obstacles": float(len(course.trees) + len(course.boxes) + len(course.movers)),
        "goal_distance": float(course.goal[0]),
    }
