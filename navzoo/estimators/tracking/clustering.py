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

__all__ = ["ScanClusters", "cluster_scan"]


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


def cluster_scan(ranges, angles, max_range: float, gap: float = 0.15, gap_factor: float = 3.0,
                 min_points: int = 2, max_extent: float = 0.9) -> ScanClusters:
    """Clusters of a scan given as ranges (n,) at sensor-frame beam angles (n,)."""
    ranges = np.asarray(ranges, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64)
    if ranges.shape != angles.shape or ranges.ndim != 1:
        raise ValueError(f"ranges {ranges.shape} and angles {angles.shape} must be equal 1-D shapes")
    if not np.isfinite(ranges).all():
        raise ValueError("ranges contain NaN or inf")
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
