"""Obstacle tracking on synthetic scans of known motion."""

from __future__ import annotations

import numpy as np
import pytest

from navzoo.core.raycast import cast_rays_numpy
from navzoo.envs.nav2d.lidar import beam_offsets
from navzoo.estimators.tracking.clustering import cluster_scan
from navzoo.estimators.tracking.laser_tracker import LaserObstacleTracker
from navzoo.estimators.tracking.tracker import MultiObstacleTracker, relative_states

OFFSETS = beam_offsets(180)
WALLS = np.array([[[-10, -10, 10, -10], [10, -10, 10, 10], [10, 10, -10, 10], [-10, 10, -10, -10]]], float)


def scan(discs, pose=(0.0, 0.0, 0.0), walls=True, noise=0.0, rng=None):
    segs = WALLS if walls else np.zeros((1, 0, 4))
    discs = np.asarray(discs, float).reshape(1, -1, 3)
    r = cast_rays_numpy(np.array([pose[:2]]), np.array([pose[2]]), OFFSETS, discs, segs, 3.5)[0]
    if noise:
        r = np.where(r < 3.5, np.clip(r + noise * rng.standard_normal(r.shape), 0, 3.5), r)
    return r


def test_clusters_find_discs_and_reject_walls():
    ranges = scan([[2.0, 0.0, 0.3], [0.0, -1.5, 0.25]], walls=False)
    c = cluster_scan(ranges, OFFSETS, 3.5)
    assert len(c.centres) == 2 and not c.static.any()
    order = np.argsort(c.centres[:, 0])
    np.testing.assert_allclose(c.centres[order], [[0.0, -1.5], [2.0, 0.0]], atol=0.06)
    near_wall = scan([], pose=(9.0, 0.0, 0.0))  # a wall 1 m ahead is long: static structure
    w = cluster_scan(near_wall, OFFSETS, 3.5)
    assert w.static.all() and len(w.movable.centres) == 0
    assert len(cluster_scan(np.full(180, 3.5), OFFSETS, 3.5).centres) == 0
    with pytest.raises(ValueError, match="NaN"):
        cluster_scan(np.full(180, np.nan), OFFSETS, 3.5)


def test_cluster_wrapping_across_the_first_beam():
    c = cluster_scan(scan([[-2.0, 0.0, 0.3]], walls=False), OFFSETS, 3.5)  # right behind: beams 0 and 179
    assert len(c.centres) == 1 and c.centres[0] == pytest.approx([-2.0, 0.0], abs=0.06)


def run(tracker, trajectories, dt=0.1, drop=(), noise=0.0):
    rng = np.random.default_rng(0)
    history = []
    for k, discs in enumerate(trajectories):
        ranges = scan(discs, walls=False, noise=noise, rng=rng)
        if k in drop:
            ranges = np.full_like(ranges, 3.5)  # a missed frame
        history.append(tracker.step(ranges, (0.0, 0.0, 0.0)))
    return history


def test_velocity_error_on_known_motion_is_bounded():
    dt, v = 0.1, np.array([0.6, -0.3])
    traj = [[[*(np.array([1.0, 1.0]) + v * dt * k), 0.3]] for k in range(40)]
    tracks = run(LaserObstacleTracker(OFFSETS, 3.5, dt), traj, noise=0.01)[-1]
    assert len(tracks.ids) == 1
    assert np.linalg.norm(tracks.velocities[0] - v) < 0.06  # m/s, after 4 s of tracking with 1 cm noise (0.027 seen)
    assert np.linalg.norm(tracks.positions[0] - traj[-1][0][:2]) < 0.06


@pytest.mark.parametrize("lane_gap, radius", [(0.9, 0.25), (0.5, 0.15)])
def test_identities_survive_a_crossing_and_a_missed_frame(lane_gap, radius):
    # at 0.5 m the other obstacle's detection lies inside the 0.6 m gate at the crossing, so the
    # assignment (not the gate) must keep the identities
    dt = 0.1
    a0, va = np.array([-1.5, 1.0]), np.array([1.0, 0.0])
    b0, vb = np.array([1.5, 1.0 + lane_gap]), np.array([-1.0, 0.0])
    traj = [[[*(a0 + va * dt * k), radius], [*(b0 + vb * dt * k), radius]] for k in range(30)]
    hist = run(LaserObstacleTracker(OFFSETS, 3.5, dt), traj, drop=(12,))
    first, last = hist[5], hist[-1]
    assert len(first.ids) == 2 and len(last.ids) == 2
    id_a = first.ids[np.argmin(first.positions[:, 1])]  # a travels along y = 1.0, b along y = 1 + lane_gap
    assert last.ids[np.argmin(last.positions[:, 1])] == id_a
    assert set(last.ids) == set(first.ids)  # no track was lost or re-born at the crossing or the miss
    np.testing.assert_allclose(last.velocities[np.argmin(last.positions[:, 1])], va, atol=0.15)


def test_tracks_die_after_missing_frames_and_bad_input_raises():
    t = MultiObstacleTracker(0.1, max_misses=2)
    for _ in range(3):
        t.update([[1.0, 1.0]])
    assert len(t.confirmed().ids) == 1
    for _ in range(3):
        t.update(np.zeros((0, 2)))
    assert len(t.confirmed().ids) == 0
    with pytest.raises(ValueError, match="NaN"):
        t.update([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="dt"):
        MultiObstacleTracker(0.0)


def test_relative_states_rotate_into_the_robot_frame():
    rel_p, rel_v = relative_states(np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]]), (1.0, 1.0, np.pi / 2),
                                   np.array([0.0, 0.5]))
    np.testing.assert_allclose(rel_p, [[1.0, 0.0]], atol=1e-12)  # straight ahead of a robot facing +y
    np.testing.assert_allclose(rel_v, [[0.5, 0.0]], atol=1e-12)


def test_numba_clustering_matches_numpy_reference():
    from navzoo.estimators.tracking.clustering import cluster_scan_numpy

    rng = np.random.default_rng(3)
    for _ in range(20):
        discs = np.concatenate([rng.uniform(-3, 3, (6, 2)), rng.uniform(0.15, 0.4, (6, 1))], 1)
        pose = (rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-np.pi, np.pi))
        ranges = scan(discs + np.array([pose[0], pose[1], 0.0]), pose=pose, noise=0.01, rng=rng)
        a, b = cluster_scan(ranges, OFFSETS, 3.5), cluster_scan_numpy(ranges, OFFSETS, 3.5)
        np.testing.assert_array_equal(a.sizes, b.sizes)
        np.testing.assert_array_equal(a.static, b.static)
        np.testing.assert_allclose(a.centres, b.centres, atol=1e-9)
        np.testing.assert_allclose(a.radii, b.radii, atol=1e-9)


def test_relative_states_batched_equals_per_robot():
    rng = np.random.default_rng(5)
    pos, vel = rng.normal(size=(3, 4, 2)), rng.normal(size=(3, 4, 2))
    poses, speeds = rng.normal(size=(3, 3)), rng.normal(size=(3, 2))
    bp, bv = relative_states(pos, vel, poses, speeds)
    for i in range(3):
        p, v = relative_states(pos[i], vel[i], poses[i], speeds[i])
        np.testing.assert_allclose(bp[i], p, atol=1e-12)
        np.testing.assert_allclose(bv[i], v, atol=1e-12)
