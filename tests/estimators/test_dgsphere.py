"""DGSphere (spec/attitude.md, LiDAR gravity): gravity from wall normals of synthetic LiDAR scans."""

from __future__ import annotations

import math

import numpy as np
import pytest

from navzoo.core.rotations import euler_to_matrix, gravity_from_attitude
from navzoo.estimators.attitude.dgsphere import (
    DGSphere,
    DGSphereParams,
    cluster_directions,
    depth_gaussian_points,
    estimate_normals,
)

# --------------------------------------------------------------------------- synthetic scans

GROUND = (np.array([0.0, 0.0, 1.0]), 0.0)


def wall(azimuth_deg, distance):
    """Vertical wall at ``distance`` m in world direction ``azimuth_deg`` (inward normal)."""
    a = math.radians(azimuth_deg)
    return np.array([-math.cos(a), -math.sin(a), 0.0]), -float(distance)


def room(azimuths, distances, yaw0=0.0):
    return [GROUND] + [wall(a + yaw0, d) for a, d in zip(azimuths, distances)]


PENTAGON = room([0, 72, 144, 216, 288], [12, 9, 15, 10, 13], yaw0=7.0)  # 5 wall directions
RECTANGLE = room([0, 90, 180, 270], [10, 7, 12, 8], yaw0=-20.0)  # 2 axes (4 walls)


def scan(planes, roll_deg=0.0, pitch_deg=0.0, yaw_deg=0.0, height=2.5, channels=32, n_az=625, noise=0.01,
         max_range=60.0, seed=0):
    """Multi-channel LiDAR (+10/-30 deg vertical FOV) ray-cast analytically against ``planes``.

    ``planes``: (inward unit normal n, offset c) with the free space {x : n.x >= c}, sensor at
    (0, 0, height) in the world. Returns the (N, 3) points in the body frame (sensor origin)
    with Gaussian range noise; rays that hit nothing within ``max_range`` are dropped.
    """
    rng = np.random.default_rng(seed)
    el = np.radians(np.linspace(-30.0, 10.0, channels))
    az = np.linspace(-np.pi, np.pi, n_az, endpoint=False)
    e, a = np.meshgrid(el, az, indexing="ij")
    d_b = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1).reshape(-1, 3)
    rot = euler_to_matrix(math.radians(roll_deg), math.radians(pitch_deg), math.radians(yaw_deg))
    d_w = d_b @ rot.T
    origin = np.array([0.0, 0.0, height])
    t = np.full(len(d_b), np.inf)
    for n, c in planes:  # a few planes
        den = d_w @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = (c - n @ origin) / den
        t = np.minimum(t, np.where((den < 0) & (tt > 0), tt, np.inf))
    hit = t <= max_range
    rngs = t[hit] + rng.normal(0.0, noise, hit.sum())
    return d_b[hit] * rngs[:, None]


def true_gravity(roll_deg, pitch_deg):
    return gravity_from_attitude(math.radians(roll_deg), math.radians(pitch_deg))


def tilted(g, angle_deg, seed=0):
    """``g`` rotated by ``angle_deg`` about a random axis orthogonal to it."""
    rng = np.random.default_rng(seed)
    axis = np.cross(g, rng.normal(size=3))
    axis /= np.linalg.norm(axis)
    a = math.radians(angle_deg)
    return g * math.cos(a) + np.cross(axis, g) * math.sin(a)


def angle_deg(u, v):
    u, v = np.asarray(u, float), np.asarray(v, float)
    c = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
    return math.degrees(math.acos(float(np.clip(c, -1.0, 1.0))))


def body_normal(n_w, roll_deg, pitch_deg, yaw_deg):
    rot = euler_to_matrix(math.radians(roll_deg), math.radians(pitch_deg), math.radians(yaw_deg))
    return rot.T @ n_w


# --------------------------------------------------------------------------- tests


@pytest.mark.parametrize(
    "planes,roll,pitch,yaw,n_dirs",
    [
        (PENTAGON, 0.0, 0.0, 0.0, 5),
        (RECTANGLE, 0.0, 0.0, 33.0, 2),
        (PENTAGON, 30.0, 0.0, 40.0, 5),
        (PENTAGON, 0.0, -30.0, -75.0, 5),
        (PENTAGON, -22.0, 28.0, 130.0, 5),
        (RECTANGLE, 17.0, -12.0, 10.0, 2),
        (RECTANGLE, -30.0, 30.0, 200.0, 2),
    ],
)
def test_recovers_gravity_with_walls(planes, roll, pitch, yaw, n_dirs):
    pts = scan(planes, roll, pitch, yaw, seed=abs(int(roll * 7 + pitch)))
    g_true = true_gravity(roll, pitch)
    g_prior = tilted(g_true, 10.0, seed=abs(int(yaw)))
    assert angle_deg(g_prior, g_true) == pytest.approx(10.0)
    res = DGSphere().estimate(pts, g_prior)
    assert res.status == "ok"
    # at most one cluster per wall axis (opposite walls merge by sign); a strongly tilted sensor
    # may not see the walls on its lowered side
    assert 2 <= res.n_clusters <= n_dirs
    if roll == pitch == 0.0:
        assert res.n_clusters == n_dirs
    assert res.gravity.shape == (3,)
    assert np.linalg.norm(res.gravity) == pytest.approx(1.0)
    assert angle_deg(res.gravity, g_true) < 1.0
    # every wall direction is horizontal (the ground never forms a cluster)
    assert np.all(np.abs(res.cluster_directions @ g_true) < math.sin(math.radians(2.0)))


def test_one_wall_projects_prior():
    roll, pitch, yaw = 12.0, -8.0, 25.0
    n_w, _ = wall(30.0, 8.0)
    pts = scan([GROUND, (n_w, -8.0)], roll, pitch, yaw)
    g_true = true_gravity(roll, pitch)
    g_prior = tilted(g_true, 10.0, seed=3)
    res = DGSphere().estimate(pts, g_prior)
    assert res.status == "one_cluster"
    assert res.n_clusters == 1
    n_b = body_normal(n_w, roll, pitch, yaw)
    assert angle_deg(res.cluster_directions[0], n_b) < 1.0 or angle_deg(res.cluster_directions[0], -n_b) < 1.0
    assert abs(res.gravity @ n_b) < math.sin(math.radians(1.0))  # orthogonal to the wall normal
    proj = g_prior - (g_prior @ n_b) * n_b
    assert angle_deg(res.gravity, proj) < 1.0  # the prior projected onto the wall plane
    # with one wall there is no information along the wall: the estimate is not the truth
    assert angle_deg(res.gravity, g_true) > 3.0


def test_corridor_opposite_walls_merge_into_one_direction():
    roll, pitch, yaw = 5.0, 10.0, 0.0
    pts = scan([GROUND, wall(90.0, 3.0), wall(270.0, 4.0)], roll, pitch, yaw)
    g_true = true_gravity(roll, pitch)
    res = DGSphere().estimate(pts, tilted(g_true, 10.0, seed=5))
    assert res.status == "one_cluster"
    assert res.n_clusters == 1
    n_b = body_normal(wall(90.0, 3.0)[0], roll, pitch, yaw)
    assert abs(res.gravity @ n_b) < math.sin(math.radians(1.0))


def test_ground_only_gives_no_estimate_and_ground_normals_are_filtered():
    roll, pitch = 10.0, -5.0
    pts = scan([GROUND], roll, pitch, 0.0)
    g_true = true_gravity(roll, pitch)
    normals, centres, errors = estimate_normals(pts)
    # the ground is well planar and does produce normals (parallel to gravity) ...
    assert len(normals) > 1000
    assert np.all(np.abs(normals @ g_true) > math.cos(math.radians(2.0)))
    assert np.all(errors <= 0.05)
    # ... but the near-horizontal filter drops every one of them
    res = DGSphere().estimate(pts, tilted(g_true, 10.0))
    assert res.status == "no_cluster"
    assert res.gravity is None and res.candidate is None
    assert res.n_normals == 0 and res.n_clusters == 0
    # disabling the filter would let the ground in
    loose = DGSphere(DGSphereParams(horizontal_tol_deg=90.0)).estimate(pts, tilted(g_true, 10.0))
    assert loose.n_normals > 1000 and loose.n_clusters >= 1


def test_empty_and_tiny_clouds_give_no_estimate():
    g = np.array([0.0, 0.0, -1.0])
    assert DGSphere().estimate(np.zeros((0, 3)), g).status == "no_cluster"
    assert DGSphere().estimate(np.ones((5, 3)), g).status == "no_cluster"


def test_estimate_normals_on_a_wall():
    pts = scan([wall(0.0, 6.0)], noise=0.01)  # sensor level, wall 6 m ahead: normal (-1, 0, 0) toward sensor
    normals, centres, errors = estimate_normals(pts)
    assert len(normals) > 0.8 * len(pts)
    assert np.all(normals @ np.array([-1.0, 0.0, 0.0]) > math.cos(math.radians(3.0)))  # oriented toward sensor
    assert np.all(errors <= 0.05) and np.median(errors) < 0.02
    assert np.allclose(centres[:, 0], 6.0, atol=0.1)
    dgs = depth_gaussian_points(normals, centres)
    assert np.allclose(np.linalg.norm(dgs, axis=1), 6.0, atol=0.2)  # plane distance
    # the plane-fit threshold is applied: exactly the normals with error <= threshold are kept
    all_errors = estimate_normals(pts, params=DGSphereParams(max_plane_error=1.0))[2]
    thr = float(np.median(all_errors))
    kept = estimate_normals(pts, params=DGSphereParams(max_plane_error=thr))[2]
    assert 0 < len(kept) == int(np.sum(all_errors <= thr)) < len(all_errors)
    # too few neighbours: a tiny radius keeps nothing
    assert len(estimate_normals(pts, params=DGSphereParams(radius_factor=0.001))[0]) == 0
    # a shifted origin gives the same normals for shifted points
    o = np.array([1.0, -2.0, 0.5])
    n2, c2, _ = estimate_normals(pts + o, origin=o)
    assert np.allclose(n2, normals) and np.allclose(c2, centres + o)


def test_min_neighbors_is_exact():
    """A tight planar patch of k points at 10 m range: each point has k - 1 neighbours."""
    rng = np.random.default_rng(4)
    r, t = 0.3 * np.sqrt(rng.uniform(size=11)), rng.uniform(0.0, 2 * np.pi, size=11)
    patch = np.column_stack([np.full(11, 10.0), r * np.cos(t), r * np.sin(t)])  # disk in the plane x = 10
    lonely = np.column_stack([np.full(30, -10.0), np.linspace(-15.0, 15.0, 30), np.zeros(30)])  # 1 m apart
    normals, _, errors = estimate_normals(np.vstack([patch, lonely]))  # 10 neighbours each: kept
    assert len(normals) == 11 and np.allclose(np.abs(normals[:, 0]), 1.0) and np.all(errors < 1e-9)
    assert len(estimate_normals(np.vstack([patch[:10], lonely]))[0]) == 0  # 9 neighbours each: dropped
    nine = DGSphereParams(min_neighbors=9)
    assert len(estimate_normals(np.vstack([patch[:10], lonely]), params=nine)[0]) == 10


def _spread(axis, n, deg, rng):
    """``n`` unit vectors within about ``deg`` of ``axis``, random signs (axial data)."""
    v = np.asarray(axis, float) + rng.normal(0.0, math.radians(deg) / 2, size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v * rng.choice([-1.0, 1.0], size=(n, 1))


def test_cluster_directions_axial_min_size_and_merge():
    rng = np.random.default_rng(3)
    a, b, c = [np.array([math.cos(t), math.sin(t), 0.0]) for t in np.radians([10.0, 70.0, 140.0])]
    small = np.array([math.cos(math.radians(100.0)), math.sin(math.radians(100.0)), 0.0])
    noise = rng.normal(size=(300, 3))
    dirs = np.vstack([_spread(a, 400, 1.0, rng), _spread(b, 150, 1.0, rng), _spread(c, 40, 1.0, rng),
                      _spread(small, 15, 0.5, rng), noise / np.linalg.norm(noise, axis=1, keepdims=True)])
    axes, sizes = cluster_directions(rng.permutation(dirs), angle_deg=5.0, min_size=20)
    assert len(axes) == 3  # the 15-member direction and the scattered noise form no cluster
    assert list(sizes) == sorted(sizes, reverse=True)
    for axis, truth, n in zip(axes, (a, b, c), (400, 150, 40)):
        assert abs(axis @ truth) > math.cos(math.radians(0.5))  # +n and -n members merged by sign
        assert n <= sizes[list(axes.tolist()).index(axis.tolist())] <= n + 10
    # a second direction 7 deg from a larger one is absorbed by it when merge_deg > 7
    d = np.array([math.cos(math.radians(17.0)), math.sin(math.radians(17.0)), 0.0])
    two = np.vstack([_spread(a, 400, 0.5, rng), _spread(d, 60, 0.5, rng)])
    assert len(cluster_directions(two, 5.0, 20)[0]) == 2
    axes, sizes = cluster_directions(two, 5.0, 20, merge_deg=10.0)
    assert len(axes) == 1 and sizes[0] == 460 and abs(axes[0] @ a) > math.cos(math.radians(0.5))


def test_clutter_and_outliers_do_not_break_it():
    roll, pitch = -15.0, 20.0
    rng = np.random.default_rng(7)
    pts = scan(PENTAGON, roll, pitch, 60.0)
    clutter = rng.uniform([-8.0, -8.0, -2.0], [8.0, 8.0, 4.0], size=(4000, 3))  # random points in the room
    spikes = rng.normal(size=(300, 3)) * 80.0  # far outliers
    cloud = rng.permutation(np.vstack([pts, clutter, spikes]))
    g_true = true_gravity(roll, pitch)
    res = DGSphere().estimate(cloud, tilted(g_true, 10.0, seed=1))
    assert res.status == "ok"
    assert angle_deg(res.gravity, g_true) < 1.0


def test_jump_over_20_deg_is_rejected_and_reset_clears_it():
    est = DGSphere()
    g_a = true_gravity(0.0, 0.0)
    first = est.estimate(scan(PENTAGON, 0.0, 0.0, 0.0), tilted(g_a, 5.0))
    assert first.status == "ok"
    # 25 deg jump (e.g. a bad prior/scan): rejected, the last estimate is kept
    g_b = true_gravity(25.0, 0.0)
    jump = est.estimate(scan(PENTAGON, 25.0, 0.0, 0.0, seed=1), g_b)
    assert jump.status == "rejected" and jump.gravity is None
    assert angle_deg(jump.candidate, g_b) < 1.0
    assert angle_deg(est.last, first.gravity) < 1e-9
    # a 15 deg change is accepted
    g_c = true_gravity(0.0, 15.0)
    step = est.estimate(scan(PENTAGON, 0.0, 15.0, 0.0, seed=2), g_c)
    assert step.status == "ok" and angle_deg(step.gravity, g_c) < 1.0
    # after reset the big jump is accepted
    est.reset()
    assert est.last is None
    again = est.estimate(scan(PENTAGON, 25.0, 0.0, 0.0, seed=1), g_b)
    assert again.status == "ok" and angle_deg(again.gravity, g_b) < 1.0


def test_reject_threshold_is_configurable():
    est = DGSphere(DGSphereParams(reject_deg=5.0))
    assert est.estimate(scan(RECTANGLE, 0.0, 0.0, 0.0), true_gravity(0.0, 0.0)).status == "ok"
    res = est.estimate(scan(RECTANGLE, 8.0, 0.0, 0.0), true_gravity(8.0, 0.0))
    assert res.status == "rejected"


@pytest.mark.parametrize(
    "points",
    [np.zeros((10, 2)), np.zeros(3), np.zeros((2, 3, 3)), np.array([[1.0, 2.0, np.nan]] * 20),
     np.array([[1.0, np.inf, 0.0]] * 20)],
)
def test_bad_points_raise(points):
    with pytest.raises(ValueError, match="points"):
        DGSphere().estimate(points, np.array([0.0, 0.0, -1.0]))
    with pytest.raises(ValueError, match="points"):
        estimate_normals(points)


@pytest.mark.parametrize(
    "prior",
    [np.zeros(3), np.array([0.0, 0.0, -2.0]), np.array([0.0, -1.0]), np.array([np.nan, 0.0, -1.0]),
     np.array([0.1, 0.0, -1.0])],
)
def test_bad_prior_raises(prior):
    with pytest.raises(ValueError, match="g_prior"):
        DGSphere().estimate(np.zeros((20, 3)), prior)


@pytest.mark.parametrize(
    "key,value",
    [("radius_factor", -0.1), ("radius_factor", 0.0), ("min_neighbors", 2), ("min_neighbors", 10.5),
     ("max_plane_error", 0.0), ("horizontal_tol_deg", 95.0), ("cluster_angle_deg", 0.0),
     ("min_cluster_size", 0), ("reject_deg", float("nan")), ("min_pair_angle_deg", 90.0),
     ("max_clusters", True)],
)
def test_bad_params_raise(key, value):
    with pytest.raises(ValueError, match=key):
        DGSphereParams(**{key: value})


def test_params_are_frozen_and_checked_by_estimator():
    p = DGSphereParams()
    assert (p.radius_factor, p.min_neighbors, p.max_plane_error, p.horizontal_tol_deg, p.cluster_angle_deg,
            p.min_cluster_size, p.reject_deg) == (0.09, 10, 0.05, 15.0, 5.0, 20, 20.0)
    with pytest.raises(AttributeError):
        p.radius_factor = 0.2
    with pytest.raises(ValueError, match="params"):
        DGSphere(params={"radius_factor": 0.1})
    with pytest.raises(ValueError, match="origin"):
        estimate_normals(np.zeros((20, 3)), origin=(0.0, 0.0))
