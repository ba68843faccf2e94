"""Depth images to ground / obstacle grid cells (paper 003's map pipeline, ``spec/exploration.md``).

The steps follow RTAB-Map's grid pipeline (``util3d`` cloud from depth, voxel filter, normals
segmentation, projection), over whole images:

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
3. ``estimate_normals``: PCA of the k nearest neighbours (the query point is one of them): the
   normal is the eigenvector of the SMALLEST eigenvalue of the neighbourhood covariance (the seed
   OCR's "max" is a slip: the largest eigenvector lies along the surface), oriented towards the
   sensor (or +z). A cloud of fewer than k points, or a neighbourhood of rank < 2 (all points
   coincident or on a line), has no normal: the row is zero and ``valid`` is False, so no NaN
   reaches the grid.
4. ``segment``: ground where the normal is within ``ground_angle_deg`` of vertical AND the point
   is inside the ground height band; ignored above ``robot_height`` (it cannot be hit) and
   below ``min_obstacle_height`` (floor noise, wall feet); everything else is an obstacle,
   flat ones included (a table top, a box lid: RTAB-Map's ``Grid/FlatObstacleDetected``).
5. ``project_to_grid``: (row, col) cells of obstacle and ground points on a grid given by
   (origin, resolution, shape); obstacle cells take precedence; points off the grid are
   dropped and counted. Clearing the free space along each ray is the occupancy grid's job.

Two backends (``backend=``), which the tests hold to each other: ``"numba"`` (the default; numpy
without numba) and the vectorised numpy reference. The numba one does steps 1-3 in compiled
loops: one pass over the pixels classifies and back-projects them (the same arithmetic as the
reference without BLAS, so a point may differ in its last bit); the voxels are the reference's
dense-box grouping (cells in key order, sums in input order: the same centroids, bit for bit);
the k nearest neighbours come from a uniform grid of cells (a counting sort, then shells of cells
around each point until the k-th distance is inside the searched block: the exact neighbours, the
k-d tree's, ~2x faster than scipy's ``cKDTree``, which remains the reference and the fallback for
clustered clouds); the smallest eigenvector comes from Smith's closed form for the eigenvalues of
a 3 x 3 symmetric matrix (trigonometric, Smith 1961) and the cross products of the rows of
``A - w0 I``, with LAPACK's ``eigh`` for the rare ill-conditioned neighbourhoods (a double
eigenvalue or rank < 2), instead of a batched ``eigh``. For a 640 x 480 pair that is ~4x the
reference's rate (~2.5x at decimation 4; ``benchmarks/sections/explore.py``).

Defaults: 0.05 m voxels, k = 20 neighbours and the 45 deg ground angle are RTAB-Map's
defaults (``Grid/CellSize``, ``Grid/NormalK``, ``Grid/MaxGroundAngle``), as the paper omits
them; the 0.5-5 m range is the Kinect's (the paper's platform); the ground band +-0.05 m, the
0.05 m minimum obstacle height and the 0.5 m robot height (a Kobuki with two Kinects) are
ours (RTAB-Map disables its height limits by default).

Written here rather than taken from open3d / PCL: those are heavy native dependencies for five
array steps; open3d is the benchmark's peer only.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

from navzoo.core.pinhole import BODY_TO_CAMERA, camera_matrix, pixel_rays
from navzoo.core.raycast import HAVE_NUMBA
from navzoo.core.rotations import rot_y, rot_z

if HAVE_NUMBA:
    import numba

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


_BACKENDS = ("numba", "numpy")


def _backend(backend: str) -> str:
    if backend not in _BACKENDS:
        raise ValueError(f"backend={backend!r} is not one of {list(_BACKENDS)}")
    return "numba" if backend == "numba" and HAVE_NUMBA else "numpy"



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


if HAVE_NUMBA:

    @numba.njit(cache=True)
    def _depth_kernel(flat, rays, R, t, min_range, max_range, out, index, counts):  # pragma: no cover
        """One pass over the used pixels: classify (counts: non-finite, <= 0, near, far), back-project the
        valid ones into ``out`` (3, N) and their pixel numbers into ``index``; returns N."""
        n = 0
        for i in range(flat.size):
            d = flat[i]
            if not math.isfinite(d):
                counts[0] += 1
            elif d <= 0.0:
                counts[1] += 1
            elif d < min_range:
                counts[2] += 1
            elif d > max_range:
                counts[3] += 1
            else:
                x = rays[0, i] * d
                y = rays[1, i] * d
                z = rays[2, i] * d
                out[0, n] = R[0, 0] * x + R[0, 1] * y + R[0, 2] * z + t[0]
                out[1, n] = R[1, 0] * x + R[1, 1] * y + R[1, 2] * z + t[1]
                out[2, n] = R[2, 0] * x + R[2, 1] * y + R[2, 2] * z + t[2]
                index[n] = i
                n += 1
        return n

    @numba.njit(cache=True)
    def _voxel_keys_kernel(p, voxel, keys, bounds):  # pragma: no cover
        """``keys`` (N, 3) = floor(p / voxel) and their per-axis min / max in ``bounds`` (2, 3); returns the
        largest |coordinate|, or -1 (and stops) at a non-finite one (the caller checks both)."""
        for j in range(3):
            bounds[0, j] = np.iinfo(np.int64).max
            bounds[1, j] = np.iinfo(np.int64).min
        big = 0.0
        limit = voxel * 2.0**52
        for i in range(p.shape[0]):
            for j in range(3):
                v = p[i, j]
                if not math.isfinite(v):
                    return -1.0
                big = max(big, abs(v))
                if big >= limit:  # no integer key; the caller raises
                    return big
                k = np.int64(math.floor(v / voxel))
                keys[i, j] = k
                bounds[0, j] = min(bounds[0, j], k)
                bounds[1, j] = max(bounds[1, j], k)
        return big

    @numba.njit(cache=True)
    def _voxel_dense_kernel(p, keys, low, span1, span2, cells):  # pragma: no cover
        """The dense-box voxel grouping (as the bincount path: cells in linear order, sums in input
        order, so the centroids are the same floats): (centroids (M, 3), counts (M,))."""
        n = p.shape[0]
        slot = np.zeros(cells, dtype=np.int64)
        linear = np.empty(n, dtype=np.int64)
        for i in range(n):
            c = ((keys[i, 0] - low[0]) * span1 + (keys[i, 1] - low[1])) * span2 + (keys[i, 2] - low[2])
            linear[i] = c
            slot[c] += 1
        m = 0
        for c in range(cells):  # occupied cells in linear order get slots 1..M
            if slot[c]:
                m += 1
                slot[c] = m
        counts = np.zeros(m, dtype=np.int64)
        sums = np.zeros((m, 3))
        for i in range(n):
            v = slot[linear[i]] - 1
            counts[v] += 1
            sums[v, 0] += p[i, 0]
            sums[v, 1] += p[i, 1]
            sums[v, 2] += p[i, 2]
        for v in range(m):
            for j in range(3):
                sums[v, j] /= counts[v]
        return sums, counts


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
                    max_range: float = 5.0, return_pixels: bool = False, backend: str = "numba"):
    """Back-project a depth image (H, W) in metres to 3D points.

    ``camera`` is the horizontal field of view in degrees (``core.pinhole``) or a 3 x 3 ``K``;
    ``mount`` the camera's (x, y, z, yaw, pitch) on the robot; ``pose`` the robot's (x, y,
    theta) in the world (None: robot-frame points). Every ``decimation``-th row and column is
    used, starting at pixel (0, 0). Returns ``(points (N, 3), DepthCounts)`` with points in the
    row-major order of the used pixels (a transposed view of a (3, N) array); with
    ``return_pixels`` also their full-resolution (u, v) as an (N, 2) int array. Invalid depth
    (see the module docstring) gives no point. ``backend``: ``"numba"`` (one pass over the pixels) or
    ``"numpy"`` (the reference; the two agree to the last bit or two).
    """
    use_numba = _backend(backend) == "numba"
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

    if use_numba:
        flat = np.ascontiguousarray(d).ravel()
        out = np.empty((3, flat.size))
        index = np.empty(flat.size, dtype=np.int64)
        bad = np.zeros(4, dtype=np.int64)
        n = _depth_kernel(flat, rays, R, np.ascontiguousarray(t), float(min_range), float(max_range), out, index, bad)
        non_finite, non_positive, too_near, too_far = bad.tolist()
        counts = DepthCounts(pixels=d.size, valid=n, non_finite=non_finite, non_positive=non_positive,
                             too_near=too_near, too_far=too_far)
        points, index = out[:, :n], index[:n]
    else:
        points, index, counts = _depth_numpy(d, rays, R, t, min_range, max_range)
    if not return_pixels:
        return points.T, counts
    rows, cols = np.divmod(index, d.shape[1])
    return points.T, counts, np.stack([cols * step, rows * step], axis=1).astype(np.int64)


def _depth_numpy(d, rays, R, t, min_range, max_range):
    """The reference back-projection: (points (3, N), pixel numbers (N,), DepthCounts)."""
    flat = d.ravel()
    finite = np.isfinite(flat)
    positive = finite & (flat > 0)
    near = positive & (flat < min_range)
    far = positive & (flat > max_range)
    index = np.flatnonzero(positive & ~near & ~far)
    n_finite, n_positive = int(finite.sum()), int(positive.sum())
    counts = DepthCounts(pixels=d.size, valid=len(index), non_finite=d.size - n_finite,
                         non_positive=n_finite - n_positive, too_near=int(near.sum()), too_far=int(far.sum()))
    return R @ (rays[:, index] * flat[index]) + t[:, None], index, counts


def _check_points(points, finite: bool = True) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    if finite and not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or inf")
    return p


def voxel_downsample(points, voxel: float = 0.05, *, return_counts: bool = False, backend: str = "numba"):
    """Centroids of the occupied world-anchored voxels ``floor(p / voxel)``.

    Returns ``(M, 3)`` centroids in lexicographic order of the integer voxel keys (ix, iy, iz);
    with ``return_counts`` also the (M,) number of points per voxel. When the keys' bounding box has
    few cells (a room at 0.05 m) the voxels are found by a bincount over it (numba: one counting pass
    and one summing pass, the same floats), else by ``np.unique``; ``backend``: ``"numba"`` or ``"numpy"``.
    """
    numba_ok = _backend(backend) == "numba"
    p = _check_points(points, finite=not numba_ok)  # the numba key pass checks finiteness itself
    if not voxel > 0:
        raise ValueError(f"voxel must be > 0, got {voxel!r}")
    if len(p) == 0:
        return (np.empty((0, 3)), np.empty(0, np.int64)) if return_counts else np.empty((0, 3))
    too_far = f"points too far from the origin for integer voxel keys at voxel = {voxel!r}"
    if numba_ok:  # any memory layout: the kernels index (i, j)
        key_array, bounds = np.empty((len(p), 3), dtype=np.int64), np.empty((2, 3), dtype=np.int64)
        big = _voxel_keys_kernel(p, float(voxel), key_array, bounds)
        if big < 0.0:
            raise ValueError("points contain NaN or inf")
        if big / voxel >= 2.0**52:
            raise ValueError(too_far)
        keys = key_array.T
        low = bounds[0].tolist()
        span = [hi - lo + 1 for hi, lo in zip(bounds[1].tolist(), low)]
    else:
        if np.abs(p).max() / voxel >= 2.0**52:
            raise ValueError(too_far)
        keys = [np.floor(p[:, j] / voxel).astype(np.int64) for j in range(3)]
        low = [int(k.min()) for k in keys]
        span = [int(k.max()) - lo + 1 for k, lo in zip(keys, low)]
    cells = span[0] * span[1] * span[2]  # exact (Python ints)
    if numba_ok and cells <= max(4 * len(p), 1 << 20):
        centroids, counts = _voxel_dense_kernel(p, key_array, bounds[0], span[1], span[2], cells)
        return (centroids, counts) if return_counts else centroids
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



def _normals_numpy(p, idx, rank_tol):
    """Covariances of the neighbourhoods and batched ``eigh`` (the reference): (normals, valid), unoriented."""
    n, k = idx.shape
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
    normals = np.zeros((n, 3))
    normals[valid] = v[valid, :, 0]
    return normals, valid


if HAVE_NUMBA:

    @numba.njit(cache=True)
    def _knn_kernel(p, k, lo, h, nx, ny, nz, max_per_cell, idx):  # pragma: no cover
        """Exact k nearest neighbours (squared distances, the point itself included) by a uniform grid of
        cells of size ``h`` from ``lo``: points bucketed by a counting sort, then per query the shells of
        cells at Chebyshev distance r = 0, 1, ... until the k-th distance is below r h (every point of an
        unvisited shell is farther than r h). Writes ``idx`` (N, k); returns False, writing nothing,
        when a cell holds more than ``max_per_cell`` points (clustered data: the k-d tree does better)."""
        n = p.shape[0]
        cells = nx * ny * nz
        cc = np.empty((n, 3), dtype=np.int64)
        start = np.zeros(cells + 1, dtype=np.int64)
        for i in range(n):
            a = min(max(int((p[i, 0] - lo[0]) / h), 0), nx - 1)
            b = min(max(int((p[i, 1] - lo[1]) / h), 0), ny - 1)
            c = min(max(int((p[i, 2] - lo[2]) / h), 0), nz - 1)
            cc[i, 0], cc[i, 1], cc[i, 2] = a, b, c
            start[(a * ny + b) * nz + c + 1] += 1
        for c in range(cells):
            if start[c + 1] > max_per_cell:
                return False
            start[c + 1] += start[c]
        fill = start[:-1].copy()
        order = np.empty(n, dtype=np.int64)
        for i in range(n):
            c = (cc[i, 0] * ny + cc[i, 1]) * nz + cc[i, 2]
            order[fill[c]] = i
            fill[c] += 1
        ps = np.empty((n, 3))
        for s in range(n):
            ps[s, 0], ps[s, 1], ps[s, 2] = p[order[s], 0], p[order[s], 1], p[order[s], 2]
        bd = np.empty(k)
        bi = np.empty(k, dtype=np.int64)
        reach = max(nx, max(ny, nz))
        for i in range(n):
            x, y, z = p[i, 0], p[i, 1], p[i, 2]
            ca, cb, cz = cc[i, 0], cc[i, 1], cc[i, 2]
            m = 0
            r = 0
            while True:
                for a in range(max(ca - r, 0), min(ca + r, nx - 1) + 1):
                    for b in range(max(cb - r, 0), min(cb + r, ny - 1) + 1):
                        face = abs(a - ca) == r or abs(b - cb) == r
                        c = max(cz - r, 0)
                        while c <= min(cz + r, nz - 1):
                            if face or abs(c - cz) == r:
                                cell = (a * ny + b) * nz + c
                                for t in range(start[cell], start[cell + 1]):
                                    d0 = ps[t, 0] - x
                                    d1 = ps[t, 1] - y
                                    d2 = ps[t, 2] - z
                                    d = d0 * d0 + d1 * d1 + d2 * d2
                                    if m < k or d < bd[k - 1]:
                                        j = m - 1 if m < k else k - 2
                                        while j >= 0 and bd[j] > d:
                                            bd[j + 1] = bd[j]
                                            bi[j + 1] = bi[j]
                                            j -= 1
                                        bd[j + 1] = d
                                        bi[j + 1] = t
                                        if m < k:
                                            m += 1
                            # inside the shell only its two z caps are new
                            c = c + 1 if face or c == cz + r else cz + r
                rh = r * h
                if (m == k and bd[k - 1] < rh * rh * (1.0 - 1e-9)) or r > reach:
                    break
                r += 1
            for j in range(k):
                idx[i, j] = order[bi[j]]
        return True

    @numba.njit(cache=True)
    def _normals_kernel(p, idx, rank_tol, normals, valid):  # pragma: no cover
        """Per point: the neighbourhood covariance (as ``_normals_numpy``), its eigenvalues by Smith's
        closed form for 3 x 3 symmetric matrices (Smith 1961, "Eigenvalues of a symmetric 3 x 3
        matrix", CACM 4(4)), the smallest one's eigenvector as the longest cross product of two rows
        of ``A - w0 I``. Where the closed form is ill-conditioned (two eigenvalues within ~1e-5 of the
        spread, where ``acos`` loses digits, or no clear cross product) it calls LAPACK's ``eigh`` on
        that 3 x 3, so the rank test and the normal match the reference there too."""
        n, k = idx.shape
        third = 1.0 / 3.0
        A = np.empty((3, 3))
        for i in range(n):
            s0 = s1 = s2 = 0.0
            s00 = s01 = s02 = s11 = s12 = s22 = 0.0
            x, y, z = p[i, 0], p[i, 1], p[i, 2]
            for j in range(k):
                m = idx[i, j]
                d0 = p[m, 0] - x
                d1 = p[m, 1] - y
                d2 = p[m, 2] - z
                s0 += d0
                s1 += d1
                s2 += d2
                s00 += d0 * d0
                s01 += d0 * d1
                s02 += d0 * d2
                s11 += d1 * d1
                s12 += d1 * d2
                s22 += d2 * d2
            m0, m1, m2 = s0 / k, s1 / k, s2 / k
            a00 = s00 / k - m0 * m0
            a01 = s01 / k - m0 * m1
            a02 = s02 / k - m0 * m2
            a11 = s11 / k - m1 * m1
            a12 = s12 / k - m1 * m2
            a22 = s22 / k - m2 * m2
            # Smith: A = q I + pp B with tr B = 0, |B|_F^2 = 6; eigenvalues q + 2 pp cos(phi + 2 pi j / 3)
            q = (a00 + a11 + a22) * third
            b00, b11, b22 = a00 - q, a11 - q, a22 - q
            off = a01 * a01 + a02 * a02 + a12 * a12
            pp = math.sqrt((b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off) / 6.0)
            ok = pp > 0.0
            if ok:
                det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)
                       + a02 * (a01 * a12 - b11 * a02))
                r = 0.5 * det / (pp * pp * pp)
                ok = abs(r) < 1.0 - 1e-10  # r = +-1: a double eigenvalue, where acos is ill-conditioned
            if ok:
                phi = math.acos(r) * third
                w2 = q + 2.0 * pp * math.cos(phi)
                w0 = q + 2.0 * pp * math.cos(phi + 2.0 * math.pi * third)
                w1 = 3.0 * q - w2 - w0
                r0 = (a00 - w0, a01, a02)
                r1 = (a01, a11 - w0, a12)
                r2 = (a02, a12, a22 - w0)
                best = -1.0
                v0 = v1 = v2 = 0.0
                for c in range(3):
                    u = r0 if c < 2 else r1
                    t = r1 if c == 0 else r2
                    c0 = u[1] * t[2] - u[2] * t[1]
                    c1 = u[2] * t[0] - u[0] * t[2]
                    c2 = u[0] * t[1] - u[1] * t[0]
                    nn = c0 * c0 + c1 * c1 + c2 * c2
                    if nn > best:
                        best, v0, v1, v2 = nn, c0, c1, c2
                # the cross product's length is ~ (w1 - w0) (w2 - w0); too short: no clear direction
                ok = best > 1e-12 * (w2 * w2) * (w2 * w2) and w2 > 0.0
            if ok:
                valid[i] = (w2 > 1e-18) and (w1 > rank_tol * w2)
                if valid[i]:
                    inv = 1.0 / math.sqrt(best)
                    normals[i, 0] = v0 * inv
                    normals[i, 1] = v1 * inv
                    normals[i, 2] = v2 * inv
            else:
                A[0, 0], A[0, 1], A[0, 2] = a00, a01, a02
                A[1, 0], A[1, 1], A[1, 2] = a01, a11, a12
                A[2, 0], A[2, 1], A[2, 2] = a02, a12, a22
                w, v = np.linalg.eigh(A)
                valid[i] = (w[2] > 1e-18) and (w[1] > rank_tol * w[2])
                if valid[i]:
                    normals[i, 0] = v[0, 0]
                    normals[i, 1] = v[1, 0]
                    normals[i, 2] = v[2, 0]


def _knn_grid(p, k: int):
    """(N, k) neighbour indices by ``_knn_kernel``, or None where its grid would not pay (clustered data).

    The cell size is the largest of the cloud's volume, area and length per point (of its bounding box),
    so the grid has at most ~3 N cells whatever the cloud's dimension, and a surface sampled at spacing s
    gets cells of a few s (a 3 x 3 x 3 block holds the k = 20 neighbours)."""
    lo, hi = p.min(axis=0), p.max(axis=0)
    ext = hi - lo
    n = len(p)
    volume, area, length = ext.prod(), ext[0] * ext[1] + ext[1] * ext[2] + ext[0] * ext[2], ext.sum()
    h = max((volume / n) ** (1.0 / 3.0), math.sqrt(area / n), length / n)
    if not h > 0.0:  # all points coincide
        h = 1.0
    dims = [int(e / h) + 1 for e in ext]
    idx = np.empty((n, k), dtype=np.int64)
    if not _knn_kernel(p, k, lo, h, *dims, 32 * k, idx):
        return None
    return idx


def estimate_normals(points, k: int = 20, viewpoint=None, *, rank_tol: float = 1e-6, workers: int = 1,
                     backend: str = "numba"):
    """Unit normals by PCA of each point's k nearest neighbours (the point included).

    ``viewpoint``: a sensor position (3,) or one per point (N, 3) the normals are turned towards;
    None turns them towards +z. Returns ``(normals (N, 3), valid (N,) bool)``; a row is invalid
    (zero normal) when the cloud has fewer than k points or the neighbourhood's rank is below 2
    (second-largest covariance eigenvalue <= ``rank_tol`` x largest). ``workers`` goes to
    ``cKDTree.query`` (-1: all cores), which the numpy backend uses and the numba one only for
    clustered clouds (more than 32 k points in one of its grid cells).
    """
    use_numba = _backend(backend) == "numba"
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
    if use_numba:
        pc = np.ascontiguousarray(p)
        idx = _knn_grid(pc, k)
        if idx is None:
            idx = cKDTree(p, balanced_tree=False, compact_nodes=False).query(p, k=k, workers=workers)[1]
        valid = np.zeros(n, dtype=bool)
        _normals_kernel(pc, idx, float(rank_tol), normals, valid)
    else:
        _, idx = cKDTree(p, balanced_tree=False, compact_nodes=False).query(p, k=k, workers=workers)
        normals, valid = _normals_numpy(p, idx, rank_tol)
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
                    workers: int = 1, backend: str = "numba", **segment_options) -> CloudCells:
    """The whole pipeline for one robot pose: depth images (one per mount, same ``camera``) to
    points, one voxel cloud, normals turned towards the mean camera position, labels and cells.
    ``segment_options`` go to ``segment``; ``backend`` to steps 1-3."""
    if len(depths) != len(mounts):
        raise ValueError(f"need one mount per depth image, got {len(depths)} images and {len(mounts)} mounts")
    clouds, counts = [np.empty((3, 0))], DepthCounts()
    for depth, mount in zip(depths, mounts):
        pts, c = depth_to_points(depth, camera, mount, pose, decimation=decimation, min_range=min_range,
                                 max_range=max_range, backend=backend)
        clouds.append(pts.T)  # (3, N) views: concatenated without a transposing copy
        counts = counts + c
    points = voxel_downsample(np.concatenate(clouds, axis=1).T, voxel, backend=backend)
    sensor = np.mean([_transform(m, pose)[1] for m in mounts], axis=0) if len(mounts) else None
    normals, normal_valid = estimate_normals(points, k, sensor, workers=workers, backend=backend)
    labels = segment(points, normals, normal_valid, **segment_options)
    cells = project_to_grid(points, labels, origin, resolution, shape)
    return CloudCells(points, normals, normal_valid, labels, cells, counts)
