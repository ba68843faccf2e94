"""Depth images to ground / obstacle grid cells (paper 003's map pipeline, ``spec/exploration.md``).

The steps follow RTAB-Map's grid pipeline (``util3d`` cloud from depth, voxel filter, normals
segmentation, projection), as plain numpy over whole images:

1. ``depth_to_points``: a pixel (u, v) with depth d (metres along the optical axis, i.e. the
   camera's body x, the z-depth pybullet and the Kinect report) is the body point
   ``p_b = d (1, -(u - cx) / fx, -(v - cy) / fy)`` (``core.pinhole``'s model, so ``p_b = d *
   pixel_rays`` for a horizontal field of view). The mount (x, y, z, yaw, pitch) places the
   camera on the robot, ``p_r = Rz(yaw) Ry(pitch) p_b + t`` (ZYX, positive pitch lowers the
   nose, ``core.rotations``), and the robot pose (x, y, theta) on the floor gives
   ``p_w = Rz(theta) p_r + (x, y, 0)``. NaN, inf, d <= 0 and d outside [min_range, max_range]
   are "no data" and counted (``DepthCounts``), never points.
2. ``voxel_downsample``: world-anchored voxels ``floor(p / voxel)``; the centroid of each
   occupied voxel, in lexicographic (ix, iy, iz) order of the voxel keys.
3. ``estimate_normals``: PCA of the k nearest neighbours (scipy's cKDTree; the query point is
   one of them): the normal is the eigenvector of the SMALLEST eigenvalue of the
   neighbourhood covariance (the seed OCR's "max" is a slip: the largest eigenvector lies
   along the surface), oriented towards the sensor (or +z). A cloud of fewer than k points, or
   a neighbourhood of rank < 2 (all points coincident or on a line), has no normal: the row is
   zero and ``valid`` is False, so no NaN reaches the grid.
4. ``segment``: ground where the normal is within ``ground_angle_deg`` of vertical AND the point
   is inside the ground height band; ignored above ``robot_height`` (it cannot be hit) and
   below ``min_obstacle_height`` (floor noise, wall feet); everything else is an obstacle,
   flat ones included (a table top, a box lid: RTAB-Map's ``Grid/FlatObstacleDetected``).
5. ``project_to_grid``: (row, col) cells of obstacle and ground points on a grid given by
   (origin, resolution, shape); obstacle cells take precedence; points off the grid are
   dropped and counted. Clearing the free space along each ray is the occupancy grid's job.

Defaults: 0.05 m voxels, k = 20 neighbours and the 45 deg ground angle are RTAB-Map's
defaults (``Grid/CellSize``, ``Grid/NormalK``, ``Grid/MaxGroundAngle``), as the paper omits
them; the 0.5-5 m range is the Kinect's (the paper's platform); the ground band +-0.05 m, the
0.05 m minimum obstacle height and the 0.5 m robot height (a Kobuki with two Kinects) are
ours (RTAB-Map disables its height limits by default).

Written here rather than taken from open3d / PCL: those are heavy native dependencies for five
vectorised numpy steps; open3d is the benchmark's peer only.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

from navzoo.core.pinhole import BODY_TO_CAMERA, camera_matrix, pixel_rays
from navzoo.core.rotations import rot_y, rot_z

__all__ = [
    "IGNORED",
    "GROUND",
    "OBSTACLE",
    "DepthCounts",
    "GridCells",
    "CloudCells",
    "depth_to_points",
    "voxel_downsample",
    "estimate_normals",
    "segment",
    "project_to_grid",
    "depths_to_cells",
]

#: segmentation labels (int8)
IGNORED, GROUND, OBSTACLE = 0, 1, 2


@dataclasses.dataclass(frozen=True)
class DepthCounts:
    """What happened to the pixels of one or more depth images (after decimation).

    ``pixels = valid + non_finite + non_positive + too_near + too_far``; each invalid pixel is
    counted once, in the first class that applies in this order: NaN / inf, d <= 0, d <
    min_range, d > max_range."""

    pixels: int = 0
    valid: int = 0
    non_finite: int = 0
    non_positive: int = 0
    too_near: int = 0
    too_far: int = 0

    @property
    def invalid(self) -> int:
        """Pixels that gave no point."""
        return self.pixels - self.valid

    def __add__(self, other: DepthCounts) -> DepthCounts:
        return DepthCounts(*(getattr(self, f.name) + getattr(other, f.name) for f in dataclasses.fields(self)))


@dataclasses.dataclass(frozen=True)
class GridCells:
    """Cells hit by labelled points: ``obstacle`` and ``ground`` are unique (row, col) int64 pairs in
    lexicographic order, ``ground`` without the obstacle cells; ``off_grid`` counts the obstacle
    and ground points that fell outside the grid (dropped)."""

    obstacle: np.ndarray
    ground: np.ndarray
    off_grid: int


@dataclasses.dataclass(frozen=True)
class CloudCells:
    """Everything ``depths_to_cells`` computed: the voxel cloud, its normals, labels and cells."""

    points: np.ndarray
    normals: np.ndarray
    normal_valid: np.ndarray
    labels: np.ndarray
    cells: GridCells
    depth: DepthCounts


def _intrinsics(camera, width: int, height: int) -> np.ndarray:
    """``K`` from a horizontal field of view in degrees or a 3 x 3 matrix."""
    if np.ndim(camera) == 0:
        return camera_matrix(width, height, float(camera))
    K = np.asarray(camera, dtype=float)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise ValueError(f"camera must be fov_deg or a finite 3 x 3 K, got shape {K.shape}")
    if not (K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], (0.0, 0.0, 1.0)) and K[1, 0] == 0):
        raise ValueError(f"K must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0, got {K.tolist()}")
    return K


@lru_cache(maxsize=8)
def _rays(height: int, width: int, k_entries: tuple, fov: float | None, step: int) -> np.ndarray:
    """Body rays (x = 1) of the decimated pixels as a read-only (3, h w) array (components first: numpy's
    loops over a trailing axis of 3 are slow); cached per camera and decimation (a 640 x 480 image's rays
    take ~7 MB and longer to build than to use)."""
    if fov is not None:
        rays = pixel_rays(height, width, fov)[::step, ::step]
    else:
        K = np.array(k_entries).reshape(3, 3)
        v, u = np.mgrid[0:height:step, 0:width:step].astype(float)
        cam = np.stack([u, v, np.ones_like(u)], axis=-1) @ np.linalg.inv(K).T
        rays = cam @ BODY_TO_CAMERA  # OpenCV camera -> body: BODY_TO_CAMERA.T @ c, row-wise
    rays = np.ascontiguousarray(rays.reshape(-1, 3).T)
    rays.flags.writeable = False
    return rays


def _transform(mount, pose) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and translation taking camera body points to the world (or robot) frame."""
    m = np.asarray(mount, dtype=float)
    if m.shape != (5,) or not np.all(np.isfinite(m)):
        raise ValueError(f"mount must be finite (x, y, z, yaw, pitch), got {mount!r}")
    R = rot_z(m[3]) @ rot_y(m[4])
    t = m[:3]
    if pose is not None:
        p = np.asarray(pose, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"pose must be finite (x, y, theta), got {pose!r}")
        Rw = rot_z(p[2])
        R, t = Rw @ R, Rw @ t + np.array([p[0], p[1], 0.0])
    return R, t


def depth_to_points(depth, camera, mount, pose=None, *, decimation: int = 1, min_range: float = 0.5,
                    max_range: float = 5.0, return_pixels: bool = False):
    """Back-project a depth image (H, W) in metres to 3D points.

    ``camera`` is the horizontal field of view in degrees (``core.pinhole``) or a 3 x 3 ``K``;
    ``mount`` the camera's (x, y, z, yaw, pitch) on the robot; ``pose`` the robot's (x, y,
    theta) in the world (None: robot-frame points). Every ``decimation``-th row and column is
    used, starting at pixel (0, 0). Returns ``(points (N, 3), DepthCounts)`` with points in the
    row-major order of the used pixels (a transposed view of a (3, N) array); with
    ``return_pixels`` also their full-resolution (u, v) as an (N, 2) int array. Invalid depth
    (see the module docstring) gives no point.
    """
    d = np.asarray(depth, dtype=float)
    if d.ndim != 2:
        raise ValueError(f"depth must be a 2D (H, W) image, got shape {d.shape}")
    if int(decimation) != decimation or decimation < 1:
        raise ValueError(f"decimation must be an integer >= 1, got {decimation!r}")
    if not (0.0 <= min_range < max_range):
        raise ValueError(f"need 0 <= min_range < max_range, got {min_range!r}, {max_range!r}")
    step = int(decimation)
    R, t = _transform(mount, pose)
    height, width = d.shape
    d = d[::step, ::step]
    if d.size == 0:
        empty = np.empty((0, 3))
        return (empty, DepthCounts(), np.empty((0, 2), np.int64)) if return_pixels else (empty, DepthCounts())
    K = _intrinsics(camera, width, height)
    fov = float(camera) if np.ndim(camera) == 0 else None
    rays = _rays(height, width, tuple(K.ravel()) if fov is None else (), fov, step)

    flat = d.ravel()
    finite = np.isfinite(flat)
    positive = finite & (flat > 0)
    near = positive & (flat < min_range)
    far = positive & (flat > max_range)
    index = np.flatnonzero(positive & ~near & ~far)
    n_finite, n_positive = int(finite.sum()), int(positive.sum())
    counts = DepthCounts(pixels=d.size, valid=len(index), non_finite=d.size - n_finite,
                         non_positive=n_finite - n_positive, too_near=int(near.sum()), too_far=int(far.sum()))
    points = R @ (rays[:, index] * flat[index]) + t[:, None]  # (3, N)
    if not return_pixels:
        return points.T, counts
    rows, cols = np.divmod(index, d.shape[1])
    return points.T, counts, np.stack([cols * step, rows * step], axis=1).astype(np.int64)


def _check_points(points) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or inf")
    return p


def voxel_downsample(points, voxel: float = 0.05, *, return_counts: bool = False):
    """Centroids of the occupied world-anchored voxels ``floor(p / voxel)``.

    Returns ``(M, 3)`` centroids in lexicographic order of the integer voxel keys (ix, iy, iz);
    with ``return_counts`` also the (M,) number of points per voxel. When the keys' bounding box has
    few cells (a room at 0.05 m) the voxels are found by a bincount over it, else by ``np.unique``.
    """
    p = _check_points(points)
    if not voxel > 0:
        raise ValueError(f"voxel must be > 0, got {voxel!r}")
    if len(p) == 0:
        return (np.empty((0, 3)), np.empty(0, np.int64)) if return_counts else np.empty((0, 3))
    if np.abs(p).max() / voxel >= 2.0**52:
        raise ValueError(f"points too far from the origin for integer voxel keys at voxel = {voxel!r}")
    keys = [np.floor(p[:, j] / voxel).astype(np.int64) for j in range(3)]
    low = [int(k.min()) for k in keys]
    span = [int(k.max()) - lo + 1 for k, lo in zip(keys, low)]
    cells = span[0] * span[1] * span[2]  # exact (Python ints)
    if cells < 2**62:
        # one int64 per voxel; this C-order raveling sorts like the (ix, iy, iz) tuples
        linear = ((keys[0] - low[0]) * span[1] + (keys[1] - low[1])) * span[2] + (keys[2] - low[2])
        if cells <= max(4 * len(p), 1 << 20):  # sums over the whole box, then its occupied cells
            counts = np.bincount(linear, minlength=cells)
            occupied = np.flatnonzero(counts)
            counts = counts[occupied]
            sums = [np.bincount(linear, weights=p[:, j], minlength=cells)[occupied] for j in range(3)]
            centroids = np.stack(sums, axis=1) / counts[:, None]
            return (centroids, counts) if return_counts else centroids
        _, inverse = np.unique(linear, return_inverse=True)
    else:
        _, inverse = np.unique(np.stack(keys, axis=1), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    m = int(inverse.max()) + 1
    counts = np.bincount(inverse, minlength=m)
    sums = [np.bincount(inverse, weights=p[:, j], minlength=m) for j in range(3)]
    centroids = np.stack(sums, axis=1) / counts[:, None]
    return (centroids, counts) if return_counts else centroids


def estimate_normals(points, k: int = 20, viewpoint=None, *, rank_tol: float = 1e-6, workers: int = 1):
    """Unit normals by PCA of each point's k nearest neighbours (the point included).

    ``viewpoint``: a sensor position (3,) or one per point (N, 3) the normals are turned towards;
    None turns them towards +z. Returns ``(normals (N, 3), valid (N,) bool)``; a row is invalid
    (zero normal) when the cloud has fewer than k points or the neighbourhood's rank is below 2
    (second-largest covariance eigenvalue <= ``rank_tol`` x largest). ``workers`` goes to
    ``cKDTree.query`` (-1: all cores).
    """
    p = _check_points(points)
    if int(k) != k or k < 3:
        raise ValueError(f"k must be an integer >= 3, got {k!r}")
    k = int(k)
    n = len(p)
    if viewpoint is not None:
        vp = np.asarray(viewpoint, dtype=float)
        if vp.shape not in ((3,), (n, 3)) or not np.all(np.isfinite(vp)):
            raise ValueError(f"viewpoint must be finite (3,) or (N, 3), got shape {vp.shape}")
    normals = np.zeros((n, 3))
    if n < k:
        return normals, np.zeros(n, dtype=bool)
    _, idx = cKDTree(p).query(p, k=k, workers=workers)
    # covariance of the neighbours about the query point (small offsets: no cancellation), minus the
    # mean offset's outer product; per component, as (N, k) arrays are faster than (N, k, 3) ones
    offsets = [p[:, j][idx] - p[:, j][:, None] for j in range(3)]
    mean = [o.mean(axis=1) for o in offsets]
    cov = np.empty((n, 3, 3))
    for i in range(3):
        for j in range(i, 3):
            cov[:, i, j] = cov[:, j, i] = np.einsum("nk,nk->n", offsets[i], offsets[j]) / k - mean[i] * mean[j]
    w, v = np.linalg.eigh(cov)  # ascending eigenvalues
    valid = (w[:, 2] > 1e-18) & (w[:, 1] > rank_tol * w[:, 2])
    normals[valid] = v[valid, :, 0]
    towards = np.broadcast_to(np.array([0.0, 0.0, 1.0]), p.shape) if viewpoint is None else vp - p
    normals[np.einsum("ij,ij->i", normals, towards) < 0] *= -1.0
    return normals, valid


def segment(points, normals, valid, *, ground_angle_deg: float = 45.0, ground_height_band=(-0.05, 0.05),
            min_obstacle_height: float = 0.05, robot_height: float = 0.5) -> np.ndarray:
    """Label world points GROUND, OBSTACLE or IGNORED (int8, see the module docstring).

    Ground needs a valid normal within ``ground_angle_deg`` of +z (normals are expected turned
    towards the sensor) and a height inside ``ground_height_band``; a point above
    ``robot_height`` or below ``min_obstacle_height`` that is not ground is ignored; the rest,
    points without a valid normal included (the cautious side), are obstacles.
    """
    p = _check_points(points)
    nrm = np.asarray(normals, dtype=float)
    ok = np.asarray(valid, dtype=bool)
    if nrm.shape != p.shape or ok.shape != (len(p),):
        raise ValueError(f"normals must be (N, 3) and valid (N,) for N = {len(p)}, got {nrm.shape}, {ok.shape}")
    low, high = (float(b) for b in ground_height_band)
    if not (low <= high and min_obstacle_height <= robot_height and 0.0 <= ground_angle_deg <= 90.0):
        raise ValueError("need band low <= high, min_obstacle_height <= robot_height, 0 <= ground_angle_deg <= 90")
    z = p[:, 2]
    up = ok & (nrm[:, 2] >= np.cos(np.radians(ground_angle_deg)))
    labels = np.full(len(p), OBSTACLE, dtype=np.int8)
    labels[(z > robot_height) | (z < min_obstacle_height)] = IGNORED
    labels[up & (z >= low) & (z <= high)] = GROUND
    return labels


def project_to_grid(points, labels, origin, resolution: float, shape) -> GridCells:
    """Grid cells of the obstacle and ground points.

    The grid: cell (row, col) covers ``x in [ox + col r, ox + (col + 1) r)`` and ``y in [oy + row r,
    oy + (row + 1) r)`` for ``origin = (ox, oy)`` (the outer corner of cell (0, 0)), ``resolution =
    r`` and ``shape = (rows, cols)``. Ignored points are not projected.
    """
    p = _check_points(points)
    lab = np.asarray(labels)
    if lab.shape != (len(p),):
        raise ValueError(f"labels must have shape ({len(p)},), got {lab.shape}")
    o = np.asarray(origin, dtype=float)
    if o.shape != (2,) or not np.all(np.isfinite(o)) or not resolution > 0:
        raise ValueError(f"need a finite origin (x, y) and resolution > 0, got {origin!r}, {resolution!r}")
    rows, cols = (int(s) for s in shape)
    if rows < 1 or cols < 1:
        raise ValueError(f"shape must be positive (rows, cols), got {shape!r}")
    used = lab != IGNORED
    rc = np.floor((p[used][:, [1, 0]] - o[[1, 0]]) / resolution)
    inside = (rc[:, 0] >= 0) & (rc[:, 0] < rows) & (rc[:, 1] >= 0) & (rc[:, 1] < cols)
    flat = rc[inside, 0].astype(np.int64) * cols + rc[inside, 1].astype(np.int64)
    obstacle_flat = lab[used][inside] == OBSTACLE
    obstacle = np.unique(flat[obstacle_flat])
    ground = np.setdiff1d(flat[~obstacle_flat], obstacle)
    return GridCells(obstacle=np.stack(np.divmod(obstacle, cols), axis=1),
                     ground=np.stack(np.divmod(ground, cols), axis=1), off_grid=int((~inside).sum()))


def depths_to_cells(depths, camera, mounts, pose, *, origin, resolution: float, shape, decimation: int = 1,
                    min_range: float = 0.5, max_range: float = 5.0, voxel: float = 0.05, k: int = 20,
                    workers: int = 1, **segment_options) -> CloudCells:
    """The whole pipeline for one robot pose: depth images (one per mount, same ``camera``) to
    points, one voxel cloud, normals turned towards the mean camera position, labels and cells.
    ``segment_options`` go to ``segment``."""
    if len(depths) != len(mounts):
        raise ValueError(f"need one mount per depth image, got {len(depths)} images and {len(mounts)} mounts")
    clouds, counts = [np.empty((3, 0))], DepthCounts()
    for depth, mount in zip(depths, mounts):
        pts, c = depth_to_points(depth, camera, mount, pose, decimation=decimation, min_range=min_range,
                                 max_range=max_range)
        clouds.append(pts.T)  # (3, N) views: concatenated without a transposing copy
        counts = counts + c
    points = voxel_downsample(np.concatenate(clouds, axis=1).T, voxel)
    sensor = np.mean([_transform(m, pose)[1] for m in mounts], axis=0) if len(mounts) else None
    normals, normal_valid = estimate_normals(points, k, sensor, workers=workers)
    labels = segment(points, normals, normal_valid, **segment_options)
    cells = project_to_grid(points, labels, origin, resolution, shape)
    return CloudCells(points, normals, normal_valid, labels, cells, counts)
