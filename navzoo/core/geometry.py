"""Planar geometry shared by the engines and the estimators (all vectorised, broadcasting).

* ``time_to_contact``: smallest t >= 0 with ``|p + u t| = R`` for relative position p,
  relative velocity u and contact distance R, i.e. the smaller root of
  ``|u|^2 t^2 + 2 (p.u) t + |p|^2 - R^2 = 0``; 0 when already in contact, inf when the
  two never touch on their current velocities.
* ``segment_min_distance``: closest approach of a point moving linearly from p0 to p1
  (relative motion over one control period) to the origin; used for swept collision so a
  fast obstacle cannot pass through the robot between two control steps.
* ``point_box_distance``: Euclidean distance from points to axis-aligned boxes (0 inside)
  and the outward unit normal at the closest point.
* ``point_segment_distance``: distance from points to line segments a -> b, i.e.
  ``|p - (a + u e)|`` with ``e = b - a`` and ``u = clip((p - a).e / |e|^2, 0, 1)``; a
  zero-length segment (``|e| = 0``) is its point a, without a division warning.
  ``min_point_segment_distance`` is its minimum over the segments (the wall clearance of a
  robot disc: contact when it is below the radius), computed in chunks of segments so that
  a whole raster of points never builds a (points x segments) array; inf with no segments.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "time_to_contact",
    "segment_min_distance",
    "point_box_distance",
    "point_segment_distance",
    "min_point_segment_distance",
]


def time_to_contact(rel_pos, rel_vel, contact_dist):
    """Time until ``|rel_pos + rel_vel t|`` first equals ``contact_dist`` (inf if never).

    ``rel_pos`` and ``rel_vel`` have shape (..., 2); ``contact_dist`` broadcasts to (...).
    """
    px, py = rel_pos[..., 0], rel_pos[..., 1]
    ux, uy = rel_vel[..., 0], rel_vel[..., 1]
    a = ux * ux + uy * uy
    b = px * ux + py * uy
    c = px * px + py * py - np.square(contact_dist)
    disc = b * b - a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (-b - np.sqrt(disc)) / a
    t = np.where((disc >= 0) & (a > 0) & (t >= 0), t, np.inf)
    return np.where(c <= 0, 0.0, t)


def segment_min_distance(p0, p1):
    """Minimum distance to the origin of the segment p0 -> p1 (arrays (..., 2))."""
    x0, y0 = p0[..., 0], p0[..., 1]
    ex, ey = p1[..., 0] - x0, p1[..., 1] - y0
    ee = ex * ex + ey * ey
    with np.errstate(divide="ignore", invalid="ignore"):
        s = -(x0 * ex + y0 * ey) / ee
    s = np.where(ee > 0, np.minimum(np.maximum(s, 0.0), 1.0), 0.0)
    qx, qy = x0 + s * ex, y0 + s * ey
    return np.sqrt(qx * qx + qy * qy)


def point_box_distance(points, boxes):
    """Distance (..., K) from points (..., 2) to boxes (..., K, 4) = [xmin, ymin, xmax, ymax].

    Returns ``(dist, normal)`` with ``normal`` (..., K, 2) the unit vector from the closest
    box point to the point (zero when the point is inside a box).
    """
    p = np.asarray(points, dtype=np.float64)[..., None, :]
    boxes = np.asarray(boxes, dtype=np.float64)
    closest = np.minimum(np.maximum(p, boxes[..., :2]), boxes[..., 2:])
    delta = p - closest
    dist = np.sqrt((delta * delta).sum(-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        normal = np.where(dist[..., None] > 0, delta / dist[..., None], 0.0)
    return dist, normal


def _check_points_segments(points, segments):
    p = np.asarray(points, dtype=np.float64)
    seg = np.asarray(segments, dtype=np.float64)
    if p.ndim < 1 or p.shape[-1] != 2:
        raise ValueError(f"points must have shape (..., 2); got {p.shape}")
    if seg.ndim != 2 or seg.shape[1] != 4:
        raise ValueError(f"segments must have shape (S, 4) [x0, y0, x1, y1]; got {seg.shape}")
    return p, seg


def _distances(p, seg):
    """(..., S) distances for already validated float arrays."""
    ax, ay = seg[:, 0], seg[:, 1]
    ex, ey = seg[:, 2] - ax, seg[:, 3] - ay
    ee = ex * ex + ey * ey
    wx = p[..., 0, None] - ax  # (..., S)
    wy = p[..., 1, None] - ay
    num = wx * ex + wy * ey
    u = np.divide(num, ee, out=np.zeros(num.shape), where=ee > 0)
    u = np.clip(u, 0.0, 1.0)
    return np.hypot(wx - u * ex, wy - u * ey)


def point_segment_distance(points, segments):
    """Distances (..., S) from points (..., 2) to segments (S, 4) = [x0, y0, x1, y1].

    Zero-length segments are points. Raises ``ValueError`` on wrong shapes.
    """
    p, seg = _check_points_segments(points, segments)
    return _distances(p, seg)


def min_point_segment_distance(points, segments, chunk_elements: int = 1 << 22):
    """Smallest distance (...,) from each point (..., 2) to any segment (S, 4); inf if S = 0.

    Segments are processed in chunks so that at most about ``chunk_elements`` distances
    exist at once.
    """
    p, seg = _check_points_segments(points, segments)
    best = np.full(p.shape[:-1], np.inf)
    n_points = max(1, best.size)
    step = max(1, int(chunk_elements) // n_points)
    for k in range(0, seg.shape[0], step):
        np.minimum(best, _distances(p, seg[k : k + step]).min(axis=-1), out=best)
    return best
