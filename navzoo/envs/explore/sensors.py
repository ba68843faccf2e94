"""The depth wedges of ExploreRooms: planar depth sensors cast with ``core.raycast``, and what they see.

Beam k of a wedge of n beams with field of view ``fov`` mounted at yaw ``psi`` points at
``psi + fov ((k + 0.5) / n - 1/2)`` in the robot frame (counter-clockwise, so beam 0 is the
wedge's right edge). Each wedge's origin is the robot centre (ours: the paper does not give
the mount offsets). A beam reads the distance to the first wall along it:

* a wall nearer than ``min_range``: ``valid`` False, the range reads 0 (the Kinect's blind zone);
* no wall within ``max_range``: ``valid`` False, the range reads ``max_range`` (no return);
* otherwise ``valid`` True and the range is the distance, plus N(0, sigma^2) noise when
  ``range_noise`` > 0, clipped to [min_range, max_range].

``seen_polygons`` gives the ground-truth footprint of one scan: per wedge the annular sector
between ``min_range`` and each beam's visible extent (its true range, or ``max_range`` for no
return; nothing along a blind beam), as a polygon through the beam ends.
``SeenRaster`` fills those polygons into a boolean raster (``cv2.fillPoly`` on the polygon's
bounding box, cell centres inside are seen) and counts the newly seen cells of a mask.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.raycast import cast_rays

__all__ = ["beam_angles", "cast_wedges", "seen_polygons", "SeenRaster"]

_SHIFT = 4  # fixed-point bits of cv2.fillPoly's vertices (1/16 cell)


def beam_angles(mount_yaws_deg, fov_deg: float, n_beams: int) -> np.ndarray:
    """Beam angles (n_sensors, n_beams) in the robot frame (rad)."""
    yaws = np.radians(np.asarray(mount_yaws_deg, dtype=np.float64))[:, None]
    fov = math.radians(fov_deg)
    return yaws + fov * ((np.arange(n_beams) + 0.5) / n_beams - 0.5)[None, :]


def cast_wedges(pose, angles, segments, min_range: float, max_range: float, noise: float = 0.0, rng=None,
                backend: str = "numba"):
    """(true, ranges, valid) of every beam; all (n_sensors, n_beams).

    ``pose`` (x, y, theta); ``angles`` from ``beam_angles``; ``segments`` (1, S, 4) walls. ``true``
    is the noise-free distance to the first wall (``max_range`` when none); ``ranges`` and
    ``valid`` follow the module docstring. ``rng`` draws the noise when ``noise`` > 0.
    """
    shape = angles.shape
    origin = np.array([[pose[0], pose[1]]])
    true = cast_rays(origin, np.array([pose[2]]), angles.ravel(), _NO_DISCS, segments, max_range, backend)[0]
    true = true.reshape(shape)
    blind = true < min_range
    valid = ~blind & (true < max_range)
    ranges = true.copy()
    if noise > 0.0:
        noisy = np.clip(true + noise * rng.standard_normal(shape), min_range, max_range)
        ranges = np.where(valid, noisy, ranges)
    ranges[blind] = 0.0
    return true, ranges, valid


_NO_DISCS = np.zeros((1, 0, 3))


def seen_polygons(pose, angles, true, min_range: float) -> list[np.ndarray]:
    """One polygon (2 n, 2) per wedge in world metres: the outer beam ends, then the inner arc back.

    A blind beam (true range < ``min_range``) contributes its inner point twice, so the
    polygon has no area along it.
    """
    x, y, theta = pose
    world = angles + theta
    reach = np.maximum(true, min_range)
    cos, sin = np.cos(world), np.sin(world)
    out = []
    for k in range(angles.shape[0]):
        outer = np.stack([x + reach[k] * cos[k], y + reach[k] * sin[k]], -1)
        inner = np.stack([x + min_range * cos[k], y + min_range * sin[k]], -1)[::-1]
        out.append(np.concatenate([outer, inner]))
    return out


class SeenRaster:
    """A boolean raster of seen cells (cell [i, j] centred at ((j + 0.5) r, (i + 0.5) r))."""

    def __init__(self, shape, resolution: float):
        self.seen = np.zeros(shape, dtype=bool)
        self.resolution = float(resolution)

    def reset(self) -> None:
        self.seen[:] = False

    def add(self, polygons, mask) -> int:
        """Mark the cells inside ``polygons`` seen; returns how many cells of ``mask`` were new."""
        import cv2  # OpenCV is a dependency; imported here to keep module import light

        H, W = self.seen.shape
        new = 0
        for poly in polygons:
            # vertices in cell units with the centre convention: centre (j + 0.5) r -> pixel j
            pts = poly / self.resolution - 0.5
            lo = np.floor(pts.min(axis=0)).astype(int)
            hi = np.ceil(pts.max(axis=0)).astype(int) + 1
            c0, r0 = max(lo[0], 0), max(lo[1], 0)
            c1, r1 = min(hi[0], W), min(hi[1], H)
            if c1 <= c0 or r1 <= r0:
                continue
            scratch = np.zeros((r1 - r0, c1 - c0), dtype=np.uint8)
            fixed = np.round((pts - (c0, r0)) * (1 << _SHIFT)).astype(np.int32)
            cv2.fillPoly(scratch, [fixed], 1, lineType=cv2.LINE_8, shift=_SHIFT)
            inside = scratch.view(bool)
            window = self.seen[r0:r1, c0:c1]
            fresh = inside & ~window
            new += int(np.count_nonzero(fresh & mask[r0:r1, c0:c1]))
            window |= inside
        return new
