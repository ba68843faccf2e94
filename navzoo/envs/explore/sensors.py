"""The depth wedges of ExploreRooms: planar depth sensors cast with ``core.raycast``, and what they see.

Beam k of a wedge of n beams with field of view ``fov`` mounted at yaw ``psi`` points at
``psi + fov ((k + 0.5) / n - 1/2)`` in the robot frame (counter-clockwise, so beam 0 is the
wedge's right edge). Each wedge's origin is the robot centre (ours: the paper does not give
the mount offsets). A beam reads the distance to the first wall along it:

* a wall nearer than ``min_range``: ``valid`` False, the range reads 0 (the Kinect's blind zone);
* no wall within ``max_range``: ``valid`` False, the range reads ``max_range`` (no return);
* otherwise ``valid`` True and the range is the distance, plus N(0, sigma^2) noise when
  ``range_noise`` > 0, clipped to [min_range, max_range].

``seen_polygons`` gives the ground-truth footprint of one scan: per wedge the fan from the sensor
to each beam's visible end (its true range, or ``max_range`` for no return: the light crossed
that space, blind zone included; nothing along a blind beam, whose wall the sensor cannot
measure), as a polygon through the origin and the beam ends. ``SeenRaster`` fills those polygons
into a boolean raster (a numba scanline fill of the cells whose centres lie inside, written here
because OpenCV's ``fillPoly`` also takes every cell its outline touches, about half a cell
beyond each edge) and counts the newly seen cells of a mask.
"""

from __future__ import annotations

import math

import numpy as np

from navzoo.core.raycast import cast_rays

__all__ = ["beam_angles", "cast_wedges", "seen_polygons", "fill_polygon", "SeenRaster"]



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
    """One polygon (n + 1, 2) per wedge in world metres: the origin, then each beam's visible end.

    A beam's visible end is its true range (``max_range`` without a return); a blind beam (true
    range < ``min_range``: a wall the sensor cannot measure) sees nothing, so its end is the origin.
    """
    x, y, theta = pose
    world = angles + theta
    reach = np.where(true < min_range, 0.0, true)
    ends = np.stack([x + reach * np.cos(world), y + reach * np.sin(world)], -1)
    origin = np.array([[x, y]])
    return [np.concatenate([origin, ends[k]]) for k in range(angles.shape[0])]


def fill_polygon(vertices, seen, mask) -> int:
    """Mark the cells whose centres lie inside ``vertices`` (P, 2), in cell units (cell [i, j]'s centre
    at (j, i)), in ``seen``; returns how many of them were new and in ``mask``.

    Even-odd rule on each row of cell centres with half-open crossings (an edge counts for
    ``y0 <= y < y1``), columns filled for ``xa <= j < xb`` between crossing pairs, so a centre exactly
    on an edge belongs to one of the two polygons sharing it.
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    return int(_fill(v[:, 0].copy(), v[:, 1].copy(), seen, mask)) if len(v) >= 3 else 0


def _fill_python(px, py, seen, mask):
    H, W = seen.shape
    n = len(px)
    i0 = max(int(math.ceil(py.min())), 0)
    i1 = min(int(math.floor(py.max())), H - 1)
    new = 0
    xs = np.empty(n)
    for i in range(i0, i1 + 1):
        y = float(i)
        m = 0
        for k in range(n):
            x0, y0 = px[k], py[k]
            x1, y1 = px[(k + 1) % n], py[(k + 1) % n]
            if (y0 <= y < y1) or (y1 <= y < y0):
                xs[m] = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
                m += 1
        cross = np.sort(xs[:m])
        for a in range(0, m - 1, 2):
            j0 = max(int(math.ceil(cross[a])), 0)
            j1 = min(int(math.ceil(cross[a + 1])), W)
            for j in range(j0, j1):
                if not seen[i, j]:
                    seen[i, j] = True
                    if mask[i, j]:
                        new += 1
    return new


try:
    import numba

    _fill = numba.njit(cache=False)(_fill_python)
except ImportError:  # pragma: no cover - numba is a dependency
    _fill = _fill_python


class SeenRaster:
    """A boolean raster of seen cells (cell [i, j] centred at ((j + 0.5) r, (i + 0.5) r))."""

    def __init__(self, shape, resolution: float):
        self.seen = np.zeros(shape, dtype=bool)
        self.resolution = float(resolution)

    def reset(self) -> None:
        self.seen[:] = False

    def add(self, polygons, mask) -> int:
        """Mark the cells whose centres lie inside ``polygons``; returns how many cells of ``mask`` were new."""
        new = 0
        for poly in polygons:
            # cell units with the centre convention: centre (j + 0.5) r -> j
            new += fill_polygon(np.asarray(poly) / self.resolution - 0.5, self.seen, mask)
        return new
