"""Segmenting a planar laser scan into clusters and describing each one.

Beams that return within range are turned into points ``r (cos phi, sin phi)`` in the
sensor frame. Consecutive points belong to the same cluster unless they are further apart
than ``max(gap, gap_factor * r * dphi)`` (an adaptive break-point detector: the spacing of
returns from one surface grows with range), or a beam in between returned nothing. The
scan is circular (beams evenly spaced over 360 deg), so a cluster may wrap from the last
beam to the first.

Each cluster is described by its centre and a radius. A disc seen from outside returns
points on its near arc, which spans almost a half circle, so a least-squares circle fit is
well conditioned: the algebraic (Kasa) fit minimises
``sum_i (x_i^2 + y_i^2 + D x_i + E y_i + F)^2``, a linear problem per cluster solved for all
clusters at once from per-cluster sums; centre ``(-D/2, -E/2)``, radius
``sqrt(D^2/4 + E^2/4 - F)``. Clusters with fewer than 4 returns, or whose fit is not a
disc behind its returns, fall back to the mean pushed away from the sensor by the
half-extent. (The mean alone lies short of the centre by a range-dependent amount, which
would read as a spurious radial velocity.) Clusters wider than ``max_extent`` (walls,
boxes seen along a face) are marked static structure and are not tracked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from navzoo.core.raycast import HAVE_NUMBA

__all__ = ["ScanClusters", "cluster_scan", "cluster_scan_numpy"]


@dataclass(frozen=True)
class ScanClusters:
    """Clusters of one scan, sensor frame."""

    centres: np.ndarray  # (C, 2) estimated centres
    radii: np.ndarray  # (C,) half extent
    sizes: np.ndarray  # (C,) number of returns
    static: np.ndarray  # (C,) bool: wider than max_extent (walls, static structure)

    @property
    def movable(self) -> ScanClusters:
        """Only the small clusters (candidate obstacles)."""
        keep = ~self.static
        return ScanClusters(self.centres[keep], self.radii[keep], self.sizes[keep], self.static[keep])


def _checked(ranges, angles):
    """Contiguous float64 copies of a scan; bad shapes or NaN/inf raise ``ValueError``."""
    ranges = np.ascontiguousarray(ranges, dtype=np.float64)
    angles = np.ascontiguousarray(angles, dtype=np.float64)
    if ranges.shape != angles.shape or ranges.ndim != 1:
        raise ValueError(f"ranges {ranges.shape} and angles {angles.shape} must be equal 1-D shapes")
    if not np.isfinite(ranges).all():
        raise ValueError("ranges contain NaN or inf")
    return ranges, angles


def cluster_scan(ranges, angles, max_range: float, gap: float = 0.15, gap_factor: float = 3.0,
                 min_points: int = 2, max_extent: float = 0.9, backend: str = "numba") -> ScanClusters:
    """Clusters of a scan given as ranges (n,) at sensor-frame beam angles (n,).

    ``backend="numba"`` runs one compiled pass (the tracker's hot path, ~10x faster than the
    ~50 small numpy calls of ``cluster_scan_numpy``, which stays as the tested reference).
    """
    if backend == "numpy" or not HAVE_NUMBA:
        return cluster_scan_numpy(ranges, angles, max_range, gap, gap_factor, min_points, max_extent)
    if backend != "numba":
        raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")
    ranges, angles = _checked(ranges, angles)
    centres, radii, sizes, static = _cluster_kernel(ranges, np.cos(angles), np.sin(angles), float(max_range),
                                                    float(gap), float(gap_factor), int(min_points),
                                                    float(max_extent))
    return ScanClusters(centres, radii, sizes, static)


def cluster_scan_numpy(ranges, angles, max_range: float, gap: float = 0.15, gap_factor: float = 3.0,
                       min_points: int = 2, max_extent: float = 0.9) -> ScanClusters:
    """Reference implementation of ``cluster_scan`` in vectorised numpy."""
    ranges, angles = _checked(ranges, angles)
    empty = ScanClusters(np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=int), np.zeros(0, dtype=bool))
    hit = ranges < max_range * (1.0 - 1e-6)
    if not hit.any():
        return empty
    n = len(ranges)
    # consecutive returns further apart than the adaptive gap end a cluster
    pts = np.empty((n, 2))
    pts[:, 0], pts[:, 1] = ranges * np.cos(angles), ranges * np.sin(angles)
    step = 2.0 * np.pi / n
    nxt = np.arange(1, n + 1) % n
    d = pts[nxt] - pts
    jump = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    limit = np.maximum(gap, gap_factor * ranges * step)
    breaks_after = ~hit | ~hit[nxt] | (jump > limit)  # a cluster ends after beam i
    if not breaks_after.any():  # one closed ring of returns (robot in a small room): treat as static
        centre = pts.mean(0)
        return ScanClusters(centre[None], np.array([np.sqrt(((pts - centre) ** 2).sum(-1)).max()]),
                            np.array([n]), np.array([True]))
    # start the scan just after a break so that no cluster wraps around the last beam
    start = (int(np.flatnonzero(breaks_after)[-1]) + 1) % n
    order = (np.arange(n) + start) % n
    hit_o, pts_o, brk_o = hit[order], pts[order], breaks_after[order]
    label = np.concatenate([[0], np.cumsum(brk_o[:-1])])
    label, pts_o = label[hit_o], pts_o[hit_o]
    counts = np.bincount(label)
    ids = np.flatnonzero(counts >= min_points)
    if not len(ids):
        return empty
    sums = np.stack([np.bincount(label, pts_o[:, 0]), np.bincount(label, pts_o[:, 1])], -1)
    means = sums / np.maximum(counts, 1)[:, None]
    spread = np.zeros(len(counts))
    np.maximum.at(spread, label, np.sqrt(((pts_o - means[label]) ** 2).sum(-1)))
    centres, radii = _fit_circles(label, pts_o, len(counts))
    means, spread, counts, centres, radii = means[ids], spread[ids], counts[ids], centres[ids], radii[ids]
    norm = np.linalg.norm(means, axis=1, keepdims=True)
    fallback = means + spread[:, None] * means / np.maximum(norm, 1e-9)
    behind = (centres * means).sum(-1) > (means * means).sum(-1)  # centre further than the returns
    good = (counts >= 4) & np.isfinite(radii) & (radii > 0.02) & (radii < max_extent) & behind
    good &= np.linalg.norm(centres - means, axis=1) < 1.5 * np.maximum(spread, 0.05)
    centres = np.where(good[:, None], centres, fallback)
    radii = np.where(good, radii, spread)
    return ScanClusters(centres, radii, counts, spread > max_extent)


def _fit_circles(label, pts, k):
    """Kasa circle fit of every cluster: centres (k, 2) and radii (k,) (NaN where singular)."""
    x, y = pts[:, 0], pts[:, 1]
    w = x * x + y * y

    def s(v):
        return np.bincount(label, v, minlength=k)

    ata = np.stack([
        np.stack([s(x * x), s(x * y), s(x)], -1),
        np.stack([s(x * y), s(y * y), s(y)], -1),
        np.stack([s(x), s(y), np.bincount(label, minlength=k).astype(float)], -1),
    ], -2)  # (k, 3, 3)
    atb = -np.stack([s(x * w), s(y * w), s(w)], -1)
    det = np.linalg.det(ata)
    ok = np.abs(det) > 1e-12
    sol = np.full((k, 3), np.nan)
    if ok.any():
        sol[ok] = np.linalg.solve(ata[ok], atb[ok][..., None])[..., 0]
    centres = -0.5 * sol[:, :2]
    with np.errstate(invalid="ignore"):
        radii = np.sqrt((centres**2).sum(-1) - sol[:, 2])
    return centres, radii


if HAVE_NUMBA:
    import math

    import numba

    @numba.njit(cache=True)
    def _cluster_kernel(ranges, cos_a, sin_a, max_range, gap, gap_factor, min_points, max_extent):  # pragma: no cover
        n = ranges.shape[0]
        xs, ys = ranges * cos_a, ranges * sin_a
        hit = ranges < max_range * (1.0 - 1e-6)
        step = 2.0 * math.pi / n
        brk = np.zeros(n, dtype=np.bool_)
        last = -1
        for i in range(n):
            j = (i + 1) % n
            dx, dy = xs[j] - xs[i], ys[j] - ys[i]
            limit = max(gap, gap_factor * ranges[i] * step)
            brk[i] = (not hit[i]) or (not hit[j]) or math.sqrt(dx * dx + dy * dy) > limit
            if brk[i]:
                last = i
        empty2 = np.zeros((0, 2))
        if not hit.any():
            return empty2, np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.bool_)
        label = -np.ones(n, dtype=np.int64)
        if last < 0:  # a closed ring of returns: one static cluster
            label[:] = 0
            k = 1
            start = 0
        else:
            start = (last + 1) % n
            k = 0
            for t in range(n):
                i = (start + t) % n
                if hit[i]:
                    label[i] = k
                if brk[i]:
                    k += 1
        s = np.zeros((k, 10))  # count, x, y, xx, xy, yy, xw, yw, w, unused
        for i in range(n):
            c = label[i]
            if c < 0:
                continue
            x, y = xs[i], ys[i]
            w = x * x + y * y
            s[c, 0] += 1.0
            s[c, 1] += x
            s[c, 2] += y
            s[c, 3] += x * x
            s[c, 4] += x * y
            s[c, 5] += y * y
            s[c, 6] += x * w
            s[c, 7] += y * w
            s[c, 8] += w
        spread = np.zeros(k)
        for i in range(n):
            c = label[i]
            if c < 0:
                continue
            mx, my = s[c, 1] / s[c, 0], s[c, 2] / s[c, 0]
            spread[c] = max(spread[c], math.sqrt((xs[i] - mx) ** 2 + (ys[i] - my) ** 2))
        keep = 0
        for c in range(k):
            if s[c, 0] >= min_points:
                keep += 1
        centres = np.zeros((keep, 2))
        radii = np.zeros(keep)
        sizes = np.zeros(keep, dtype=np.int64)
        static = np.zeros(keep, dtype=np.bool_)
        q = 0
        for c in range(k):
            cnt = s[c, 0]
            if cnt < min_points:
                continue
            mx, my = s[c, 1] / cnt, s[c, 2] / cnt
            norm = max(math.sqrt(mx * mx + my * my), 1e-9)
            fx, fy, fr = mx + spread[c] * mx / norm, my + spread[c] * my / norm, spread[c]
            if last < 0:
                fx, fy = mx, my
            elif cnt >= 4:
                # Kasa fit: [[xx, xy, x], [xy, yy, y], [x, y, n]] [D, E, F]^T = -[xw, yw, w]^T (Cramer's rule)
                a11, a12, a13, a22, a23, a33 = s[c, 3], s[c, 4], s[c, 1], s[c, 5], s[c, 2], cnt
                b1, b2, b3 = -s[c, 6], -s[c, 7], -s[c, 8]
                c11, c12, c13 = a22 * a33 - a23 * a23, a12 * a33 - a23 * a13, a12 * a23 - a22 * a13
                det = a11 * c11 - a12 * c12 + a13 * c13
                if abs(det) > 1e-12:
                    d_ = (b1 * c11 - a12 * (b2 * a33 - a23 * b3) + a13 * (b2 * a23 - a22 * b3)) / det
                    e_ = (a11 * (b2 * a33 - a23 * b3) - b1 * c12 + a13 * (a12 * b3 - b2 * a13)) / det
                    f_ = (a11 * (a22 * b3 - b2 * a23) - a12 * (a12 * b3 - b2 * a13) + b1 * c13) / det
                    cx, cy = -0.5 * d_, -0.5 * e_
                    r2 = cx * cx + cy * cy - f_
                    if r2 > 0:
                        r = math.sqrt(r2)
                        behind = cx * mx + cy * my > mx * mx + my * my
                        near = math.sqrt((cx - mx) ** 2 + (cy - my) ** 2) < 1.5 * max(spread[c], 0.05)
                        if 0.02 < r < max_extent and behind and near:
                            fx, fy, fr = cx, cy, r
            centres[q, 0], centres[q, 1] = fx, fy
            radii[q] = fr
            sizes[q] = int(cnt)
            static[q] = spread[c] > max_extent or last < 0
            q += 1
        return centres, radii, sizes, static
