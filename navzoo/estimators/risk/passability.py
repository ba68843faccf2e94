"""Sector passability: the nav_risk paper's path-selection module.

The half plane in front of the robot ([-fov/2, fov/2], default [-90, 90] deg) is split into
S sectors. For sector s the robot's swept footprint over the horizon T_h is the corridor
rectangle of length ``L = v_max T_h`` and width ``2 (robot_radius + margin)`` from the
robot's centre along the sector's centre direction. Obstacles occupy their disc swept along
their (tracked or true) velocity over the same horizon, a capsule from p to p + v T_h;
laser returns occupy the cell they fall in (static structure: walls, boxes, poles).

    passability_s = 1 - |swept_s intersect occupied| / |swept_s|

Choice (the spec allows it): the overlap is measured as intersection over the *swept* area
rather than IoU, because a disc obstacle is much smaller than the corridor (the IoU of a
corridor fully blocked by one obstacle would still be small), and against the union of all
footprints, so that two half-blocking obstacles block a sector fully. Areas are counted on a
robot-frame grid of ``cell``-sized squares (rasterised, so oriented corridors and capsules
need no polygon clipping); the corridor masks are precomputed once and every world,
obstacle and sector is handled in one batch of array operations.

``box_iou`` and ``box_overlap`` give the exact values for axis-aligned rectangles (used to
check the raster counts). ``occupied`` has a numpy reference implementation and a numba
kernel that visits only the grid cells inside each capsule's bounding box (the reference
tests every cell against every obstacle: ~50 ms for 64 worlds, against ~1 ms); tests
check that they agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["PassabilityParams", "SectorPassability", "box_iou", "box_overlap"]


def _box_intersection(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    w = np.maximum(0.0, np.minimum(a[..., 2], b[..., 2]) - np.maximum(a[..., 0], b[..., 0]))
    h = np.maximum(0.0, np.minimum(a[..., 3], b[..., 3]) - np.maximum(a[..., 1], b[..., 1]))
    area_a = (a[..., 2] - a[..., 0]) * (a[..., 3] - a[..., 1])
    area_b = (b[..., 2] - b[..., 0]) * (b[..., 3] - b[..., 1])
    return w * h, area_a, area_b


def box_iou(a, b):
    """Intersection over union of axis-aligned boxes [xmin, ymin, xmax, ymax] (broadcasting)."""
    inter, area_a, area_b = _box_intersection(a, b)
    return inter / (area_a + area_b - inter)


def box_overlap(a, b):
    """Intersection of boxes a and b over the area of a."""
    inter, area_a, _ = _box_intersection(a, b)
    return inter / area_a


@dataclass(frozen=True)
class PassabilityParams:
    """Geometry of the sector corridors (defaults from docs/papers/nav_risk.md and the env's robot)."""

    num_sectors: int = 5
    fov: float = np.pi  # rad, sectors cover [-fov/2, fov/2]
    horizon: float = 2.0  # s, T_h
    v_max: float = 0.5  # m/s
    robot_radius: float = 0.2  # m
    margin: float = 0.1  # m
    cell: float = 0.05  # m, raster resolution

    def __post_init__(self):
        if self.num_sectors < 1 or not 0 < self.fov <= 2 * np.pi:
            raise ValueError(f"num_sectors={self.num_sectors} must be >= 1 and fov={self.fov} in (0, 2 pi]")
        if min(self.horizon, self.v_max, self.cell) <= 0 or self.robot_radius < 0 or self.margin < 0:
            raise ValueError("horizon, v_max and cell must be > 0; robot_radius and margin >= 0")


class SectorPassability:
    """Passabilities (B, S) of the sector corridors given obstacles and laser returns."""

    def __init__(self, params: PassabilityParams = PassabilityParams(), backend: str = "numba"):
        if backend not in ("numba", "numpy"):
            raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
        if backend == "numba" and not HAVE_NUMBA:
            raise RuntimeError("backend='numba' needs the numba package; install it or use 'numpy'")
        self.backend = backend
        self.params = p = params
        length, half_w = p.v_max * p.horizon, p.robot_radius + p.margin
        self.sector_angles = -p.fov / 2 + (np.arange(p.num_sectors) + 0.5) * p.fov / p.num_sectors
        self.extent = length + half_w
        n = int(np.ceil(self.extent / p.cell))
        coords = (np.arange(-n, n) + 0.5) * p.cell
        gx, gy = np.meshgrid(coords, coords, indexing="ij")
        self.cells = np.stack([gx.ravel(), gy.ravel()], -1)  # (C, 2)
        self._n = n
        d = np.stack([np.cos(self.sector_angles), np.sin(self.sector_angles)], -1)  # (S, 2)
        along = self.cells @ d.T  # (C, S)
        across = self.cells @ np.stack([-d[:, 1], d[:, 0]], -1).T
        swept = (along >= 0) & (along <= length) & (np.abs(across) <= half_w)
        keep = swept.any(1)  # only cells some corridor covers matter
        self.cells, self.swept = self.cells[keep], swept[keep].T.astype(np.float64)  # (C', 2), (S, C')
        self.swept_area = self.swept.sum(1)
        self._index = -np.ones(4 * n * n, dtype=np.int64)
        self._index[np.flatnonzero(keep)] = np.arange(keep.sum())

    def occupied(self, obs_pos, obs_vel, obs_radius, valid, scan_points=None):
        """Occupied corridor cells (B, C') from obstacles (B, M, ...) and laser returns (B, N, 2)."""
        p = self.params
        obs_pos = np.ascontiguousarray(obs_pos, dtype=np.float64)
        b = obs_pos.shape[0]
        if self.backend == "numba":
            occ = np.zeros((b, len(self.cells)), dtype=np.bool_)
            pts = np.zeros((b, 0, 2)) if scan_points is None else np.ascontiguousarray(scan_points, dtype=np.float64)
            _occupancy_kernel(obs_pos, np.ascontiguousarray(obs_vel, dtype=np.float64) * p.horizon,
                              np.ascontiguousarray(obs_radius, dtype=np.float64), np.ascontiguousarray(valid, bool),
                              pts, self.cells, self._index, self._n, p.cell, occ)
            return occ
        occ = np.zeros((b, len(self.cells)), dtype=bool)
        if obs_pos.shape[1]:
            start = obs_pos[:, None]  # (B, 1, M, 2)
            seg = np.asarray(obs_vel, dtype=np.float64)[:, None] * p.horizon
            rel = self.cells[None, :, None, :] - start  # (B, C', M, 2)
            ss = (seg * seg).sum(-1)
            t = np.clip(np.divide((rel * seg).sum(-1), ss, out=np.zeros(rel.shape[:-1]), where=ss > 0), 0.0, 1.0)
            gap = rel - t[..., None] * seg
            inside = (gap * gap).sum(-1) <= (np.asarray(obs_radius)[:, None] + 0.5 * p.cell) ** 2
            occ |= (inside & np.asarray(valid, dtype=bool)[:, None]).any(-1)
        if scan_points is not None:
            pts = np.asarray(scan_points, dtype=np.float64)
            ij = np.floor(pts / p.cell).astype(np.int64) + self._n
            ok = ((ij >= 0) & (ij < 2 * self._n)).all(-1)
            flat = np.where(ok, ij[..., 0] * 2 * self._n + ij[..., 1], 0)
            idx = np.where(ok, self._index[flat], -1)
            rows, cols = np.nonzero(idx >= 0)
            occ[rows, idx[rows, cols]] = True
        return occ

    def __call__(self, obs_pos, obs_vel, obs_radius, valid, scan_points=None) -> np.ndarray:
        """Passabilities (B, S) in [0, 1]; 1 = the corridor is free."""
        occ = self.occupied(obs_pos, obs_vel, obs_radius, valid, scan_points).astype(np.float64)
        return 1.0 - (occ @ self.swept.T) / self.swept_area


if HAVE_NUMBA:
    import numba

    @numba.njit(cache=True)
    def _occupancy_kernel(pos, seg, radius, valid, pts, cells, index, n, cell, occ):  # pragma: no cover - compiled
        nb, m = radius.shape
        side = 2 * n
        for b in range(nb):
            for j in range(m):
                if not valid[b, j]:
                    continue
                px, py = pos[b, j, 0], pos[b, j, 1]
                sx, sy = seg[b, j, 0], seg[b, j, 1]
                reach = radius[b, j] + 0.5 * cell
                lo_x, hi_x = min(px, px + sx) - reach, max(px, px + sx) + reach
                lo_y, hi_y = min(py, py + sy) - reach, max(py, py + sy) + reach
                i0, i1 = max(int(np.floor(lo_x / cell)) + n, 0), min(int(np.floor(hi_x / cell)) + n, side - 1)
                k0, k1 = max(int(np.floor(lo_y / cell)) + n, 0), min(int(np.floor(hi_y / cell)) + n, side - 1)
                ss = sx * sx + sy * sy
                for i in range(i0, i1 + 1):
                    for k in range(k0, k1 + 1):
                        c = index[i * side + k]
                        if c < 0:
                            continue
                        rx, ry = cells[c, 0] - px, cells[c, 1] - py
                        t = 0.0
                        if ss > 0.0:
                            t = min(1.0, max(0.0, (rx * sx + ry * sy) / ss))
                        gx, gy = rx - t * sx, ry - t * sy
                        if gx * gx + gy * gy <= reach * reach:
                            occ[b, c] = True
            for q in range(pts.shape[1]):
                i = int(np.floor(pts[b, q, 0] / cell)) + n
                k = int(np.floor(pts[b, q, 1] / cell)) + n
                if 0 <= i < side and 0 <= k < side:
                    c = index[i * side + k]
                    if c >= 0:
                        occ[b, c] = True
