"""Point-cloud mapping pipeline against independent oracles (OpenCV's projection, dict grouping,
closed-form plane and sphere normals, a hand-labelled scene), every test on both backends, and the
numba backend against the numpy reference (and its grid neighbours against scipy's k-d tree)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from navzoo.core.pinhole import camera_matrix, pixel_rays
from navzoo.core.raycast import HAVE_NUMBA
from navzoo.estimators.mapping import pointcloud
from navzoo.estimators.mapping.pointcloud import (
    GROUND,
    IGNORED,
    OBSTACLE,
    DepthCounts,
    depth_to_points,
    depths_to_cells,
    estimate_normals,
    project_to_grid,
    segment,
    voxel_downsample,
)

BACKENDS = ["numpy", pytest.param("numba", marks=pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba"))]
_WITH_BACKEND = (depth_to_points, voxel_downsample, estimate_normals, depths_to_cells)


@pytest.fixture(autouse=True, params=BACKENDS)
def backend(request, monkeypatch):
    """Every test of this module runs with each backend as the functions' default."""
    for fn in _WITH_BACKEND:
        monkeypatch.setitem(fn.__kwdefaults__, "backend", request.param)
    return request.param

def _camera_to_world(mount, pose):
    """Camera body -> world by scipy's intrinsic ZY Euler angles (an oracle independent of the module)."""
    x, y, z, yaw, pitch = mount
    px, py, theta = pose
    R = Rotation.from_euler("ZY", [theta + yaw, pitch]).as_matrix()
    c, s = np.cos(theta), np.sin(theta)
    t = np.array([px + c * x - s * y, py + s * x + c * y, z])
    return R, t


def _cv_project(points, K, mount, pose):
    R_wb, t = _camera_to_world(mount, pose)
    body_to_cv = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    R = body_to_cv @ R_wb.T
    rvec, _ = cv2.Rodrigues(R)
    uv, _ = cv2.projectPoints(points.reshape(-1, 1, 3), rvec, -R @ t, K, None)
    return uv.reshape(-1, 2)


@pytest.mark.parametrize("decimation", [1, 3])
@pytest.mark.parametrize("use_K", [False, True])
def test_back_projection_round_trips_through_cv2_project_points(decimation, use_K):
    rng = np.random.default_rng(0)
    H, W = 48, 64
    depth = rng.uniform(0.6, 4.9, size=(H, W))
    mount, pose = (0.12, -0.05, 0.35, -np.pi / 2, 0.2), (1.5, -2.0, 0.7)
    K = np.array([[70.0, 0.0, 30.2], [0.0, 66.0, 25.7], [0.0, 0.0, 1.0]]) if use_K else camera_matrix(W, H, 57.0)
    pts, counts, uv = depth_to_points(depth, K if use_K else 57.0, mount, pose, decimation=decimation,
                                      return_pixels=True)
    n = len(range(0, H, decimation)) * len(range(0, W, decimation))
    assert counts == DepthCounts(pixels=n, valid=n)
    assert pts.shape == (n, 3) and uv.shape == (n, 2)
    np.testing.assert_allclose(_cv_project(pts, K, mount, pose), uv, atol=1e-6)
    # z-depth: the camera-frame forward coordinate is the depth value, in row-major pixel order
    R, t = _camera_to_world(mount, pose)
    np.testing.assert_allclose(((pts - t) @ R)[:, 0], depth[uv[:, 1], uv[:, 0]], rtol=1e-12)
    assert np.all(uv[1:, 1] * W + uv[1:, 0] > uv[:-1, 1] * W + uv[:-1, 0])


def test_robot_frame_and_pitch_sign():
    depth = np.full((3, 5), 2.0)
    pts, _, uv = depth_to_points(depth, 57.0, (0.1, 0.0, 0.4, 0.0, 0.3), return_pixels=True)
    centre = pts[(uv[:, 0] == 2) & (uv[:, 1] == 1)][0]
    np.testing.assert_allclose(centre, [0.1 + 2 * np.cos(0.3), 0.0, 0.4 - 2 * np.sin(0.3)], atol=1e-12)
    # image right is robot -y, image up is +z
    assert pts[uv[:, 0] == 4, 1].max() < 0 < pts[uv[:, 0] == 0, 1].min()


def test_bad_depth_gives_no_points_and_is_counted():
    bad = np.array([[np.nan, np.inf, -np.inf, 0.0, -1.0, 0.3, 5.5, 1.0, 5.0, 0.5]])
    pts, counts = depth_to_points(bad, 57.0, (0, 0, 0.3, 0, 0), (0.0, 0.0, 0.0))
    assert counts == DepthCounts(pixels=10, valid=3, non_finite=3, non_positive=2, too_near=1, too_far=1)
    assert counts.invalid == 7 and pts.shape == (3, 3) and np.all(np.isfinite(pts))
    _, custom = depth_to_points(bad, 57.0, (0, 0, 0.3, 0, 0), min_range=0.2, max_range=6.0)
    assert custom.valid == 5
    grid = dict(origin=(-5.0, -5.0), resolution=0.05, shape=(200, 200))
    for depth, field in [(np.full((48, 64), np.nan), "non_finite"), (np.zeros((48, 64)), "non_positive")]:
        pts, counts = depth_to_points(depth, 57.0, (0, 0, 0.3, 0, 0))
        assert pts.shape == (0, 3) and getattr(counts, field) == depth.size and counts.valid == 0
        out = depths_to_cells([depth, depth], 57.0, [(0, 0, 0.3, 0, 0), (0, 0, 0.3, -np.pi / 2, 0)],
                              (0.0, 0.0, 0.0), **grid)
        assert out.points.shape == (0, 3) and out.cells.obstacle.shape == (0, 2) == out.cells.ground.shape
        assert getattr(out.depth, field) == 2 * depth.size and out.cells.off_grid == 0
    for empty in (np.empty((0, 0)), np.empty((0, 64))):
        pts, counts = depth_to_points(empty, 57.0, (0, 0, 0.3, 0, 0))
        assert pts.shape == (0, 3) and counts == DepthCounts()


@pytest.mark.parametrize(
    "kwargs",
    [dict(depth=np.ones(5)), dict(mount=(0, 0, 0)), dict(pose=(0.0, np.nan, 0.0)), dict(decimation=0),
     dict(camera=np.eye(2)), dict(camera=190.0), dict(min_range=3.0, max_range=2.0)],
)
def test_depth_to_points_rejects_bad_arguments(kwargs):
    kwargs = dict(kwargs)  # the parameter is shared by both backends' runs
    args = dict(depth=np.ones((4, 4)), camera=57.0, mount=(0, 0, 0.3, 0, 0), pose=None)
    ranges = {k: kwargs.pop(k) for k in ("decimation", "min_range", "max_range") if k in kwargs}
    args.update(kwargs)
    with pytest.raises(ValueError):
        depth_to_points(**args, **ranges)


def test_voxel_centroids_equal_a_dict_grouping():
    rng = np.random.default_rng(1)
    cases = [(rng.uniform(-1, 1, size=(3000, 3)), 0.1),  # the dense bincount path
             (rng.uniform(-500, 500, size=(500, 3)), 0.01),  # int64 keys and np.unique
             (rng.uniform(-1e6, 1e6, size=(500, 3)), 1e-3)]  # keys too wide for one int64: unique rows
    for pts, voxel in cases:
        groups: dict[tuple, list] = {}
        for p in pts:
            groups.setdefault(tuple(np.floor(p / voxel).astype(int)), []).append(p)
        keys = sorted(groups)
        expected = np.array([np.mean(groups[k], axis=0) for k in keys])
        centroids, counts = voxel_downsample(pts, voxel, return_counts=True)
        np.testing.assert_allclose(centroids, expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(counts, [len(groups[k]) for k in keys])
    # world-anchored: floor, not truncation towards zero
    assert len(voxel_downsample(np.array([[0.01, 0, 0], [-0.01, 0, 0]]), 0.05)) == 2
    assert voxel_downsample(np.empty((0, 3))).shape == (0, 3)
    for bad in (np.array([[0.0, np.nan, 0.0]]), np.array([[1e300, 0.0, 0.0]])):
        with pytest.raises(ValueError):
            voxel_downsample(bad)


def _angles_deg(a, b):
    return np.degrees(np.arccos(np.clip(np.abs(np.einsum("ij,ij->i", a, b)), 0.0, 1.0)))


def test_normals_of_a_noisy_plane_within_2_deg_and_turned_to_the_sensor():
    rng = np.random.default_rng(2)
    n = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    e1 = np.cross(n, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    ab = rng.uniform(-1.0, 1.0, size=(3000, 2))  # ~3.7 cm spacing, 1 mm noise
    pts = ab[:, :1] * e1 + ab[:, 1:] * e2 + rng.normal(0.0, 0.001, size=(3000, 1)) * n
    sensor = 2.0 * n
    normals, valid = estimate_normals(pts, 20, sensor)
    assert valid.all()
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    assert _angles_deg(normals, np.broadcast_to(n, pts.shape)).max() < 2.0
    assert np.all(np.einsum("ij,ij->i", normals, sensor - pts) > 0)
    up, _ = estimate_normals(pts)
    assert np.all(up[:, 2] > 0)


def test_normals_of_a_noisy_sphere_within_2_deg():
    rng = np.random.default_rng(3)
    i = np.arange(5000) + 0.5  # a Fibonacci lattice (~5 cm spacing on the unit sphere), 1 mm radial noise
    z, phi = 1.0 - 2.0 * i / 5000, np.pi * (1.0 + np.sqrt(5.0)) * i
    d = np.c_[np.sqrt(1.0 - z * z) * np.cos(phi), np.sqrt(1.0 - z * z) * np.sin(phi), z]
    pts = d * (1.0 + rng.normal(0.0, 0.001, size=(5000, 1)))
    normals, valid = estimate_normals(pts, 20, np.zeros(3))
    assert valid.all()
    assert _angles_deg(normals, d).max() < 2.0
    assert np.all(np.einsum("ij,ij->i", normals, d) < 0)  # towards the centre


def test_degenerate_neighbourhoods_drop_the_normal_never_nan():
    rng = np.random.default_rng(4)
    few = rng.uniform(size=(19, 3))
    normals, valid = estimate_normals(few, 20)
    assert not valid.any() and np.all(normals == 0)
    line = np.outer(np.linspace(0, 1, 30), [1.0, 2.0, 3.0])
    coincident = np.full((25, 3), 7.0)
    plane = np.c_[rng.uniform(size=(200, 2)) + 100.0, np.zeros(200)]
    normals, valid = estimate_normals(np.concatenate([line, coincident, plane]), 20)
    assert not valid[:55].any() and valid[55:].all() and np.all(np.isfinite(normals))
    assert np.all(normals[:55] == 0)
    assert estimate_normals(np.empty((0, 3)))[0].shape == (0, 3)
    for bad in (dict(k=2), dict(viewpoint=(0.0, np.nan, 0.0)), dict(viewpoint=np.zeros((2, 3)))):
        with pytest.raises(ValueError):
            estimate_normals(plane, **bad)
    labels = segment(few, *estimate_normals(few, 20))
    assert labels.dtype == np.int8 and set(labels) <= {IGNORED, OBSTACLE}


def _sample(lo, hi, spacing, rng):
    """Points on a grid over the axis-aligned box [lo, hi] (one degenerate axis = a rectangle), 2 mm noise."""
    axes = [np.arange(a, b + 1e-9, spacing) if b > a else np.array([a]) for a, b in zip(lo, hi)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return pts + rng.normal(0.0, 0.002, size=pts.shape)


def _scene():
    """Floor, a wall, a table top (0.4 m, under the robot height), a low box (0.15 m) and a shelf above the
    robot (0.8 m); each point with its expected label and whether it lies 0.1 m clear of any edge."""
    rng = np.random.default_rng(5)
    parts, labels, clear = [], [], []

    def add(lo, hi, label_of, clear_of):
        p = _sample(lo, hi, 0.01, rng)
        parts.append(p)
        labels.append(label_of(p))
        clear.append(clear_of(p))

    box = ((1.0, 1.4), (-1.0, -0.6))
    in_box = lambda p, m=0.0: ((p[:, 0] > box[0][0] - m) & (p[:, 0] < box[0][1] + m)  # noqa: E731
                               & (p[:, 1] > box[1][0] - m) & (p[:, 1] < box[1][1] + m))
    floor = _sample((0.0, -1.5, 0.0), (2.99, 1.5, 0.0), 0.01, rng)
    floor = floor[~in_box(floor)]
    parts.append(floor)
    labels.append(np.full(len(floor), GROUND))
    clear.append(~in_box(floor, 0.1) & (floor[:, 0] < 2.9) & (np.abs(floor[:, 1]) < 1.4) & (floor[:, 0] > 0.1))
    height = lambda p: np.where((p[:, 2] >= 0.05) & (p[:, 2] <= 0.5), OBSTACLE, IGNORED)  # noqa: E731
    add((3.0, -1.5, 0.0), (3.0, 1.5, 1.2), height,
        lambda p: (np.abs(p[:, 2] - 0.05) > 0.1) & (np.abs(p[:, 2] - 0.5) > 0.1) & (np.abs(p[:, 1]) < 1.4))
    add((1.0, 0.4, 0.4), (1.6, 1.0, 0.4), height, lambda p: np.ones(len(p), bool))
    add((0.0, -1.4, 0.8), (0.5, -0.9, 0.8), height, lambda p: np.ones(len(p), bool))
    add((box[0][0], box[1][0], 0.15), (box[0][1], box[1][1], 0.15), height, lambda p: np.ones(len(p), bool))
    for x in box[0]:
        add((x, box[1][0], 0.0), (x, box[1][1], 0.15), height, lambda p: p[:, 2] > 0.1)
    for y in box[1]:
        add((box[0][0], y, 0.0), (box[0][1], y, 0.15), height, lambda p: p[:, 2] > 0.1)
    return np.concatenate(parts), np.concatenate(labels), np.concatenate(clear)


def test_a_labelled_scene_is_segmented_right():
    pts, truth, clear = _scene()
    cloud, counts = voxel_downsample(pts, 0.05, return_counts=True)
    normals, valid = estimate_normals(cloud, 20, (0.0, 0.0, 0.6))
    labels = segment(cloud, normals, valid)
    # each voxel's expected label: that of its nearest sample (voxels are single-surface away from edges)
    _, nearest = cKDTree(pts).query(cloud)
    expect, sure = truth[nearest], clear[nearest]
    assert sure.sum() > 2000
    np.testing.assert_array_equal(labels[sure], expect[sure])
    assert {GROUND, OBSTACLE, IGNORED} <= set(labels[sure])
    # projection: wall cells are obstacles, the open floor is ground, the box footprint is an obstacle
    cells = project_to_grid(cloud, labels, origin=(-1.0, -2.0), resolution=0.1, shape=(40, 50))
    obstacle = {tuple(c) for c in cells.obstacle}
    ground = {tuple(c) for c in cells.ground}
    assert not obstacle & ground and cells.off_grid == 0
    # col = floor((x + 1) / 0.1), row = floor((y + 2) / 0.1); the wall's centroids straddle x = 3.0
    assert all((row, 39) in obstacle or (row, 40) in obstacle for row in range(6, 34))
    assert (12, 22) in obstacle and (20, 15) in ground  # the box at (1.2, -0.8); the floor at (0.5, 0.0)
    assert (27, 23) in obstacle and (8, 12) in ground  # the table at (1.3, 0.7); the floor under the shelf


def test_project_to_grid_indices_precedence_and_off_grid():
    pts = np.array([[0.12, 0.31, 0.2], [0.12, 0.31, 0.0], [0.02, 0.01, 0.0], [-0.01, 0.0, 0.0],
                    [0.5, 0.05, 0.2], [0.05, 0.05, 2.0], [0.15, 0.05, 0.0]])
    labels = np.array([OBSTACLE, GROUND, GROUND, GROUND, OBSTACLE, IGNORED, GROUND], dtype=np.int8)
    cells = project_to_grid(pts, labels, origin=(0.0, 0.0), resolution=0.1, shape=(4, 5))
    np.testing.assert_array_equal(cells.obstacle, [[3, 1]])
    np.testing.assert_array_equal(cells.ground, [[0, 0], [0, 1]])
    assert cells.off_grid == 2 and cells.obstacle.dtype == np.int64
    with pytest.raises(ValueError):
        project_to_grid(pts, labels[:3], (0.0, 0.0), 0.1, (4, 5))


def test_depths_to_cells_sees_a_wall_and_the_floor():
    H, W = 60, 80
    mounts = [(0.0, 0.0, 0.4, 0.0, 0.35), (0.0, 0.0, 0.4, -np.pi / 2, 0.35)]
    pose = (0.0, 0.0, 0.0)
    rays = pixel_rays(H, W, 57.0)
    depths = []
    for mount in mounts:
        R, t = _camera_to_world(mount, pose)
        d = rays @ R.T  # world direction per unit depth
        with np.errstate(divide="ignore", invalid="ignore"):
            to_floor = np.where(d[..., 2] < 0, -t[2] / d[..., 2], np.inf)
            to_wall = np.where(d[..., 0] > 0, (2.0 - t[0]) / d[..., 0], np.inf)  # a wall at x = 2
        depths.append(np.minimum(to_floor, to_wall))
    out = depths_to_cells(depths, 57.0, mounts, pose, origin=(-3.0, -3.0), resolution=0.05, shape=(120, 120))
    assert out.depth.pixels == 2 * H * W and out.depth.valid > 0 and np.all(np.isfinite(out.normals))
    cols = out.cells.obstacle[:, 1]
    assert len(cols) > 0 and np.all((cols == 99) | (cols == 100))  # x = 2.0 -> col (2 + 3) / 0.05
    assert len(out.cells.ground) > 100


def _clouds():
    rng = np.random.default_rng(9)
    plane = np.c_[rng.uniform(size=(2000, 2)), 0.001 * rng.normal(size=2000)]
    pts, _, _ = _scene()
    return {"plane": plane, "scene": voxel_downsample(pts, 0.05, backend="numpy"),
            "cube": rng.uniform(size=(3000, 3)), "heavy tails": rng.normal(size=(3000, 3)) ** 3,
            "line and coincident": np.concatenate([np.outer(np.linspace(0, 1, 30), [1.0, 2.0, 3.0]),
                                                   np.full((25, 3), 7.0), plane[:300] + 100.0]),
            "two clusters": np.concatenate([rng.normal(0, 0.01, (1500, 3)), rng.normal(50, 0.01, (1500, 3))])}


@pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba")
def test_grid_neighbours_are_the_kdtree_neighbours():
    used = set()
    for name, cloud in _clouds().items():
        p = np.ascontiguousarray(cloud)
        dist, ref = cKDTree(p).query(p, k=20)
        got = pointcloud._knn_grid(p, 20)
        if got is None:  # clustered: estimate_normals falls back to the k-d tree
            used.add("fallback")
            continue
        used.add("grid")
        mine = np.sort(np.linalg.norm(p[got] - p[:, None], axis=2), axis=1)
        np.testing.assert_array_equal(mine, dist, err_msg=name)  # the same k distances, so the same neighbours
        untied = np.all(np.diff(dist, axis=1) > 0, axis=1)
        np.testing.assert_array_equal(np.sort(got[untied], 1), np.sort(ref[untied], 1), err_msg=name)
    assert used == {"grid", "fallback"}


@pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba")
def test_numba_backend_equals_the_numpy_reference():
    rng = np.random.default_rng(10)
    depth = rng.uniform(0.2, 6.0, size=(48, 64))
    depth[rng.random(depth.shape) < 0.1] = np.nan
    depth[rng.random(depth.shape) < 0.05] = -np.inf
    depth[rng.random(depth.shape) < 0.05] = 0.0
    for dec in (1, 3):
        a, ca, ua = depth_to_points(depth, 57.0, (0.1, 0.0, 0.3, 0.2, 0.3), (1.0, 2.0, 0.5), decimation=dec,
                                    return_pixels=True, backend="numpy")
        b, cb, ub = depth_to_points(depth, 57.0, (0.1, 0.0, 0.3, 0.2, 0.3), (1.0, 2.0, 0.5), decimation=dec,
                                    return_pixels=True, backend="numba")
        assert ca == cb and np.array_equal(ua, ub)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    for name, cloud in _clouds().items():
        for voxel in (0.05, 1e-3):  # the dense box (numba) and np.unique
            va, na = voxel_downsample(cloud, voxel, return_counts=True, backend="numpy")
            vb, nb = voxel_downsample(cloud, voxel, return_counts=True, backend="numba")
            assert np.array_equal(va, vb) and np.array_equal(na, nb), name  # the same floats
        (na, va), (nb, vb) = (estimate_normals(cloud, 20, (0.0, 0.0, 2.0), backend=b) for b in ("numpy", "numba"))
        np.testing.assert_array_equal(va, vb, err_msg=name)
        assert np.all(nb[~vb] == 0) and np.all(np.isfinite(nb))
        np.testing.assert_allclose(np.linalg.norm(nb[vb], axis=1), 1.0, err_msg=name)
        if name in ("plane", "scene"):  # well-defined normals: the closed form is the LAPACK one
            assert _angles_deg(na[va], nb[vb]).max() < 1e-4, name
            assert np.all(np.einsum("ij,ij->i", na, nb) >= 0), name
    for fn, args in ((voxel_downsample, (np.empty((0, 3)),)), (estimate_normals, (np.empty((0, 3)),)),
                     (depth_to_points, (np.empty((0, 0)), 57.0, (0, 0, 0.3, 0, 0)))):
        with pytest.raises(ValueError, match="backend"):
            fn(*args, backend="cuda")
