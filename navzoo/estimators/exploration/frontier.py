"""Frontier search on a tri-state occupancy grid (explore_lite's rule set; issue 57).

The grid is tri-state, as ``OccupancyGrid.tri_state()`` gives it: ``-1`` unknown, ``0`` free,
``1`` occupied; cell ``(row, col)`` has its centre at ``origin + (col + 0.5, row + 0.5) *
resolution``. What this module computes, each step vectorised over the grid:

* ``frontier_mask``: unknown cells with a free 4-neighbour (explore_lite's definition);
* ``frontier_clusters``: 8-connected groups of frontier cells (``scipy.ndimage.label``), kept
  when their size, cells x resolution in metres (explore_lite's measure), is at least
  ``min_frontier_size`` = 0.75 m (explore_lite's default ``min_frontier_size``);
* ``traversable``: free cells farther than the robot radius from every occupied cell (the
  inflated free space; unknown cells are not traversable unless ``allow_unknown``, navfn's
  option), by ``distance_transform_edt``;
* ``grid_distances``: path lengths in metres from the robot's cell over the traversable
  cells, 8-connected (steps of 1 and sqrt 2 cells; a diagonal step needs both cells beside it
  traversable, so no path cuts a corner), by a numba Dijkstra with a binary heap;
  ``backend="scipy"`` runs ``scipy.sparse.csgraph.dijkstra`` on the same graph; an optional
  per-cell ``cell_cost`` (>= 1) weighs a step by the mean of its two cells' costs;
* inflation cost (costmap_2d's inflation layer, navfn's use of it; off unless
  ``inflation_weight`` > 0): a traversable cell at clearance ``d`` from the nearest occupied
  cell, with ``d < inflation_radius`` (ROS's default 0.55 m), costs ``1 + inflation_weight
  exp(-cost_scaling (d - robot_radius))`` per metre (ROS 1's ``cost_scaling_factor`` 10; a
  weight of 4 is about navfn's neutral cost 50 against 0.8 x the inscribed cost 253), so paths
  keep to the middle of doors and corridors instead of grazing the inflation band;
* ``FrontierPlanner.plan``: every reachable frontier's path length (to the traversable cell
  next to it that is nearest along the grid), its cost ``potential_scale * path - gain_scale *
  size`` with explore_lite's scales 3 and 1 (both terms in metres, as the issue asks; the
  ROS package measures distance to the frontier in a straight line), the cheapest one not
  blacklisted; its goal is that traversable cell, the path length is the grid path to it,
  and its path the cells from the robot to it. With an inflation cost, "path length" is the
  weighted length (navfn's potential), in metres where the cost is 1.
  ``None`` when no reachable frontier is left (exploration done, no exception).
  ``target="centroid"`` (explore_lite's goal point, the frontier's centroid): the goal is the
  reachable cell nearest the centroid instead, the cost uses the path to it, and a frontier is
  skipped when that goal lies within ``blacklist_radius`` of a blacklisted goal (explore_lite's
  ``goalOnBlacklist``).

A goal is blacklisted by the caller (after 30 s without progress, a planning failure, or an
arrival that does not clear the frontier: the explorer's rules, not this module's); a
frontier is skipped when any of its cells lies within ``blacklist_radius`` (explore_lite's 5
cells) of a blacklisted goal. A robot whose own cell is not traversable (inside the
inflation band by a wall) starts from the nearest traversable cell within two robot radii.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import ndimage

from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["FREE", "UNKNOWN", "OCCUPIED", "Frontier", "FrontierGoal", "FrontierPlanner", "frontier_mask",
           "frontier_clusters", "traversable", "clearance", "grid_distances"]

FREE, UNKNOWN, OCCUPIED = 0, -1, 1
_SQRT2 = math.sqrt(2.0)
TARGETS = ("nearest", "centroid")
_STEPS = np.array([(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=np.int64)


def _tri_state(grid) -> np.ndarray:
    arr = np.asarray(grid)
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError(f"grid must be a non-empty 2-D tri-state array, got shape {arr.shape}")
    if not np.isin(arr, (UNKNOWN, FREE, OCCUPIED)).all():
        raise ValueError("grid holds values other than -1 (unknown), 0 (free) and 1 (occupied)")
    return arr.astype(np.int8, copy=False)


def frontier_mask(grid) -> np.ndarray:
    """Unknown cells with at least one free 4-neighbour."""
    g = _tri_state(grid)
    free = g == FREE
    near = np.zeros_like(free)
    near[1:, :] |= free[:-1, :]
    near[:-1, :] |= free[1:, :]
    near[:, 1:] |= free[:, :-1]
    near[:, :-1] |= free[:, 1:]
    return (g == UNKNOWN) & near


class Frontier(NamedTuple):
    """One frontier: its ``cells`` (K, 2) of (row, col), ``size`` in metres (K x resolution), the
    ``centroid`` (2,) in cells."""

    cells: np.ndarray
    size: float
    centroid: np.ndarray


def frontier_clusters(grid, resolution: float, min_frontier_size: float = 0.75) -> list[Frontier]:
    """8-connected frontier groups of at least ``min_frontier_size`` metres, largest first."""
    _positive(resolution, "resolution")
    if not (isinstance(min_frontier_size, (int, float)) and min_frontier_size >= 0.0):
        raise ValueError(f"min_frontier_size={min_frontier_size!r} must be a number >= 0")
    labels, n = ndimage.label(frontier_mask(grid), structure=np.ones((3, 3), dtype=bool))
    if n == 0:
        return []
    rows, cols = np.nonzero(labels)
    lab = labels[rows, cols] - 1
    order = np.argsort(lab, kind="stable")
    counts = np.bincount(lab, minlength=n)
    splits = np.split(np.column_stack([rows, cols])[order], np.cumsum(counts)[:-1])
    out = [Frontier(cells, float(len(cells) * resolution), cells.mean(axis=0)) for cells in splits
           if len(cells) * resolution >= min_frontier_size - 1e-12]
    return sorted(out, key=lambda f: -f.size)


def traversable(grid, resolution: float, robot_radius: float, allow_unknown: bool = False) -> np.ndarray:
    """Free cells whose centre is farther than ``robot_radius`` from every occupied cell's centre.

    ``allow_unknown``: unknown cells count as free too (navfn's ``allow_unknown``, the ROS
    default under explore_lite's move_base), so a path may cross space not yet observed."""
    _positive(resolution, "resolution")
    if not (isinstance(robot_radius, (int, float)) and robot_radius >= 0.0):
        raise ValueError(f"robot_radius={robot_radius!r} must be a number >= 0")
    g = _tri_state(grid)
    return _passable(g, clearance(g, resolution), robot_radius, allow_unknown)


def _passable(g: np.ndarray, gap: np.ndarray, robot_radius: float, allow_unknown: bool) -> np.ndarray:
    open_ = g != OCCUPIED if allow_unknown else g == FREE
    return open_ & (gap > robot_radius)


def clearance(grid, resolution: float) -> np.ndarray:
    """Distance (m) from each cell's centre to the nearest occupied cell's centre (inf without any)."""
    occupied = _tri_state(grid) == OCCUPIED
    if not occupied.any():
        return np.full(occupied.shape, np.inf)
    return ndimage.distance_transform_edt(~occupied) * resolution


def grid_distances(passable, start, resolution: float, backend: str = "numba",
                   cell_cost=None) -> tuple[np.ndarray, np.ndarray]:
    """``(dist, pred)``: path length (m) from ``start`` (row, col) to every cell over the
    ``passable`` cells (``inf`` where unreachable), and each cell's predecessor as a flat
    index (-1 for the start and unreached cells). 8-connected without corner cutting.
    ``cell_cost`` (same shape, finite, >= 1): a step costs its length times the mean of its
    two cells' costs."""
    if backend not in ("numba", "scipy"):
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'scipy']")
    trav = np.ascontiguousarray(passable, dtype=bool)
    if trav.ndim != 2:
        raise ValueError(f"passable must be 2-D, got shape {trav.shape}")
    if cell_cost is None:
        cost = np.ones(trav.shape)
    else:
        cost = np.ascontiguousarray(cell_cost, dtype=np.float64)
        if cost.shape != trav.shape:
            raise ValueError(f"cell_cost has shape {cost.shape}, the grid {trav.shape}")
        if not (np.isfinite(cost).all() and cost.min() >= 1.0):
            raise ValueError(f"cell_cost must be finite and >= 1, got min {np.nanmin(cost)}, max {np.nanmax(cost)}")
    r, c = (int(v) for v in start)
    H, W = trav.shape
    if not (0 <= r < H and 0 <= c < W) or not trav[r, c]:
        raise ValueError(f"start={tuple(start)!r} is not a passable cell of the {H} x {W} grid")
    if backend == "numba" and HAVE_NUMBA:
        dist = np.empty((H, W))
        pred = np.empty((H, W), dtype=np.int64)
        _dijkstra(trav, cost, r, c, float(resolution), dist, pred)
        return dist, pred
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    src, dst, step = _edges(trav, resolution)
    weight = step * 0.5 * (cost.ravel()[src] + cost.ravel()[dst])
    graph = coo_matrix((weight, (src, dst)), shape=(H * W, H * W)).tocsr()
    dist, pred = dijkstra(graph, indices=r * W + c, return_predecessors=True)
    pred = np.where(pred < 0, -1, pred).astype(np.int64)
    return dist.reshape(H, W), pred.reshape(H, W)


def _edges(trav: np.ndarray, resolution: float):
    """The 8-connected edges between passable cells (no corner cutting), as flat indices."""
    H, W = trav.shape
    src, dst, cost = [], [], []
    idx = np.arange(H * W).reshape(H, W)
    for dr, dc in _STEPS:
        r0, r1 = max(0, -dr), H - max(0, dr)
        c0, c1 = max(0, -dc), W - max(0, dc)
        ok = trav[r0:r1, c0:c1] & trav[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        if dr and dc:
            ok &= trav[r0 + dr:r1 + dr, c0:c1] & trav[r0:r1, c0 + dc:c1 + dc]
        src.append(idx[r0:r1, c0:c1][ok])
        dst.append(idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][ok])
        cost.append(np.full(ok.sum(), (_SQRT2 if dr and dc else 1.0) * resolution))
    return np.concatenate(src), np.concatenate(dst), np.concatenate(cost)


class FrontierGoal(NamedTuple):
    """What ``FrontierPlanner.plan`` returns: the ``goal`` (x, y) in metres and its ``cell``, the
    ``path`` (P, 2) of cells from the robot's to the goal, the path ``length`` (m), the ``cost``,
    the ``frontier`` chosen, and how many frontiers were ``reachable``; ``search`` holds the
    search's ``(dist, pred)`` from the robot, so ``route`` reads other cells' paths off it."""

    goal: np.ndarray
    cell: tuple[int, int]
    path: np.ndarray
    length: float
    cost: float
    frontier: Frontier
    reachable: int
    search: tuple[np.ndarray, np.ndarray] | None = None

    def route(self, cell) -> tuple[np.ndarray, float] | None:
        """The path (P, 2) of cells from the robot to ``cell`` (row, col) and its length in the
        search that chose this goal, or None when the search did not reach ``cell``."""
        return _route(self.search, cell)


@dataclass(frozen=True)
class FrontierPlanner:
    """Nearest-frontier goal selection (module docstring); numbers are explore_lite's defaults
    except the robot radius (the issue's 0.18 m)."""

    resolution: float = 0.05
    origin: tuple[float, float] = (0.0, 0.0)
    robot_radius: float = 0.18
    potential_scale: float = 3.0
    gain_scale: float = 1.0
    min_frontier_size: float = 0.75
    blacklist_radius: float = 0.25  # 5 cells of 0.05 m
    allow_unknown: bool = False
    target: str = "nearest"
    inflation_weight: float = 0.0
    inflation_radius: float = 0.55
    cost_scaling: float = 10.0

    def __post_init__(self) -> None:
        _positive(self.resolution, "resolution")
        for name in ("robot_radius", "potential_scale", "gain_scale", "min_frontier_size", "blacklist_radius",
                     "inflation_weight", "inflation_radius", "cost_scaling"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0.0:
                raise ValueError(f"{name}={value!r} must be a number >= 0")
        if self.target not in TARGETS:
            raise ValueError(f"target={self.target!r} is not one of {list(TARGETS)}")
        if len(self.origin) != 2 or not all(math.isfinite(float(v)) for v in self.origin):
            raise ValueError(f"origin={self.origin!r} must be two finite numbers")

    def cell_of(self, xy) -> tuple[int, int]:
        """The (row, col) of a world point."""
        x, y = (float(v) for v in xy)
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"position={tuple(xy)!r} holds NaN or inf")
        return int(math.floor((y - self.origin[1]) / self.resolution)), \
            int(math.floor((x - self.origin[0]) / self.resolution))

    def world_of(self, cell) -> np.ndarray:
        """The (x, y) centre of a cell."""
        r, c = cell
        return np.array([self.origin[0] + (c + 0.5) * self.resolution, self.origin[1] + (r + 0.5) * self.resolution])

    def plan(self, grid, robot_xy, blacklist=()) -> FrontierGoal | None:
        """The cheapest reachable frontier not near a blacklisted goal, or None when none is left."""
        g = _tri_state(grid)
        searched = self._search(g, robot_xy)
        if searched is None:
            return None
        dist, pred = searched
        H, W = g.shape
        # the path length to each cell's nearest passable 8-neighbour, plus the step
        best = np.full((H, W), np.inf)
        via = np.full((H, W), -1, dtype=np.int64)
        flat = np.arange(H * W).reshape(H, W)
        for dr, dc in _STEPS:
            step = (_SQRT2 if dr and dc else 1.0) * self.resolution
            r0, r1 = max(0, -dr), H - max(0, dr)
            c0, c1 = max(0, -dc), W - max(0, dc)
            cand = dist[r0 + dr:r1 + dr, c0 + dc:c1 + dc] + step
            better = cand < best[r0:r1, c0:c1]
            best[r0:r1, c0:c1] = np.where(better, cand, best[r0:r1, c0:c1])
            via[r0:r1, c0:c1] = np.where(better, flat[r0 + dr:r1 + dr, c0 + dc:c1 + dc], via[r0:r1, c0:c1])
        black = np.array([self.cell_of(b) for b in blacklist], dtype=float).reshape(-1, 2)
        choice, reachable = None, 0
        if self.target == "centroid":
            reach_flat = np.flatnonzero(np.isfinite(dist.ravel()))
            reach_rc = np.column_stack(np.divmod(reach_flat, W)).astype(float)
        for f in frontier_clusters(g, self.resolution, self.min_frontier_size):
            d = best[f.cells[:, 0], f.cells[:, 1]]
            k = int(np.argmin(d))
            if not np.isfinite(d[k]):
                continue
            reachable += 1
            if self.target == "centroid":  # the reachable cell nearest the centroid; the blacklist tests that goal
                goal_flat = int(reach_flat[np.argmin(((reach_rc - f.centroid) ** 2).sum(axis=1))])
                near = np.array(divmod(goal_flat, W), dtype=float)[None]
            else:
                goal_flat = int(via[tuple(f.cells[k])])
                near = f.cells
            if len(black):
                gap = np.linalg.norm(near[:, None, :] - black[None, :, :], axis=-1).min() * self.resolution
                if gap <= self.blacklist_radius:
                    continue
            length = float(dist.flat[goal_flat])  # the path the robot drives, to the cell next to the frontier
            cost = self.potential_scale * length - self.gain_scale * f.size
            if choice is None or cost < choice[0]:
                choice = (cost, f, goal_flat, length)
        if choice is None:
            return None
        cost, f, goal_flat, length = choice
        cell = (goal_flat // W, goal_flat % W)
        return FrontierGoal(self.world_of(cell), cell, _walk(pred, cell), length, float(cost), f, reachable,
                            (dist, pred))

    def path_to(self, grid, robot_xy, cell) -> tuple[np.ndarray, float] | None:
        """The path (P, 2) of cells from the robot to ``cell`` (row, col) on this grid and its length
        (the same search as ``plan``), or None when ``cell`` is not reachable on it."""
        g = _tri_state(grid)
        r, c = (int(v) for v in cell)
        if not (0 <= r < g.shape[0] and 0 <= c < g.shape[1]):
            raise ValueError(f"cell={tuple(cell)!r} lies off the {g.shape[0]} x {g.shape[1]} grid")
        return _route(self._search(g, robot_xy), (r, c))

    def _search(self, g: np.ndarray, robot_xy):
        """``grid_distances`` from the robot's cell over the traversable cells with the inflation
        cost, or None when the robot has no traversable cell near it."""
        gap = clearance(g, self.resolution)
        trav = _passable(g, gap, self.robot_radius, self.allow_unknown)
        start = self._start(trav, self.cell_of(robot_xy))
        if start is None:
            return None
        return grid_distances(trav, start, self.resolution, cell_cost=self.cell_cost(gap))

    def cell_cost(self, gap) -> np.ndarray | None:
        """The inflation cost per metre of each cell from its clearance ``gap`` (module docstring);
        None when ``inflation_weight`` is 0."""
        if not self.inflation_weight:
            return None
        gap = np.asarray(gap, dtype=float)
        near = gap < self.inflation_radius
        extra = self.inflation_weight * np.exp(-self.cost_scaling * np.clip(gap - self.robot_radius, 0.0, None))
        return 1.0 + np.where(near, extra, 0.0)

    def _start(self, trav: np.ndarray, cell) -> tuple[int, int] | None:
        H, W = trav.shape
        r, c = cell
        if 0 <= r < H and 0 <= c < W and trav[r, c]:
            return r, c
        reach = int(math.ceil(2.0 * max(self.robot_radius, self.resolution) / self.resolution))
        rr, cc = np.nonzero(trav[max(0, r - reach):r + reach + 1, max(0, c - reach):c + reach + 1])
        if not len(rr):
            return None
        rr, cc = rr + max(0, r - reach), cc + max(0, c - reach)
        k = int(np.argmin((rr - r) ** 2 + (cc - c) ** 2))
        return int(rr[k]), int(cc[k])


def _route(search, cell) -> tuple[np.ndarray, float] | None:
    """(path, length) to ``cell`` in a ``(dist, pred)`` search, None when it is not reached."""
    if search is None:
        return None
    dist, pred = search
    r, c = (int(v) for v in cell)
    if not (0 <= r < dist.shape[0] and 0 <= c < dist.shape[1]) or not np.isfinite(dist[r, c]):
        return None
    return _walk(pred, (r, c)), float(dist[r, c])


def _walk(pred: np.ndarray, cell) -> np.ndarray:
    """The cells (P, 2) from the search's start to ``cell`` along the predecessors."""
    W = pred.shape[1]
    path = [tuple(cell)]
    while pred[path[-1]] >= 0:
        p = int(pred[path[-1]])
        path.append((p // W, p % W))
    return np.array(path[::-1])


def _positive(value, name: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (value > 0.0 and math.isfinite(value)):
        raise ValueError(f"{name}={value!r} must be a finite number > 0")


if HAVE_NUMBA:
    import heapq

    import numba

    @numba.njit(cache=True)
    def _dijkstra(trav, cost, sr, sc, res, dist, pred):  # pragma: no cover - compiled; tested against scipy
        H, W = trav.shape
        dist[:, :] = np.inf
        pred[:, :] = -1
        dist[sr, sc] = 0.0
        heap = [(0.0, sr * W + sc)]
        diag = np.sqrt(2.0) * res
        while len(heap):
            d, idx = heapq.heappop(heap)
            r = idx // W
            c = idx - r * W
            if d > dist[r, c]:
                continue
            for k in range(8):
                dr = _STEPS[k, 0]
                dc = _STEPS[k, 1]
                rr = r + dr
                cc = c + dc
                if rr < 0 or rr >= H or cc < 0 or cc >= W or not trav[rr, cc]:
                    continue
                if dr != 0 and dc != 0:
                    if not (trav[rr, c] and trav[r, cc]):
                        continue
                    nd = d + diag * 0.5 * (cost[r, c] + cost[rr, cc])
                else:
                    nd = d + res * 0.5 * (cost[r, c] + cost[rr, cc])
                if nd < dist[rr, cc]:
                    dist[rr, cc] = nd
                    pred[rr, cc] = idx
                    heapq.heappush(heap, (nd, rr * W + cc))

else:  # pragma: no cover - numba is a declared dependency

    def _dijkstra(*args):
        raise RuntimeError("numba is not installed")
