"""Batched 2D ray casting against discs and line segments (the laser model).

For a ray ``o + t d`` (|d| = 1, t >= 0):

* disc (c, r): with ``b = d.(c - o)`` and ``q = |c - o|^2 - r^2``, the first hit is
  ``t = b - sqrt(b^2 - q)`` when ``b^2 >= q`` and ``t >= 0``; an origin inside the disc
  (q < 0) reads 0.
* segment p + u e, u in [0, 1]: ``t = (w x e) / (d x e)``, ``u = (w x d) / (d x e)``
  with ``w = p - o`` (2D cross products); a hit needs ``t >= 0`` and ``0 <= u <= 1``.

The range of a beam is the smallest hit, or ``max_range`` when nothing is hit within it.
Two implementations: ``cast_rays_numpy`` (the reference, fully vectorised over envs x
beams x shapes) and ``cast_rays_numba`` (a compiled kernel that culls shapes beyond the
range before intersecting; ~10x faster for 64 envs). Tests check they agree.
"""

from __future__ import annotations

import math

import numpy as np

try:  # numba is a declared dependency; the numpy path keeps working without it
    import numba
except ImportError:  # pragma: no cover - exercised only on installs without numba
    numba = None

__all__ = ["cast_rays", "cast_rays_numpy", "cast_rays_numba", "box_segments", "HAVE_NUMBA"]

HAVE_NUMBA = numba is not None


def _check(origins, headings, offsets, discs, segments):
    origins = np.ascontiguousarray(origins, dtype=np.float64)
    headings = np.ascontiguousarray(headings, dtype=np.float64)
    offsets = np.ascontiguousarray(offsets, dtype=np.float64)
    discs = np.ascontiguousarray(discs, dtype=np.float64)
    segments = np.ascontiguousarray(segments, dtype=np.float64)
    b = origins.shape[0]
    if origins.shape != (b, 2) or headings.shape != (b,) or offsets.ndim != 1:
        raise ValueError(
            "origins must be (B, 2), headings (B,) and offsets (n,); "
            f"got {origins.shape}, {headings.shape}, {offsets.shape}"
        )
    if discs.ndim != 3 or discs.shape[0] != b or discs.shape[2] != 3:
        raise ValueError(f"discs must be (B, M, 3) [x, y, r]; got {discs.shape}")
    if segments.ndim != 3 or segments.shape[0] != b or segments.shape[2] != 4:
        raise ValueError(f"segments must be (B, S, 4) [x0, y0, x1, y1]; got {segments.shape}")
    return origins, headings, offsets, discs, segments


def _directions(headings, offsets):
    """Beam unit vectors (B, n): the offsets' directions rotated by each heading."""
    ch, sh = np.cos(headings)[:, None], np.sin(headings)[:, None]
    co, so = np.cos(offsets)[None], np.sin(offsets)[None]
    return ch * co - sh * so, sh * co + ch * so


def cast_rays_numpy(origins, headings, offsets, discs, segments, max_range: float) -> np.ndarray:
    """Reference implementation: ranges (B, n) of beams at ``headings[b] + offsets[k]``."""
    origins, headings, offsets, discs, segments = _check(origins, headings, offsets, discs, segments)
    dx, dy = _directions(headings, offsets)  # (B, n)
    best = np.full(dx.shape, float(max_range))
    if discs.shape[1]:
        ocx = discs[:, None, :, 0] - origins[:, None, None, 0]  # (B, 1, M)
        ocy = discs[:, None, :, 1] - origins[:, None, None, 1]
        q = ocx**2 + ocy**2 - discs[:, None, :, 2] ** 2
        bb = dx[..., None] * ocx + dy[..., None] * ocy  # (B, n, M)
        disc = bb**2 - q
        with np.errstate(invalid="ignore"):
            t = bb - np.sqrt(disc)
        hit = (disc >= 0) & (t >= 0)
        t = np.where(hit, t, np.inf)
        t = np.where(q < 0, 0.0, t)  # origin inside the disc
        best = np.minimum(best, t.min(axis=2))
    if segments.shape[1]:
        px = segments[:, None, :, 0] - origins[:, None, None, 0]
        py = segments[:, None, :, 1] - origins[:, None, None, 1]
        ex = segments[:, None, :, 2] - segments[:, None, :, 0]
        ey = segments[:, None, :, 3] - segments[:, None, :, 1]
        denom = dx[..., None] * ey - dy[..., None] * ex  # (B, n, S)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (px * ey - py * ex) / denom
            u = (px * dy[..., None] - py * dx[..., None]) / denom
        hit = (denom != 0) & (t >= 0) & (u >= 0) & (u <= 1)
        best = np.minimum(best, np.where(hit, t, np.inf).min(axis=2))
    return best


if HAVE_NUMBA:

    @numba.njit(cache=True, fastmath=False)
    def _cast_kernel(origins, heading_cs, offset_cs, discs, segments, max_range, out):  # pragma: no cover
        nb = origins.shape[0]
        n = offset_cs.shape[0]
        m = discs.shape[1]
        s = segments.shape[1]
        near_d = np.empty(m, dtype=np.int64)
        near_s = np.empty(s, dtype=np.int64)
        for b in range(nb):
            ox = origins[b, 0]
            oy = origins[b, 1]
            inside = False
            nd = 0
            for j in range(m):
                cx = discs[b, j, 0] - ox
                cy = discs[b, j, 1] - oy
                r = discs[b, j, 2]
                dist = math.sqrt(cx * cx + cy * cy)
                if dist < r:
                    inside = True
                if dist - r <= max_range:
                    near_d[nd] = j
                    nd += 1
            ns = 0
            for j in range(s):
                px = segments[b, j, 0] - ox
                py = segments[b, j, 1] - oy
                ex = segments[b, j, 2] - segments[b, j, 0]
                ey = segments[b, j, 3] - segments[b, j, 1]
                ee = ex * ex + ey * ey
                u = 0.0 if ee == 0.0 else min(1.0, max(0.0, -(px * ex + py * ey) / ee))
                qx = px + u * ex
                qy = py + u * ey
                if qx * qx + qy * qy <= max_range * max_range:
                    near_s[ns] = j
                    ns += 1
            for k in range(n):
                if inside:
                    out[b, k] = 0.0
                    continue
                # rotate the fixed beam direction by the heading: no trig per beam
                dx = heading_cs[b, 0] * offset_cs[k, 0] - heading_cs[b, 1] * offset_cs[k, 1]
                dy = heading_cs[b, 1] * offset_cs[k, 0] + heading_cs[b, 0] * offset_cs[k, 1]
                best = max_range
                for jj in range(nd):
                    j = near_d[jj]
                    cx = discs[b, j, 0] - ox
                    cy = discs[b, j, 1] - oy
                    r = discs[b, j, 2]
                    bb = dx * cx + dy * cy
                    disc = bb * bb - (cx * cx + cy * cy - r * r)
                    if disc >= 0.0:
                        t = bb - math.sqrt(disc)
                        if 0.0 <= t < best:
                            best = t
                for jj in range(ns):
                    j = near_s[jj]
                    px = segments[b, j, 0] - ox
                    py = segments[b, j, 1] - oy
                    ex = segments[b, j, 2] - segments[b, j, 0]
                    ey = segments[b, j, 3] - segments[b, j, 1]
                    denom = dx * ey - dy * ex
                    if denom != 0.0:
                        t = (px * ey - py * ex) / denom
                        u = (px * dy - py * dx) / denom
                        if 0.0 <= t < best and 0.0 <= u <= 1.0:
                            best = t
                out[b, k] = best


def cast_rays_numba(origins, headings, offsets, discs, segments, max_range: float) -> np.ndarray:
    """Compiled implementation with range culling; same contract as ``cast_rays_numpy``."""
    if not HAVE_NUMBA:
        raise RuntimeError("backend='numba' needs the numba package; install it or use 'numpy'")
    origins, headings, offsets, discs, segments = _check(origins, headings, offsets, discs, segments)
    heading_cs = np.stack([np.cos(headings), np.sin(headings)], -1)
    offset_cs = np.stack([np.cos(offsets), np.sin(offsets)], -1)
    out = np.empty((origins.shape[0], offsets.shape[0]))
    _cast_kernel(origins, heading_cs, offset_cs, discs, segments, float(max_range), out)
    return out


def cast_rays(origins, headings, offsets, discs, segments, max_range: float, backend: str = "numba") -> np.ndarray:
    """Ranges (B, n) of beams at angles ``headings[:, None] + offsets[None]``.

    ``backend`` is ``"numba"`` or ``"numpy"``.
    """
    if backend == "numba":
        return cast_rays_numba(origins, headings, offsets, discs, segments, max_range)
    if backend == "numpy":
        return cast_rays_numpy(origins, headings, offsets, discs, segments, max_range)
    raise ValueError(f"backend={backend!r} is not one of ['numba', 'numpy']")


def box_segments(boxes) -> np.ndarray:
    """Edges (..., 4K, 4) of axis-aligned boxes (..., K, 4) given as [xmin, ymin, xmax, ymax]."""
    boxes = np.asarray(boxes, dtype=np.float64)
    x0, y0, x1, y1 = (boxes[..., i] for i in range(4))
    edges = np.stack(
        [
            np.stack([x0, y0, x1, y0], -1),
            np.stack([x1, y0, x1, y1], -1),
            np.stack([x1, y1, x0, y1], -1),
            np.stack([x0, y1, x0, y0], -1),
        ],
        axis=-2,
    )  # (..., K, 4 edges, 4)
    return edges.reshape(*boxes.shape[:-2], boxes.shape[-2] * 4, 4)
