"""Tests of the partial-map-simulation planner (paper 003's Procedure 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.motion import integrate_pose
from navzoo.estimators.exploration import DepthWedges, PartialMapSimulation, PomdpDecision
from navzoo.estimators.exploration.pomdp import cell_entropy

LN2 = math.log(2.0)
BACKENDS = ("numba", "numpy")
RES = 0.05


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


# ----------------------------------------------------------------------------------------------
# oracles
# ----------------------------------------------------------------------------------------------

def _slab(u, v, dx, dy, rows, cols):
    """Exact ray / cell-square intersection: (t0, t1) of the ray p + t d (grid units) in every cell."""
    c = np.arange(cols)[None, :].astype(float)
    r = np.arange(rows)[:, None].astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if dx != 0.0:
            ax, bx = (c - u) / dx, (c + 1 - u) / dx
            tx0, tx1 = np.minimum(ax, bx), np.maximum(ax, bx)
        else:
            inside = (c <= u) & (u < c + 1)
            tx0, tx1 = np.where(inside, -np.inf, np.inf), np.where(inside, np.inf, -np.inf)
        if dy != 0.0:
            ay, by = (r - v) / dy, (r + 1 - v) / dy
            ty0, ty1 = np.minimum(ay, by), np.maximum(ay, by)
        else:
            inside = (r <= v) & (v < r + 1)
            ty0, ty1 = np.where(inside, -np.inf, np.inf), np.where(inside, np.inf, -np.inf)
    return np.maximum(tx0, ty0), np.minimum(tx1, ty1)


def _brute_observed(prob, poses, sensor, res=RES):
    """The cells the beams from ``poses`` observe, by an exact slab test on every cell: a cell is seen
    when the ray's part in [min_range, max_range] crosses it, up to and including the nearest
    occupied cell the ray (from its origin) crosses."""
    rows, cols = prob.shape
    occ = prob > 0.5
    seen = np.zeros(prob.shape, dtype=bool)
    rmin, rmax = sensor.min_range / res, sensor.max_range / res
    for x, y, th in poses:
        u, v = x / res, y / res
        for b in sensor.beam_angles():
            a = th + b
            t0, t1 = _slab(u, v, math.cos(a), math.sin(a), rows, cols)
            crosses = t1 > np.maximum(t0, 0.0)
            blocking = crosses & occ & (t1 > 0.0)
            t_block = t0[blocking].min() if blocking.any() else np.inf
            seen |= crosses & (t1 > rmin) & (t0 < rmax) & (t0 <= t_block)
    return seen


def _room(rows=100, cols=100):
    """A fully unknown room with a known wall band at rows/cols edges."""
    prob = np.full((rows, cols), 0.5)
    return prob


# ----------------------------------------------------------------------------------------------
# motion
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
def test_motion_is_core_arc(backend):
    planner = PartialMapSimulation(backend=backend)
    prob = np.zeros((400, 400))  # 20 m x 20 m, all known free
    start = np.array([10.0, 10.0, 0.3])
    for controls in ([[0.5, 0.0], [0.4, 1e-9], [0.7, -1.0]], [[0.3, 1.0], [0.6, -1e-9], [0.0, 0.5]],
                     [[0.7, 0.25], [0.35, -0.6], [0.5, 0.0]]):
        out = planner.rollout(prob, start, controls)
        assert not out.stopped and out.poses.shape == (31, 3)
        pose = start.copy()
        expect = [pose]
        for k in range(3):
            for _ in range(10):
                pose = integrate_pose(pose, controls[k][0], controls[k][1], 0.1)
                expect.append(pose)
        expect = np.array(expect)
        np.testing.assert_allclose(out.poses[:, :2], expect[:, :2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(_wrap(out.poses[:, 2] - expect[:, 2]), 0.0, atol=1e-12)
        np.testing.assert_array_equal(out.end_pose, out.poses[-1])


# ----------------------------------------------------------------------------------------------
# numba == numpy
# ----------------------------------------------------------------------------------------------

def _random_grid(rng, rows=90, cols=110):
    prob = np.full((rows, cols), 0.5)
    known = rng.random((rows, cols)) < 0.5
    prob[known] = rng.uniform(0.05, 0.45, known.sum())
    for _ in range(6):  # occupied blocks
        r, c = rng.integers(0, rows - 6), rng.integers(0, cols - 6)
        prob[r:r + rng.integers(1, 6), c:c + rng.integers(1, 6)] = rng.uniform(0.6, 0.99)
    prob[rng.random((rows, cols)) < 0.002] = 0.9
    return prob


def _clear_pose(rng, prob, margin=0.3):
    """A random pose with no occupied cell centre within ``margin``."""
    rows, cols = np.nonzero(prob > 0.5)
    while True:
        x, y = rng.uniform(0.5, prob.shape[1] * RES - 0.5), rng.uniform(0.5, prob.shape[0] * RES - 0.5)
        if np.hypot((cols + 0.5) * RES - x, (rows + 0.5) * RES - y).min() > margin:
            return (x, y, rng.uniform(-np.pi, np.pi))


def test_numba_equals_numpy_rollouts():
    rng = np.random.default_rng(3)
    sensor = DepthWedges(n_beams=24)
    planners = [PartialMapSimulation(sensor=sensor, backend=b) for b in BACKENDS]
    checked = 0
    for _ in range(4):
        prob = _random_grid(rng)
        for _ in range(6):
            pose = _clear_pose(rng, prob)
            controls = np.column_stack([rng.uniform(0.0, 0.7, 3), rng.uniform(-1.0, 1.0, 3)])
            n_obs = int(rng.integers(1, 24))
            a, b = (p.rollout(prob, pose, controls, n_obs) for p in planners)
            assert a.reward == b.reward
            np.testing.assert_array_equal(a.end_pose, b.end_pose)
            np.testing.assert_array_equal(a.poses, b.poses)
            np.testing.assert_array_equal(a.observed, b.observed)
            assert a.stopped == b.stopped
            checked += a.reward > 0
    assert checked > 18


def test_numba_equals_numpy_plan():
    rng = np.random.default_rng(11)
    prob = _random_grid(rng)
    prob[40:50, 40:50] = 0.1
    sensor = DepthWedges(n_beams=16)
    a, b = (PartialMapSimulation(sensor=sensor, backend=be).plan(prob, (2.2, 2.2, 0.4), np.random.default_rng(5))
            for be in BACKENDS)
    assert a.reward == b.reward
    np.testing.assert_array_equal(a.goal, b.goal)
    np.testing.assert_array_equal(a.controls, b.controls)
    np.testing.assert_array_equal(a.rewards, b.rewards)
    np.testing.assert_array_equal(a.path, b.path)


# ----------------------------------------------------------------------------------------------
# information gain
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("theta", [0.0, 0.37])
def test_gain_equals_brute_force(backend, theta):
    prob = _room()                      # 5 m x 5 m, unknown
    prob[:, 70] = 0.97                  # a known wall at x = 3.5 m
    sensor = DepthWedges(n_beams=32)
    planner = PartialMapSimulation(sensor=sensor, backend=backend)
    out = planner.rollout(prob, (1.5, 2.5, theta), [[0.3, 0.0], [0.3, 0.2], [0.3, -0.2]], n_observations=3)
    assert not out.stopped
    poses = out.poses[[10, 20, 30]]     # 3 observations at t = 1, 2, 3 s: the lattice poses
    seen = _brute_observed(prob, poses, sensor)
    np.testing.assert_array_equal(out.observed, seen)
    unknown, wall = seen & (prob == 0.5), seen & (prob == 0.97)
    assert unknown.sum() > 500 and wall.sum() > 5 and not seen[:, 71:].any()
    expect = unknown.sum() * LN2 + wall.sum() * float(cell_entropy(0.97))
    assert out.reward == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_gain_fully_unknown_is_cells_times_ln2(backend):
    prob = _room()
    sensor = DepthWedges(n_beams=20)
    out = PartialMapSimulation(sensor=sensor, backend=backend).rollout(prob, (2.0, 2.6, -0.3), [[0.0, 0.0]] * 3, 1)
    seen = _brute_observed(prob, [out.poses[-1]], sensor)
    np.testing.assert_array_equal(out.observed, seen)
    assert out.reward == pytest.approx(seen.sum() * LN2, rel=1e-12)
    # nothing inside min_range: the cells within 0.5 m - one cell diagonal of the robot are unseen
    yy, xx = np.mgrid[0:100, 0:100]
    near = np.hypot((xx + 0.5) * RES - 2.0, (yy + 0.5) * RES - 2.6) < 0.5 - RES * math.sqrt(2) / 2
    assert not out.observed[near].any()


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_cell_counts_once(backend):
    prob = _room()
    prob[30:40, 60:62] = 0.8
    planner = PartialMapSimulation(backend=backend)
    still = [[0.0, 0.0]] * 3            # the same view, over and over
    one = planner.rollout(prob, (2.0, 2.0, 0.2), still, 1)
    many = planner.rollout(prob, (2.0, 2.0, 0.2), still, 23)
    assert one.reward > 100 and many.reward == one.reward
    np.testing.assert_array_equal(one.observed, many.observed)
    # moving: the reward is the gain of the union of the views, less than the sum of the views
    moving = planner.rollout(prob, (2.0, 2.0, 0.2), [[0.5, 0.0], [0.5, 0.5], [0.5, 0.5]], 3)
    gain = np.where(prob > 0.5, cell_entropy(prob), cell_entropy(prob))
    assert moving.reward == pytest.approx(gain[moving.observed].sum(), rel=1e-12)
    views = sum(planner.rollout(prob, tuple(p), still, 1).reward for p in moving.poses[[10, 20, 30]])
    assert moving.reward < 0.8 * views


# ----------------------------------------------------------------------------------------------
# planning
# ----------------------------------------------------------------------------------------------

def _corridor():
    """10 m x 3 m: a 1.6 m corridor along x; known (walls occupied, inside free) for x < 5 m,
    unknown beyond."""
    prob = np.full((60, 200), 0.5)
    prob[:, :100] = 0.03
    prob[:14, :100] = 0.97
    prob[46:, :100] = 0.97
    return prob


def test_planner_heads_into_unknown_corridor():
    planner = PartialMapSimulation()
    start = np.array([4.0, 1.5, 0.0])
    d = planner.plan(_corridor(), start, np.random.default_rng(0))
    assert isinstance(d, PomdpDecision)
    assert not d.fallback and d.reward > 100 * LN2
    assert d.goal[0] > 4.8                                # moved ahead, to the unknown part (x > 5 m)
    assert d.controls.shape == (3, 2) and d.rewards.shape == (10,)
    assert d.n_rollouts == 50 and d.iterations == 5
    # facing the known end: every rollout sees less, so the best one turns round or sees sideways
    back = planner.plan(_corridor(), np.array([4.0, 1.5, np.pi]), np.random.default_rng(0))
    assert back.reward < d.reward


def test_planner_turns_towards_unknown():
    # west half known free, east half unknown; robot facing north (or south) with one forward sensor
    prob = np.full((160, 160), 0.5)
    prob[:, :80] = 0.02
    planner = PartialMapSimulation(sensor=DepthWedges(mount_yaws=(0.0,)))
    for theta, sign in ((np.pi / 2, -1.0), (-np.pi / 2, 1.0)):   # north: turn right (w < 0); south: left
        straight = planner.rollout(prob, (4.0, 4.0, theta), [[0.5, 0.0]] * 3).reward
        away = planner.rollout(prob, (4.0, 4.0, theta), [[0.5, -sign]] * 3).reward   # into the known half
        decisions = [planner.plan(prob, (4.0, 4.0, theta), np.random.default_rng(s)) for s in range(10)]
        assert min(d.reward for d in decisions) > max(1.5 * away, 2.0 * straight)
        assert sum(sign * d.controls[0, 1] > 0 for d in decisions) >= 8
        assert np.mean([d.goal[0] for d in decisions]) > 4.5


def _iteration_grid():
    prob = np.full((80, 80), 0.5)
    prob[30:50, 10:40] = 0.1
    prob[20:24, 50:60] = 0.9
    return prob, (1.5, 2.0, 0.2)


def _rewards_of(planner, prob, pose, U, n_obs):
    return np.array([planner.rollout(prob, pose, u, n_obs).reward for u in U])


def test_iterations_follow_the_documented_schedule():
    """Uniform draw, then the Gaussian kernel of std kernel_std * range * shrink^(i - 2), clipped, and
    4 i + 3 observations at iteration i (no resampling: ess_threshold 0)."""
    prob, pose = _iteration_grid()
    planner = PartialMapSimulation(sensor=DepthWedges(n_beams=12), iterations=3, ess_threshold=0.0, kernel_std=0.3,
                                   kernel_shrink=0.5)
    d = planner.plan(prob, pose, np.random.default_rng(4))
    rng = np.random.default_rng(4)
    lo, hi = np.array([0.3, -1.0]), np.array([0.7, 1.0])
    U = [rng.uniform(lo, hi, size=(10, 3, 2))]
    for i in (2, 3):
        std = 0.3 * (hi - lo) * 0.5 ** (i - 2)
        U.append(np.clip(U[-1] + rng.normal(size=(10, 3, 2)) * std, lo, hi))
    rewards = [_rewards_of(planner, prob, pose, u, 4 * i + 3) for i, u in enumerate(U, start=1)]
    np.testing.assert_array_equal(d.rewards, rewards[2])
    assert d.resampled == 0
    best = max((r.max(), i) for i, r in enumerate(rewards))
    assert d.reward == best[0] and d.reward >= d.rewards.max()
    k = int(np.argmax(rewards[best[1]]))
    np.testing.assert_array_equal(d.controls, U[best[1]][k])
    np.testing.assert_array_equal(d.goal, planner.rollout(prob, pose, d.controls, 4 * best[1] + 7).end_pose)


class _SevenObservations(PartialMapSimulation):
    @staticmethod
    def observations_at(iteration: int) -> int:
        return 7


def test_best_sequence_is_kept_over_all_iterations():
    prob, pose = _iteration_grid()
    planner = _SevenObservations(sensor=DepthWedges(n_beams=12), iterations=3, ess_threshold=0.0, kernel_std=1.0)
    lo, hi = np.array([0.3, -1.0]), np.array([0.7, 1.0])
    earlier = 0
    for seed in range(6):
        d = planner.plan(prob, pose, np.random.default_rng(seed))
        rng = np.random.default_rng(seed)
        U = [rng.uniform(lo, hi, size=(10, 3, 2))]
        for i in (2, 3):
            std = 1.0 * (hi - lo) * 0.5 ** (i - 2)
            U.append(np.clip(U[-1] + rng.normal(size=(10, 3, 2)) * std, lo, hi))
        best = [_rewards_of(planner, prob, pose, u, 7).max() for u in U]
        assert d.reward == max(best)
        earlier += best[2] < max(best)
    assert earlier >= 1                                   # some best sequence came from an earlier iteration


def test_systematic_resampling_keeps_copies_in_proportion():
    prob, pose = _iteration_grid()
    planner = PartialMapSimulation(sensor=DepthWedges(n_beams=12), iterations=2, ess_threshold=1.0, kernel_std=0.0,
                                   n_sequences=20)
    d = planner.plan(prob, pose, np.random.default_rng(9))
    U = np.random.default_rng(9).uniform([0.3, -1.0], [0.7, 1.0], size=(20, 3, 2))
    w = _rewards_of(planner, prob, pose, U, 7)
    w = w / w.sum()
    assert 1.0 / np.sum(w * w) < 20 and d.resampled == 1
    later = _rewards_of(planner, prob, pose, U, 11)        # the same sequences at iteration 2's 11 observations
    copies = np.array([np.sum(d.rewards == r) for r in later])
    assert copies.sum() == 20
    assert np.all(np.abs(copies - 20 * w) < 1.0)          # systematic: floor or ceil of N w


@pytest.mark.parametrize("backend", BACKENDS)
def test_rollout_stops_before_known_wall(backend):
    prob = np.zeros((60, 100))          # 5 m x 3 m known free
    prob[:, 60:62] = 0.97               # a wall from x = 3.0 m
    planner = PartialMapSimulation(backend=backend)
    out = planner.rollout(prob, (1.5, 1.5, 0.0), [[0.7, 0.0]] * 3)
    assert out.stopped
    x = out.end_pose[0]
    assert x + 0.18 < 3.0 <= x + 0.07 + 0.18 + 1e-9     # last free pose clear; the next step touches
    assert len(out.poses) < 31 and np.all(np.diff(out.poses[:, 0]) > 0)
    assert not out.observed[:, 62:].any()                # the wall stops the rays
    # the planner's goal is the end of a collision-free rollout too
    d = PartialMapSimulation(w_range=(0.0, 0.0), backend=backend, sensor=DepthWedges(n_beams=8)).plan(
        prob, (1.5, 1.5, 0.0), 0)
    assert d.goal[0] + 0.18 < 3.0 and len(d.path) < 31


def test_rollout_stops_at_grid_edge():
    prob = np.zeros((60, 60))
    out = PartialMapSimulation().rollout(prob, (2.5, 1.5, 0.0), [[0.7, 0.0]] * 3)
    assert out.stopped and out.end_pose[0] + 0.18 <= 3.0 < out.end_pose[0] + 0.07 + 0.18


def test_fallback_on_known_map_and_determinism():
    prob = np.zeros((100, 100))
    prob[:, :3] = prob[:, -3:] = prob[:3, :] = prob[-3:, :] = 1.0
    planner = PartialMapSimulation()
    d = planner.plan(prob, (2.5, 2.5, 0.0), 0)
    assert d.fallback and d.reward == 0.0
    assert planner.min_reward == pytest.approx(30 * LN2)
    # a clamped map (OctoMap's 0.12 / 0.97): known cells pay nothing with observed_p at the clamps
    clamped = np.where(prob > 0.5, 0.97, 0.12)
    assert not planner.plan(clamped, (2.5, 2.5, 0.0), 0).fallback   # E(0.12) = 0.37 nats a cell
    at_clamps = PartialMapSimulation(observed_p=(0.12, 0.97))
    assert at_clamps.plan(clamped, (2.5, 2.5, 0.0), 0).fallback
    assert at_clamps.min_reward == pytest.approx(30 * (LN2 - float(cell_entropy(0.12))))
    # unknown space: no fallback; same seed, same decision; another seed, another one
    prob[40:60, 40:60] = 0.5
    a, b, c = (planner.plan(prob, (2.5, 2.5, 0.0), np.random.default_rng(s)) for s in (7, 7, 8))
    assert not a.fallback
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a.controls, c.controls)


# ----------------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------------

def test_bad_input_raises():
    planner = PartialMapSimulation()
    prob = np.full((50, 50), 0.5)
    with pytest.raises(ValueError, match="pose"):
        planner.plan(prob, (np.nan, 1.0, 0.0), 0)
    with pytest.raises(ValueError, match="pose"):
        planner.plan(prob, (1.0, 1.0), 0)
    with pytest.raises(ValueError, match="outside"):
        planner.plan(prob, (10.0, 1.0, 0.0), 0)
    bad = prob.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        planner.plan(bad, (1.0, 1.0, 0.0), 0)
    with pytest.raises(ValueError, match="shape"):
        planner.plan(np.full(50, 0.5), (1.0, 1.0, 0.0), 0)
    with pytest.raises(ValueError, match="dtype"):
        planner.plan(np.full((5, 5), "a"), (0.1, 0.1, 0.0), 0)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        planner.plan(prob * 3, (1.0, 1.0, 0.0), 0)
    with pytest.raises(ValueError, match="controls"):
        planner.rollout(prob, (1.0, 1.0, 0.0), [[0.5, np.nan]] * 3)


@pytest.mark.parametrize("kwargs, name", [
    ({"resolution": 0.0}, "resolution"), ({"n_sequences": 0}, "n_sequences"), ({"horizon": 1.5}, "horizon"),
    ({"iterations": 0}, "iterations"), ({"v_range": (0.7, 0.3)}, "v_range"), ({"w_range": (-1.0, np.nan)}, "w_range"),
    ({"ess_threshold": 1.5}, "ess_threshold"), ({"kernel_shrink": 0.0}, "kernel_shrink"),
    ({"kernel_std": -0.1}, "kernel_std"), ({"sim_dt": 0.3}, "sim_dt"), ({"epoch": -1.0}, "epoch"),
    ({"robot_radius": -0.1}, "robot_radius"), ({"min_reward_cells": np.inf}, "min_reward_cells"),
    ({"backend": "cuda"}, "backend"), ({"origin": (0.0, np.nan)}, "origin"), ({"sensor": "kinect"}, "sensor"),
    ({"observed_p": (0.6, 1.0)}, "observed_p"),
])
def test_bad_config_raises(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PartialMapSimulation(**kwargs)


@pytest.mark.parametrize("kwargs, name", [
    ({"fov": 0.0}, "fov"), ({"n_beams": 0}, "n_beams"), ({"min_range": 5.0}, "min_range"),
    ({"max_range": -1.0}, "max_range"), ({"mount_yaws": ()}, "mount_yaws"),
    ({"mount_yaws": (0.0, np.inf)}, "mount_yaws"),
])
def test_bad_sensor_raises(kwargs, name):
    with pytest.raises(ValueError, match=name):
        DepthWedges(**kwargs)


def test_sensor_beams():
    s = DepthWedges()
    a = s.beam_angles()
    assert a.shape == (128,)
    np.testing.assert_allclose(a[0], -math.radians(57) / 2 * (63 / 64))
    np.testing.assert_allclose(a[64:].mean(), -math.pi / 2)
    assert PartialMapSimulation.observations_at(1) == 7 and PartialMapSimulation.observations_at(5) == 23
