"""Frontier search (``navzoo.estimators.exploration.frontier``) on hand-made grids, and its
Dijkstra against scipy's on the same graph."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.estimators.exploration import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    FrontierPlanner,
    clearance,
    frontier_clusters,
    frontier_mask,
    grid_distances,
    traversable,
)

U, F, X = UNKNOWN, FREE, OCCUPIED  # X: occupied


def test_frontier_mask_is_unknown_with_a_free_4_neighbour():
    g = np.array([[U, U, U, U],
                  [U, F, F, U],
                  [U, F, X, U],
                  [U, U, U, U]])
    expected = np.array([[0, 1, 1, 0],
                         [1, 0, 0, 1],
                         [1, 0, 0, 0],  # (2, 3) touches only the occupied cell and a diagonal free one
                         [0, 1, 0, 0]], dtype=bool)
    np.testing.assert_array_equal(frontier_mask(g), expected)


def test_clusters_are_8_connected_sized_in_metres_and_filtered():
    g = np.full((10, 10), U)
    g[1:4, 1:4] = F  # a free square: its ring of frontier cells is one 8-connected cluster
    g[8, 8] = F  # a lone free cell: a 4-cell ring that the size filter keeps or drops
    clusters = frontier_clusters(g, 0.1, min_frontier_size=0.0)
    assert [len(c.cells) for c in clusters] == [12, 4]
    assert clusters[0].size == pytest.approx(1.2) and clusters[1].size == pytest.approx(0.4)
    np.testing.assert_allclose(clusters[0].centroid, [2.0, 2.0])
    assert [len(c.cells) for c in frontier_clusters(g, 0.1, min_frontier_size=0.75)] == [12]


def test_traversable_keeps_clear_of_walls_by_the_radius():
    g = np.zeros((11, 11), dtype=int)
    g[:, 0] = X
    trav = traversable(g, 0.1, 0.25)
    assert not trav[:, :3].any() and trav[:, 3:].all()  # centres 0.1, 0.2 m from the wall are too close
    assert traversable(np.full((3, 3), F), 0.1, 5.0).all()  # no occupied cell at all


def _random_passable(rng, shape=(30, 40), p=0.75):
    return rng.random(shape) < p


def _walk_back(dist, pred, res, cost=None):
    """From the farthest reached cell back along ``pred``: (that cell, the summed step lengths, each
    times the mean of its two cells' ``cost`` when given, the cell the walk ends at)."""
    W = dist.shape[1]
    far = tuple(np.unravel_index(np.argmax(np.where(np.isfinite(dist), dist, -1)), dist.shape))
    total, cell = 0.0, far
    while pred[cell] >= 0:
        prev = divmod(int(pred[cell]), W)
        weight = 1.0 if cost is None else 0.5 * (cost[cell] + cost[prev])
        total += res * math.hypot(cell[0] - prev[0], cell[1] - prev[1]) * weight
        cell = prev
    return far, total, cell


@pytest.mark.parametrize("seed", range(6))
def test_numba_dijkstra_equals_scipy_on_the_same_graph(seed):
    rng = np.random.default_rng(seed)
    trav = _random_passable(rng)
    start = tuple(np.argwhere(trav)[rng.integers(trav.sum())])
    a, pa = grid_distances(trav, start, 0.05)
    b, _ = grid_distances(trav, start, 0.05, backend="scipy")
    np.testing.assert_array_equal(np.isfinite(a), np.isfinite(b))
    np.testing.assert_allclose(a[np.isfinite(a)], b[np.isfinite(b)], rtol=1e-12)
    # the predecessors make paths of the stated length
    far, length, first = _walk_back(a, pa, 0.05)
    assert first == start and length == pytest.approx(a[far])


@pytest.mark.parametrize("seed", range(3))
def test_weighted_dijkstra_equals_scipy_and_a_uniform_cost_scales_lengths(seed):
    rng = np.random.default_rng(100 + seed)
    trav = _random_passable(rng)
    start = tuple(np.argwhere(trav)[rng.integers(trav.sum())])
    cost = 1.0 + 3.0 * rng.random(trav.shape)
    a, pa = grid_distances(trav, start, 0.05, cell_cost=cost)
    b, _ = grid_distances(trav, start, 0.05, backend="scipy", cell_cost=cost)
    np.testing.assert_allclose(a[np.isfinite(a)], b[np.isfinite(b)], rtol=1e-12)
    # each step costs its length times the mean of its two cells' costs
    far, total, first = _walk_back(a, pa, 0.05, cost)
    assert first == start and total == pytest.approx(a[far])
    plain, _ = grid_distances(trav, start, 0.05)
    doubled, _ = grid_distances(trav, start, 0.05, cell_cost=np.full(trav.shape, 2.0))
    np.testing.assert_allclose(doubled[np.isfinite(plain)], 2.0 * plain[np.isfinite(plain)], rtol=1e-12)


def test_grid_distances_rejects_a_bad_cell_cost():
    trav = np.ones((3, 3), dtype=bool)
    with pytest.raises(ValueError, match="cell_cost has shape \\(2, 2\\)"):
        grid_distances(trav, (0, 0), 0.1, cell_cost=np.ones((2, 2)))
    with pytest.raises(ValueError, match="min 0.5"):
        grid_distances(trav, (0, 0), 0.1, cell_cost=np.full((3, 3), 0.5))


def _door_wall():
    """A free 3 m x 3 m room (0.05 m cells) split by a wall along row 30 with a 0.8 m door at
    cols 30-45 (x 1.5-2.3 m)."""
    g = np.full((61, 61), F)
    g[[0, -1], :] = X
    g[:, [0, -1]] = X
    g[30, :] = X
    g[30, 30:46] = F
    return g


def test_inflation_cost_keeps_the_path_to_the_middle_of_a_door():
    g = _door_wall()
    start, goal = (10, 8), (50, 20)  # below left, above left: the shortest path hugs the left jamb
    plain = FrontierPlanner(resolution=0.05, robot_radius=0.28)
    weighted = FrontierPlanner(resolution=0.05, robot_radius=0.28, inflation_weight=4.0)
    centre = 37.5  # the door's middle column
    for planner in (plain, weighted):
        path, length = planner.path_to(g, planner.world_of(start), goal)
        assert tuple(path[0]) == start and tuple(path[-1]) == goal
        assert length >= 0.05 * math.hypot(40, 15)
    crossing = lambda planner: planner.path_to(g, planner.world_of(start), goal)[0]  # noqa: E731
    col_plain = crossing(plain)[crossing(plain)[:, 0] == 30, 1]
    col_weighted = crossing(weighted)[crossing(weighted)[:, 0] == 30, 1]
    assert abs(col_weighted.mean() - centre) < 1.0 < abs(col_plain.mean() - centre)
    # the cost per metre: 1 beyond the inflation radius, 1 + weight at the inscribed radius
    gap = clearance(g, 0.05)
    cost = weighted.cell_cost(gap)
    assert cost[gap >= 0.55].min() == cost[gap >= 0.55].max() == 1.0
    assert weighted.cell_cost(np.array([0.28]))[0] == pytest.approx(5.0)
    assert weighted.cell_cost(np.array([0.38]))[0] == pytest.approx(1.0 + 4.0 * math.exp(-1.0))
    assert plain.cell_cost(gap) is None


def test_path_to_matches_the_plan_and_refuses_what_it_cannot_reach():
    p = FrontierPlanner(resolution=0.1, robot_radius=0.1, min_frontier_size=0.2)
    g = _corridor()
    robot = p.world_of((10, 10))
    plan = p.plan(g, robot)
    path, length = p.path_to(g, robot, plan.cell)
    np.testing.assert_array_equal(path, plan.path)
    assert length == pytest.approx(plan.length)
    far = p.plan(g, robot, blacklist=[plan.goal])  # the other end: its route in the first plan's search
    via_plan, via_search = plan.route(far.cell), p.path_to(g, robot, far.cell)
    np.testing.assert_array_equal(via_plan[0], via_search[0])
    assert via_plan[1] == via_search[1]
    assert plan.route((0, 0)) is None and plan.route((50, 0)) is None
    assert p.path_to(g, robot, (0, 0)) is None  # unknown and cut off by the corridor's walls
    with pytest.raises(ValueError, match="cell=\\(50, 0\\)"):
        p.path_to(g, robot, (50, 0))


def test_dijkstra_steps_and_no_corner_cutting():
    trav = np.ones((5, 5), dtype=bool)
    d, _ = grid_distances(trav, (0, 0), 1.0)
    assert d[4, 4] == pytest.approx(4 * math.sqrt(2)) and d[0, 4] == 4.0
    assert d[2, 4] == pytest.approx(2 + 2 * math.sqrt(2))
    trav = np.array([[1, 0], [0, 1]], dtype=bool)  # two cells touching only at a corner
    d, _ = grid_distances(trav, (0, 0), 1.0)
    assert np.isinf(d[1, 1])


def test_grid_distances_rejects_a_bad_start_and_backend():
    trav = np.ones((3, 3), dtype=bool)
    trav[1, 1] = False
    with pytest.raises(ValueError, match="start=\\(1, 1\\)"):
        grid_distances(trav, (1, 1), 0.1)
    with pytest.raises(ValueError, match="start=\\(5, 0\\)"):
        grid_distances(trav, (5, 0), 0.1)
    with pytest.raises(ValueError, match="backend='astar'"):
        grid_distances(trav, (0, 0), 0.1, backend="astar")


def _corridor():
    """A free corridor along row 10 (cols 2-37) of a 21 x 40 grid walled above and below, open
    (unknown) at both ends; resolution 0.1 m."""
    g = np.full((21, 40), U)
    g[8:13, 2:38] = F
    g[7, 2:38] = X
    g[13, 2:38] = X
    return g


def test_planner_goes_to_the_nearer_end_then_the_other_when_blacklisted():
    p = FrontierPlanner(resolution=0.1, robot_radius=0.1, min_frontier_size=0.2)
    g = _corridor()
    near = p.plan(g, p.world_of((10, 10)))  # robot nearer the left end (col 2)
    assert near.cell[1] <= 3 and near.reachable == 2
    assert tuple(near.path[0]) == (10, 10) and tuple(near.path[-1]) == near.cell
    steps = np.abs(np.diff(near.path, axis=0)).max(axis=1)
    assert (steps == 1).all()  # a connected 8-neighbour path
    assert near.cost == pytest.approx(3.0 * near.length - 1.0 * near.frontier.size)
    far = p.plan(g, p.world_of((10, 10)), blacklist=[near.goal])
    assert far.cell[1] >= 36


def test_gain_beats_distance_when_the_frontier_is_much_larger():
    g = np.full((41, 41), U)
    g[5:36, 5:36] = F
    g[4, 5:36] = X  # walls above, below and left; the right side (31 cells, 3.1 m) is open
    g[36, 5:36] = X
    g[5:36, 4] = X
    g[4, 26:28] = U  # and a 2-cell gap (0.2 m) in the top wall, 0.3 m from the robot
    robot = (8, 26)
    p = FrontierPlanner(resolution=0.1, robot_radius=0.05, min_frontier_size=0.1)
    best = p.plan(g, p.world_of(robot))
    # gap: 3 x 0.3 - 0.2 = 0.7; right side: 3 x 0.9 - 3.1 = -0.4
    assert best.frontier.size == pytest.approx(3.1) and best.length == pytest.approx(0.9)
    assert best.cost == pytest.approx(-0.4)
    nearest = FrontierPlanner(resolution=0.1, robot_radius=0.05, min_frontier_size=0.1, gain_scale=0.0)
    near = nearest.plan(g, p.world_of(robot))
    assert near.frontier.size == pytest.approx(0.2) and near.length == pytest.approx(0.3)


def test_no_reachable_frontier_means_done():
    p = FrontierPlanner(resolution=0.1, robot_radius=0.05, min_frontier_size=0.1)
    g = np.full((10, 10), X)
    g[2:8, 2:8] = F  # a sealed room
    assert p.plan(g, p.world_of((4, 4))) is None
    g2 = g.copy()
    g2[0, 0] = F  # an unknown pocket outside the room: its frontier is unreachable
    g2[0, 1] = U
    assert p.plan(g2, p.world_of((4, 4))) is None


def test_a_robot_inside_the_inflation_band_starts_from_the_nearest_traversable_cell():
    p = FrontierPlanner(resolution=0.1, robot_radius=0.15, min_frontier_size=0.1)
    g = _corridor()
    goal = p.plan(g, p.world_of((8, 10)))  # one cell from the wall: not traversable itself
    assert goal is not None and tuple(goal.path[0]) != (8, 10)
    assert traversable(g, 0.1, 0.15)[tuple(goal.path[0])]


@pytest.mark.parametrize("kwargs, name", [
    (dict(resolution=0.0), "resolution=0.0"),
    (dict(robot_radius=-1.0), "robot_radius=-1.0"),
    (dict(potential_scale=float("nan")), "potential_scale=nan"),
    (dict(origin=(0.0, float("inf"))), "origin"),
])
def test_bad_planner_settings_raise_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        FrontierPlanner(**kwargs)


def test_bad_grids_and_poses_raise():
    p = FrontierPlanner()
    with pytest.raises(ValueError, match="other than -1"):
        p.plan(np.full((3, 3), 2), (0.0, 0.0))
    with pytest.raises(ValueError, match="2-D"):
        frontier_mask(np.zeros(4))
    with pytest.raises(ValueError, match="NaN"):
        p.plan(np.zeros((3, 3)), (float("nan"), 0.0))
